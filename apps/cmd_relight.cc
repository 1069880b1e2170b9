// `pif relight DATASET.pif --light dir:x,y,z[:r,g,b] ... --out IMAGE.png|.exr [--exposure EV]`:
// a dataset under any number of coloured directional lights (directions in the `.lp` convention).
#include <cmath>
#include <filesystem>
#include <ostream>
#include <sstream>

#include "apps/command.h"
#include "pif/io/image_file.h"
#include "pif/io/lp_file.h"
#include "pif/io/pif_file.h"
#include "pif/io/rti_relight.h"

namespace pif {
namespace {

// Options of `pif relight`.
struct RelightCommandOptions {
  std::string dataset;              // input .pif
  std::vector<std::string> lights;  // "dir:x,y,z[:r,g,b]" each
  std::string out_path;             // .png or .exr
  double exposure_ev = 0.0;         // exposure in stops (x 2^EV in linear light)
  int threads = 2;                  // worker threads

  bool Check(std::string* why) const {
    if (dataset.empty()) return *why = "name the dataset: pif relight DATASET.pif ...", false;
    if (lights.empty()) return *why = "give at least one --light dir:x,y,z[:r,g,b]", false;
    if (out_path.empty()) return *why = "give --out IMAGE.png or IMAGE.exr", false;
    if (!std::isfinite(exposure_ev) || std::fabs(exposure_ev) > 30) {
      return *why = "--exposure must be within +-30 EV", false;
    }
    if (threads < 1) return *why = "--threads must be >= 1", false;
    return true;
  }
};

class RelightCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("dataset", o_.dataset, "dataset (.pif)");
    app->add_option("--light", o_.lights,
                    "directional light dir:x,y,z[:r,g,b] (.lp frame: x right, y up, z to camera)");
    app->add_option("--out", o_.out_path, "output image: .png (sRGB) or .exr (linear)");
    app->add_option("--exposure", o_.exposure_ev, "exposure (EV)")->capture_default_str();
    app->add_option("--threads", o_.threads, "worker threads")->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    std::vector<DirectionalLight> lights;
    for (const std::string& spec : o_.lights) {
      DirectionalLight l;
      Status s = ParseLightSpec(spec, &l);
      if (!s.ok()) return s;
      lights.push_back(l);
    }
    const std::string ext = std::filesystem::path(o_.out_path).extension().string();
    if (ext != ".png" && ext != ".exr") {
      return Status::InvalidInput("--out '" + o_.out_path + "' must end in .png or .exr");
    }
    PifDataset ds;
    Status s = ReadPifFile(o_.dataset, &ds);
    if (!s.ok()) return s;
    const ShMaps maps = DecodePifMaps(ds, o_.threads);
    PlanarImage linear = RelightLinear(maps, ds.header.colour_space, lights, o_.threads);
    const float gain = static_cast<float>(std::exp2(o_.exposure_ev));
    for (float& v : linear.data()) v *= gain;
    if (ext == ".png") LinearToSrgb(&linear);
    s = WriteImage(o_.out_path, linear);
    if (!s.ok()) return s;
    ctx.out << "wrote " << o_.out_path << " (" << maps.width() << "x" << maps.height() << ", "
            << lights.size() << " light" << (lights.size() == 1 ? "" : "s") << ")\n";
    return Status::Ok();
  }

 private:
  RelightCommandOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeRelightCommand() { return std::make_unique<RelightCommand>(); }

}  // namespace pif
