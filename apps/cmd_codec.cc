// `pif encode MAPS.exr -o DATASET.pif` and `pif decode DATASET.pif -o MAPS.exr`: the SH-map codec
// between OpenEXR maps (pif/io/exr_maps.h) and the .pif file, with its rate control.
#include <cmath>
#include <ostream>

#include "apps/codec_bench_scene.h"
#include "apps/command.h"
#include "pif/io/exr_maps.h"
#include "pif/io/pif_file.h"
#include "pif/sh.h"

namespace pif {
namespace {

constexpr int kDomainLights = 400;  // test lights of the rate control (Fibonacci cap)

// Options of `pif encode`.
struct EncodeOptions {
  std::string input;            // SH maps, .exr
  std::string output;           // the .pif to write
  double quality = 50.0;        // 1..100 (see pif/codec.h)
  double target_psnr_db = 0.0;  // > 0: reach this relit PSNR (dB) at the test lights
  int64_t target_bytes = 0;     // > 0: at most this many bytes
  double domain_deg = 90.0;     // test lights: polar angle <= this from +z (deg)
  int light_frame = 1;          // 1 camera, 2 table, 3 rti_image (HEAD code)
  int tile_px = 256;            // tile side (px), a multiple of 8
  int zstd_level = 6;           // zstd level, 1..19

  bool Check(std::string* why) const {
    CodecOptions c;
    c.quality = quality, c.target_psnr_db = target_psnr_db, c.target_bytes = target_bytes;
    if (!c.Check(why)) return false;
    if (!(domain_deg > 0 && domain_deg <= 180))
      return *why = "--domain-deg must be in (0, 180]", false;
    if (light_frame < 1 || light_frame > 3) return *why = "--light-frame must be 1, 2 or 3", false;
    if (tile_px < 8 || tile_px > 512 || tile_px % 8)
      return *why = "--tile-px must be a multiple of 8 in [8, 512]", false;
    if (zstd_level < 1 || zstd_level > 19) return *why = "--zstd-level must be in [1, 19]", false;
    return true;
  }
};

class EncodeCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("maps", o_.input, "SH maps (.exr, as written by pif decode)")->required();
    app->add_option("-o,--output", o_.output, "the .pif dataset to write")->required();
    app->add_option("--quality", o_.quality, "1..100; +6 halves the quantisation step");
    app->add_option("--target-psnr", o_.target_psnr_db, "reach this relit PSNR (dB)");
    app->add_option("--target-bytes", o_.target_bytes, "at most this many bytes");
    app->add_option("--domain-deg", o_.domain_deg, "test lights: polar angle bound from +z (deg)");
    app->add_option("--light-frame", o_.light_frame, "1 camera, 2 table, 3 rti_image");
    app->add_option("--tile-px", o_.tile_px, "tile side (px, multiple of 8)");
    app->add_option("--zstd-level", o_.zstd_level, "zstd level 1..19");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    ShMaps maps;
    Status s = ReadShMapsExr(o_.input, &maps);
    if (!s.ok()) return s;
    CodecOptions opt;
    opt.quality = o_.quality, opt.target_psnr_db = o_.target_psnr_db;
    opt.target_bytes = o_.target_bytes;
    const Eigen::MatrixXd domain =
        ShBasisMatrix(maps.lmax, FibonacciCap(kDomainLights, o_.domain_deg * M_PI / 180.0));
    PifHeader h;
    h.light_frame = static_cast<PifLightFrame>(o_.light_frame);
    h.colour_space =
        maps.channels == 1 ? PifColourSpace::kLinearGrey : PifColourSpace::kLinearRec709;
    h.tile_blocks = o_.tile_px / 8;
    PifWriteOptions write;
    write.zstd_level = o_.zstd_level;
    CodecReport rep;
    const PifDataset ds = MakePifDataset(maps, h, opt, &domain, nullptr, &rep, write);
    if (!(s = WritePifFile(o_.output, ds, write)).ok()) return s;
    ctx.out << o_.output << ": " << rep.mode << ", psnr_db " << rep.psnr_db << " at "
            << rep.test_lights << " test lights, step " << rep.step
            << (rep.target_reached ? "" : " (target NOT reached)") << "\n";
    return Status::Ok();
  }

 private:
  EncodeOptions o_;
};

// Options of `pif decode`.
struct DecodeOptions {
  std::string input;   // the .pif
  std::string output;  // SH maps, .exr
  bool half = false;   // HALF channels

  bool Check(std::string* why) const { return true; }
};

class DecodeCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("dataset", o_.input, "the .pif dataset")->required();
    app->add_option("-o,--output", o_.output, "SH maps to write (.exr)")->required();
    app->add_flag("--half", o_.half, "HALF channels instead of FLOAT");
  }

  Status Run(CommandContext& ctx) override {
    PifDataset ds;
    Status s = ReadPifFile(o_.input, &ds);
    if (!s.ok()) return s;
    ExrMapsOptions exr;
    exr.half = o_.half;
    const std::map<std::string, std::string> attrs = {
        {"light_frame", PifLightFrameName(ds.header.light_frame)},
        {"colour_space", PifColourSpaceName(ds.header.colour_space)},
        {"units", PifUnitsName(ds.header.units)}};
    if (!(s = WriteShMapsExr(o_.output, DecodePifMaps(ds), attrs, exr)).ok()) return s;
    ctx.out << o_.output << ": " << ds.header.width << "x" << ds.header.height << ", "
            << ds.maps.map_count() << " maps\n";
    return Status::Ok();
  }

 private:
  DecodeOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeEncodeCommand() { return std::make_unique<EncodeCommand>(); }
std::unique_ptr<Command> MakeDecodeCommand() { return std::make_unique<DecodeCommand>(); }

}  // namespace pif
