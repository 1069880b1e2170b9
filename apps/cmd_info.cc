// `pif info DATASET.pif`: what a dataset holds: header, chunk sizes by type, the PSNR the encoder
// reached, mask and depth, metadata keys. Reads (and so verifies) the whole file.
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>

#include "apps/command.h"
#include "pif/io/atomic_file.h"
#include "pif/io/pif_file.h"
#include "pif/sh_order.h"

namespace pif {
namespace {

// Options of `pif info`.
struct InfoOptions {
  std::string path;   // the .pif file
  bool json = false;  // print JSON

  bool Check(std::string* why) const {
    if (path.empty()) return *why = "name a .pif file: pif info DATASET.pif", false;
    return true;
  }
};

nlohmann::ordered_json Describe(const PifDataset& ds, const std::vector<PifChunkInfo>& chunks,
                                const std::string& path, size_t file_bytes) {
  const PifHeader& h = ds.header;
  nlohmann::ordered_json j;
  j["file"] = path;
  j["file_bytes"] = file_bytes;
  j["version"] = std::to_string(h.version_major) + "." + std::to_string(h.version_minor);
  j["width"] = h.width, j["height"] = h.height, j["channels"] = h.channels, j["lmax"] = h.lmax;
  j["maps"] = ds.maps.map_count();
  j["basis"] = PifBasisName(h.basis), j["light_frame"] = PifLightFrameName(h.light_frame);
  j["colour_space"] = PifColourSpaceName(h.colour_space), j["units"] = PifUnitsName(h.units);
  j["tile_px"] = h.tile_blocks * 8, j["tiles"] = h.tiles_x() * h.tiles_y();
  size_t scene = ds.mask.size();
  for (uint8_t m : ds.mask) scene -= m ? 0 : 1;
  j["mask"] =
      ds.mask.empty() ? nlohmann::json(nullptr) : nlohmann::json(double(scene) / ds.mask.size());
  j["depth"] = !ds.depth_m.empty();
  // Per-block SH orders (ORDR): blocks per order and the mean coefficients per channel.
  if (!ds.maps.block_lmax.empty()) {
    std::vector<int> per_order(h.lmax + 1, 0);
    for (uint8_t l : ds.maps.block_lmax) ++per_order[l];
    j["blocks_per_order"] = per_order;
    j["mean_coeffs"] = MeanCoeffs(ds.maps.block_lmax);
  } else {
    j["blocks_per_order"] = nullptr;
  }
  std::map<std::string, std::pair<int, uint64_t>> by_type;
  for (const PifChunkInfo& c : chunks) {
    auto& e = by_type[c.type];
    e.first += 1, e.second += c.length + 12;
  }
  nlohmann::ordered_json cj = nlohmann::json::object();
  for (const auto& [type, e] : by_type) cj[type] = {{"count", e.first}, {"bytes", e.second}};
  j["chunks"] = cj;
  j["encoder"] =
      ds.encoder_json.empty() ? nlohmann::json(nullptr) : nlohmann::json::parse(ds.encoder_json);
  nlohmann::json keys = nlohmann::json::array();
  if (!ds.metadata_json.empty()) {
    const nlohmann::json meta = nlohmann::json::parse(ds.metadata_json);
    if (meta.is_object())
      for (const auto& [key, value] : meta.items()) keys.push_back(key);
  }
  j["metadata_keys"] = keys;
  return j;
}

class InfoCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("dataset", o_.path, "the .pif file")->required();
    app->add_flag("--json", o_.json, "print JSON");
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    PifDataset ds;
    std::vector<PifChunkInfo> chunks;
    std::string bytes;
    Status s = ReadFile(o_.path, &bytes);
    if (!s.ok()) return s;
    if (!(s = ParsePif(bytes, o_.path, &ds, &chunks)).ok()) return s;
    const nlohmann::ordered_json j = Describe(ds, chunks, o_.path, bytes.size());
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
      return Status::Ok();
    }
    ctx.out << o_.path << ": pif " << j["version"].get<std::string>() << ", " << ds.header.width
            << "x" << ds.header.height << " px, " << ds.header.channels << " channels, lmax "
            << ds.header.lmax << " (" << j["maps"] << " maps), " << bytes.size() << " bytes\n";
    ctx.out << "  basis " << j["basis"].get<std::string>() << ", light frame "
            << j["light_frame"].get<std::string>() << ", colour "
            << j["colour_space"].get<std::string>() << ", units " << j["units"].get<std::string>()
            << ", tiles " << j["tiles"] << " of " << j["tile_px"] << " px\n";
    if (!j["blocks_per_order"].is_null())
      ctx.out << "  per-block order: blocks per band 0.." << ds.header.lmax << " "
              << j["blocks_per_order"].dump() << ", mean " << j["mean_coeffs"].get<double>()
              << " coefficients per channel\n";
    for (const auto& [type, e] : j["chunks"].items())
      ctx.out << "  chunk " << type << ": " << e["count"] << " x, " << e["bytes"] << " bytes\n";
    if (!j["encoder"].is_null())
      ctx.out << "  encoder: " << j["encoder"]["mode"].get<std::string>() << ", psnr_db "
              << j["encoder"]["psnr_db"] << " at " << j["encoder"]["test_lights"]
              << " test lights, step " << j["encoder"]["step"] << "\n";
    ctx.out << "  mask: "
            << (ds.mask.empty() ? std::string("none") : j["mask"].dump() + " of pixels in scene")
            << ", depth: " << (ds.depth_m.empty() ? "none" : "yes")
            << ", metadata keys: " << j["metadata_keys"].dump() << "\n";
    return Status::Ok();
  }

 private:
  InfoOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeInfoCommand() { return std::make_unique<InfoCommand>(); }

}  // namespace pif
