// `pif relight DATASET.pif --light SPEC ... --out IMAGE.png|.exr [--exposure EV]`: a dataset under
// any number of coloured lights of any kind (dir, point, spot, projector, env;
// dataset/rti_relight.h LightSpec, docs/relight.md), added in linear light.
#include <cmath>
#include <filesystem>
#include <ostream>
#include <sstream>

#include "apps/command.h"
#include "capture/dataset_relight.h"
#include "dataset/rti_relight.h"
#include "pif/io/image_file.h"
#include "pif/io/lp_file.h"
#include "pif/io/pif_file.h"
#include "pif/srgb.h"

namespace pif {
namespace {

// Options of `pif relight`.
struct RelightCommandOptions {
  std::string dataset;              // input .pif
  std::vector<std::string> lights;  // light specs (LightSpec)
  std::string out_path;             // .png or .exr
  double exposure_ev = 0.0;         // exposure in stops (x 2^EV in linear light)
  int threads = 2;                  // worker threads
  std::string points = "auto";      // where local lights see each pixel (PixelPointSource)

  bool Check(std::string* why) const {
    if (dataset.empty()) return *why = "name the dataset: pif relight DATASET.pif ...", false;
    if (lights.empty()) return *why = "give at least one --light (e.g. dir:0,0,1)", false;
    if (out_path.empty()) return *why = "give --out IMAGE.png or IMAGE.exr", false;
    if (!std::isfinite(exposure_ev) || std::fabs(exposure_ev) > 30) {
      return *why = "--exposure must be within +-30 EV", false;
    }
    if (threads < 1) return *why = "--threads must be >= 1", false;
    PixelPointSource p;
    if (!ParsePixelPointSource(points, &p))
      return *why = "--points must be auto, depth, rig or heightfield", false;
    return true;
  }
};

class RelightCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("dataset", o_.dataset, "dataset (.pif)");
    app->add_option("--light", o_.lights,
                    "light, repeatable: dir:x,y,z[:r,g,b] (.lp frame); point:x,y,z[:r,g,b], "
                    "spot:x,y,z:ax,ay,az:angle_deg[:falloff_deg][:r,g,b], "
                    "projector:x,y,z:ax,ay,az:fov_deg:SLIDE.png (metres, table frame); "
                    "env:MAP.exr (equirectangular, z up)");
    app->add_option("--out", o_.out_path, "output image: .png (sRGB) or .exr (linear)");
    app->add_option("--exposure", o_.exposure_ev, "exposure (EV)")->capture_default_str();
    app->add_option("--threads", o_.threads, "worker threads")->capture_default_str();
    app->add_option("--points", o_.points,
                    "pixels' 3-D points for point/spot/projector lights: auto (depth map, else "
                    "the rig's spheres and table), depth, rig, heightfield (from the normals)")
        ->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    std::vector<LightSpec> lights;
    for (const std::string& spec : o_.lights) {
      LightSpec l;
      Status s = ParseAnyLightSpec(spec, &l);
      if (!s.ok()) return s;
      lights.push_back(std::move(l));
    }
    const std::string ext = std::filesystem::path(o_.out_path).extension().string();
    if (ext != ".png" && ext != ".exr") {
      return Status::InvalidInput("--out '" + o_.out_path + "' must end in .png or .exr");
    }
    PifDataset ds;
    ShMaps maps;
    Status s = ReadAndDecodePifFile(o_.dataset, &ds, &maps, o_.threads);
    if (!s.ok()) return s;
    PixelPointSource points = PixelPointSource::kAuto;
    ParsePixelPointSource(o_.points, &points);  // checked in Check()
    PlanarImage linear;
    DatasetRelightReport report;
    s = RelightDataset(ds, maps, lights, o_.threads, &linear, &report, points);
    if (!s.ok()) return s;
    const float gain = static_cast<float>(std::exp2(o_.exposure_ev));
    for (float& v : linear.data()) v *= gain;
    if (ext == ".png") LinearToSrgb(&linear);
    s = WriteImage(o_.out_path, linear);
    if (!s.ok()) return s;
    ctx.out << "wrote " << o_.out_path << " (" << maps.width() << "x" << maps.height() << ", "
            << lights.size() << " light" << (lights.size() == 1 ? "" : "s");
    if (report.local)
      ctx.out << "; " << report.local << " local, pixels placed on the " << report.points_source
              << ", colour 1 = a unit light at " << report.unit_distance_m << " m";
    ctx.out << ")\n";
    return Status::Ok();
  }

 private:
  RelightCommandOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeRelightCommand() { return std::make_unique<RelightCommand>(); }

}  // namespace pif
