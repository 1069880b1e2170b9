// Writes the seed corpus of the .pif reader fuzzer (fuzz/corpus/pif_reader/): small valid files
// that cover every chunk type and code path. Usage: make_pif_corpus OUT_DIR (see fuzz/README.md).
#include <iostream>
#include <string>

#include "pif/io/pif_file.h"
#include "tests/pif/codec_test_util.h"

int main(int argc, char** argv) {
  using namespace pif;
  if (argc != 2) {
    std::cerr << "usage: make_pif_corpus OUT_DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  auto write = [&](const std::string& name, const PifDataset& ds) {
    const Status s = WritePifFile(dir + "/" + name, ds);
    if (!s.ok()) std::cerr << s.message() << "\n";
    return s.ok();
  };
  bool ok = true;
  {  // grey, lmax 0, no mask, one tile
    CodecOptions opt;
    opt.peak = 1.0;
    ok &= write("grey_9x9.pif", MakePifDataset(testing::SmoothMaps(9, 9, 1, 0, 1), {}, opt, nullptr,
                                               nullptr, nullptr));
  }
  {  // RGB, lmax 1, KLT colour, mask, depth, metadata, tiles of one block
    const ShMaps maps = testing::SmoothMaps(17, 11, 3, 1, 2);
    PixelMask mask(17 * 11, 1);
    for (int i = 0; i < 40; ++i) mask[i * 3] = 0;
    CodecOptions opt;
    opt.peak = 1.0, opt.quality = 30;
    PifHeader h;
    h.tile_blocks = 1;
    PifDataset ds = MakePifDataset(maps, h, opt, nullptr, &mask, nullptr);
    ds.depth_m.assign(17 * 11, 0.75f);
    ds.metadata_json = R"({"source":"make_pif_corpus"})";
    ok &= write("rgb_mask_depth_17x11.pif", ds);
  }
  {  // RGB, lmax 2, whitened by a test basis (coefficient matrix)
    const ShMaps maps = testing::SmoothMaps(8, 8, 3, 2, 3);
    const Eigen::MatrixXd basis = testing::OrthonormalBasis(12, 9, 4) * 0.5;
    CodecOptions opt;
    opt.target_psnr_db = 30;
    ok &= write("rgb_whitened_8x8.pif", MakePifDataset(maps, {}, opt, &basis, nullptr, nullptr));
  }
  {  // RGB, lmax 2, per-block orders 0..2 (ORDR chunk, triangular whitening), tiles of 2 blocks
    ShMaps maps = testing::SmoothMaps(24, 16, 3, 2, 5);
    const std::vector<uint8_t> orders = {0, 1, 2, 2, 0, 1};
    TruncateBlockOrders(orders, &maps);
    const Eigen::MatrixXd basis = testing::OrthonormalBasis(12, 9, 6) * 0.5;
    CodecOptions opt;
    opt.quality = 40, opt.block_lmax = orders;
    PifHeader h;
    h.tile_blocks = 2;
    ok &= write("rgb_orders_24x16.pif", MakePifDataset(maps, h, opt, &basis, nullptr, nullptr));
  }
  return ok ? 0 : 1;
}
