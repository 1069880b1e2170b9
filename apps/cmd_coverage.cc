// `pif coverage INPUT --out coverage.png [--json]`: how well a capture's light directions cover the
// hemisphere. INPUT is an RTI .lp file (directions in its frame, z towards the camera as the pole)
// or a session folder with track.json (accepted frames' directions; in the table frame, z up, when
// the folder's rig.json has a table plane, else in the .lp frame), or that track.json itself.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>

#include "apps/command.h"
#include "calibration/rig.h"
#include "capture/capture_session.h"
#include "capture/coverage.h"
#include "capture/light_log.h"
#include "pif/io/atomic_file.h"
#include "pif/io/lp_file.h"

namespace pif {
namespace {

namespace fs = std::filesystem;

constexpr double kDeg = M_PI / 180;

// Options of `pif coverage`.
struct CoverageCmdOptions {
  std::string input;  // .lp file, session folder or track.json
  std::string out;    // the PNG to write
  bool json = false;  // print JSON
  int gaps = 5;       // largest gaps listed and outlined
  // The grid and the covered threshold; from 10 degrees of elevation, as `pif capture` counts.
  CoverageOptions coverage = [] {
    CoverageOptions c;
    c.min_elevation_deg = 10;
    return c;
  }();

  bool Check(std::string* why) const {
    if (input.empty()) return *why = "name an .lp file or a session folder", false;
    if (out.empty()) return *why = "name the PNG to write: --out coverage.png", false;
    if (gaps < 0 || gaps > 50) return *why = "--gaps must be in [0, 50]", false;
    return coverage.Check(why);
  }
};

// The directions read from the input, with what the plot and the report say about them.
struct Directions {
  std::vector<Eigen::Vector3d> dirs;  // unit, z up
  std::vector<double> std_deg;        // per direction σ; -1 unknown
  std::map<std::string, int> rejected;
  std::string frame;       // "rti" or "table"
  std::string frame_line;  // for the plot
};

const char* kRtiFrame = "RTI .lp (x right, y up in the image, z towards the camera)";

Status LoadLp(const std::string& path, Directions* d) {
  std::vector<LpLight> lights;
  if (Status s = ReadLp(path, &lights); !s.ok()) return s;
  for (const LpLight& l : lights) d->dirs.push_back(LightDirFromLp(l.dir_lp));
  d->std_deg.assign(d->dirs.size(), -1);
  d->frame = "rti", d->frame_line = kRtiFrame;
  return Status::Ok();
}

// The rig of a session folder (its rig.json; none: no table), whose frame HemisphereDirOf uses.
Status FolderRig(const fs::path& folder, Rig* rig, Directions* d) {
  const fs::path rig_path = folder / "rig.json";
  if (fs::exists(rig_path))
    if (Status s = ReadRig(rig_path.string(), rig); !s.ok()) return s;
  if (rig->table)
    d->frame = "table", d->frame_line = "table (rig.json; z up off the table)";
  else
    d->frame = "rti", d->frame_line = kRtiFrame;
  return Status::Ok();
}

Status LoadTrack(const fs::path& track_path, Directions* d) {
  std::string text;
  if (Status s = ReadFile(track_path.string(), &text); !s.ok()) return s;
  LightLog log;
  if (Status s = ParseLightLog(text, track_path.string(), &log); !s.ok()) return s;
  Rig rig;
  if (Status s = FolderRig(track_path.parent_path(), &rig, d); !s.ok()) return s;
  for (const LightLogEntry& e : log.frames) {
    if (!e.accepted) {
      d->rejected[e.why.empty() ? "unknown" : e.why] += 1;
      continue;
    }
    d->dirs.push_back(HemisphereDirOf(rig, e.dir_in_cam));  // as the live session counts
    d->std_deg.push_back(e.dir_std_deg);
  }
  return Status::Ok();
}

Status Load(const std::string& input, Directions* d) {
  const fs::path p(input);
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    if (!fs::exists(p / "track.json"))
      return Status::NotFound(input + ": no track.json in this folder (want a session folder)");
    return LoadTrack(p / "track.json", d);
  }
  if (!fs::exists(p, ec)) return Status::NotFound(input + ": no such file or folder");
  if (p.extension() == ".json") return LoadTrack(fs::absolute(p), d);
  return LoadLp(input, d);
}

nlohmann::json Vec(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Azimuth and elevation (degrees) of a hemisphere direction (AzimuthElevationDeg).
nlohmann::json AzElDeg(const Eigen::Vector3d& v) {
  const Eigen::Vector2d ae = AzimuthElevationDeg(v);
  return {ae.x(), ae.y()};
}

nlohmann::ordered_json Report(const CoverageCmdOptions& o, const Directions& d,
                              const HemisphereCoverage& c, const CoveragePlotInput& plot) {
  nlohmann::ordered_json j;
  j["input"] = o.input, j["frame"] = d.frame;
  j["samples"] = c.samples().size();
  int below = 0;
  for (const Eigen::Vector3d& v : d.dirs) below += v.z() < 0;
  j["below_horizon"] = below;
  j["max_gap_deg"] = c.max_gap_deg();
  j["largest_gap_dir"] = Vec(c.largest_gap_dir());
  j["largest_gap_az_el_deg"] = AzElDeg(c.largest_gap_dir());
  j["covered_sr"] = c.covered_sr();
  j["covered_fraction"] = c.covered_sr() / c.zone_sr();
  j["covered_within_deg"] = o.coverage.covered_within_deg;
  j["min_elevation_deg"] = o.coverage.min_elevation_deg;
  j["zone_sr"] = c.zone_sr();
  j["grid_points"] = o.coverage.grid_points, j["grid_spacing_deg"] = c.grid_spacing_deg();
  nlohmann::ordered_json gaps = nlohmann::json::array();
  for (const CoverageGap& g : plot.gaps)
    gaps.push_back(
        {{"dir", Vec(g.dir)}, {"az_el_deg", AzElDeg(g.dir)}, {"radius_deg", g.radius_deg}});
  j["gaps"] = gaps;
  j["rejected"] = nlohmann::json::object();
  for (const auto& [why, n] : d.rejected) j["rejected"][why] = n;
  j["png"] = o.out;
  return j;
}

class CoverageCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("input", o_.input, "an .lp file, or a session folder holding track.json")
        ->required();
    app->add_option("--out", o_.out, "the PNG to write (equal-area plot of the hemisphere)")
        ->required();
    app->add_flag("--json", o_.json, "print JSON");
    app->add_option("--gaps", o_.gaps, "largest gaps to list and outline")->capture_default_str();
    app->add_option("--coverage.min_elevation_deg", o_.coverage.min_elevation_deg,
                    "directions lower than this over the horizon are no gap (degrees)")
        ->capture_default_str();
    app->add_option("--coverage.grid_points", o_.coverage.grid_points,
                    "Fibonacci grid points of the hemisphere")
        ->capture_default_str();
    app->add_option("--coverage.covered_within_deg", o_.coverage.covered_within_deg,
                    "a direction is covered within this angle of a sample")
        ->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    std::string why;
    if (!o_.Check(&why)) return Status::InvalidInput(why);
    Directions d;
    if (Status s = Load(o_.input, &d); !s.ok()) return s;
    HemisphereCoverage coverage(o_.coverage);
    for (const Eigen::Vector3d& v : d.dirs) coverage.Add(v);
    CoveragePlotInput plot = PlotInputOf(coverage, o_.gaps);
    plot.title = "light coverage: " + o_.input;
    plot.frame = d.frame_line, plot.dir_std_deg = d.std_deg, plot.rejected = d.rejected;
    if (Status s = RenderCoveragePlot(plot, o_.out); !s.ok()) return s;
    const nlohmann::ordered_json j = Report(o_, d, coverage, plot);
    if (o_.json) {
      ctx.out << j.dump(2) << "\n";
      return Status::Ok();
    }
    char line[160];
    std::snprintf(line, sizeof(line),
                  "max gap %.1f deg at az %.0f el %.0f, covered %.2f sr (%.1f%%)",
                  coverage.max_gap_deg(), j["largest_gap_az_el_deg"][0].get<double>(),
                  j["largest_gap_az_el_deg"][1].get<double>(), coverage.covered_sr(),
                  100 * j["covered_fraction"].get<double>());
    ctx.out << o_.input << ": " << j["samples"] << " directions (" << d.frame << " frame), " << line
            << ", rejected " << j["rejected"].dump() << "; wrote " << o_.out << "\n";
    return Status::Ok();
  }

 private:
  CoverageCmdOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeCoverageCommand() { return std::make_unique<CoverageCommand>(); }

}  // namespace pif
