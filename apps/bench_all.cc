// `pif bench all --out DIR`: every bench that reports speed against error, run in-process, and one
// report a person reads: DIR/report.md, PNG plots, DIR/results.json. Sections: the per-block order
// against fixed orders on a glossy and a matte scene (bench adaptive), the RTI capture made by
// others leave-one-out (bench rti, when ../shared is present), the user's chain (bench pipeline),
// the tracker's variants (bench tracker), the calibration with true and estimated inputs (bench
// calibration), relighting speed (bench relight) and the SH fit on hard light sets.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "apps/command.h"
#include "apps/report_plot.h"
#include "apps/stability_cases.h"
#include "pif/io/atomic_file.h"

namespace pif {
namespace {

using Json = nlohmann::ordered_json;
namespace fs = std::filesystem;

// Options of `pif bench all`.
struct BenchAllOptions {
  std::string out_dir;                                     // where the report goes
  std::string dome = "../shared/data/rti-dome-synthetic";  // RTI capture for leave-one-out
  bool quick = false;  // small scenes, no pipeline/tracker/calibration (the test suite's run)
  std::string threads = "2";
};

// One bench run in-process: its arguments, its JSON and its time.
struct Section {
  std::string name;
  std::vector<std::string> args;  // after "pif"
  Json result;                    // parsed --json output, or {"skipped": why}
  double seconds = 0.0;
};

std::string Machine() {
  std::ifstream in("/proc/cpuinfo");
  std::string line, model = "unknown CPU";
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      model = line.substr(line.find(':') + 2);
      break;
    }
  return model + ", " + std::to_string(std::thread::hardware_concurrency()) + " threads";
}

const char* BuildType() {
#ifdef NDEBUG
  return "optimised (NDEBUG)";
#else
  return "debug (assertions on)";
#endif
}

std::string CommandLine(const std::vector<std::string>& args) {
  std::string s = "build/pif";
  for (const std::string& a : args) s += " " + (a.empty() ? std::string("\"\"") : a);
  return s;
}

// Runs one section; a failure becomes {"error": line} and the report goes on.
void RunSection(Section* s, std::ostream& err, int index, int total) {
  const auto t0 = std::chrono::steady_clock::now();
  err << "[" << index << "/" << total << "] " << s->name << ": " << CommandLine(s->args) << "\n"
      << std::flush;
  std::vector<std::string> argv = {"pif", "-q"};
  argv.insert(argv.end(), s->args.begin(), s->args.end());
  std::ostringstream out, e;
  const int code = RunPif(argv, out, e);
  s->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (code != 0) {
    s->result = {{"error", e.str()}};
  } else {
    try {
      s->result = Json::parse(out.str());
    } catch (const std::exception&) {
      s->result = {{"error", "no JSON from " + s->name}};
    }
  }
  err << "[" << index << "/" << total << "] " << s->name << " done in " << s->seconds << " s\n"
      << std::flush;
}

// Rate-distortion series (bytes, PSNR) of every config of a bench adaptive result.
std::vector<PlotSeries> RdSeries(const Json& adaptive, const char* x_key) {
  std::vector<PlotSeries> out;
  if (!adaptive.contains("configs")) return out;
  for (const Json& c : adaptive["configs"]) {
    PlotSeries s;
    s.name = c["config"].get<std::string>();
    for (const Json& r : c["rows"]) s.points.emplace_back(r[x_key].get<double>(), r["psnr_db"]);
    out.push_back(s);
  }
  return out;
}

std::string F(const Json& v, int digits = 3) {
  if (!v.is_number()) return v.is_null() ? "n/a" : v.dump();
  std::ostringstream s;
  s.precision(digits);
  s << std::fixed << v.get<double>();
  return s.str();
}

// The report's table of a bench adaptive result: one row per config and quality.
void AdaptiveTable(const Json& a, std::ostream& md) {
  if (!a.contains("configs")) {
    md << "Not measured: " << a.dump() << "\n\n";
    return;
  }
  md << "| config | quality | bytes | PSNR dB | uncoded dB | max err | coeffs/px | encode s | "
        "decode s | relight ms |\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const Json& c : a["configs"])
    for (const Json& r : c["rows"])
      md << "| " << c["config"].get<std::string>() << " | " << F(r["quality"], 0) << " | "
         << r["bytes"] << " | " << F(r["psnr_db"], 2) << " | " << F(r["uncoded_psnr_db"], 2)
         << " | " << F(r["max_abs_err"], 3) << " | " << F(r["mean_coeffs"], 1) << " | "
         << F(r["encode_s"], 2) << " | " << F(r["decode_s"], 3) << " | " << F(r["relight_ms"], 1)
         << " |\n";
  md << "\nReference fixed 25 at quality " << F(a["reference"]["quality"], 0) << ": "
     << a["reference"]["bytes"] << " bytes, " << F(a["reference"]["psnr_db"], 2)
     << " dB. Oracle (fixed 25 uncoded) " << F(a["oracle_psnr_db"], 2)
     << " dB; the adaptive model uncoded " << F(a["adaptive_oracle_psnr_db"], 2) << " dB at "
     << F(a["adaptive_oracle_mean_coeffs"], 1) << " coefficients per pixel; adaptive at the "
     << "reference's bytes " << F(a["adaptive_psnr_db"], 2) << " dB; bytes saved at the "
     << "reference's PSNR "
     << (a.value("adaptive_bytes_saving_is_lower_bound", false) ? "at least " : "")
     << F(a["adaptive_bytes_saving"], 3) << " (lmax-4 cap "
     << (a.value("adaptive_lmax4_bytes_saving_is_lower_bound", false) ? "at least " : "")
     << F(a["adaptive_lmax4_bytes_saving"], 3) << "); nearest-sample relighting "
     << F(a["nearest_sample_psnr_db"], 2) << " dB.\n\n";
  if (a.contains("rti_baselines")) {
    md << "The RTI tools' bases fitted the usual way (per pixel and channel, unweighted least "
          "squares; bytes as their files store them, 8 bits per coefficient):\n\n| basis | "
          "PSNR dB | bytes |\n|---|---|---|\n";
    for (auto it = a["rti_baselines"].begin(); it != a["rti_baselines"].end(); ++it)
      md << "| " << it.key() << " | " << F((*it)["psnr_db"], 2) << " | " << (*it)["bytes"]
         << " |\n";
    md << "\n";
  }
}

void DomeTable(const Json& fixed, const Json& adaptive, std::ostream& md) {
  if (!fixed.contains("rows")) {
    md << "Not measured: " << fixed.dump() << "\n\n";
    return;
  }
  md << "| model | lmax | LOO PSNR dB | worst light dB | bytes | coeffs/px | build s |\n"
        "|---|---|---|---|---|---|---|\n";
  for (const Json* set : {&fixed, &adaptive})
    if (set->contains("rows"))
      for (const Json& r : (*set)["rows"])
        md << "| " << r.value("order", "fixed") << " | " << r["lmax"] << " | "
           << F(r["loo_psnr_db"], 2) << " | " << F(r["loo_min_db"], 2) << " | " << r["bytes"]
           << " | "
           << F(r.value("mean_coeffs",
                        Json(double(r["lmax"].get<int>() + 1) * (r["lmax"].get<int>() + 1))),
                1)
           << " | " << F(r["build_s"], 2) << " |\n";
  if (fixed.contains("baselines"))  // the RTI tools' bases, fitted the usual way, left one out
    for (auto it = fixed["baselines"].begin(); it != fixed["baselines"].end(); ++it)
      md << "| " << it.key() << " (usual fit) | | " << F((*it)["loo_psnr_db"], 2) << " | "
         << F((*it)["loo_min_db"], 2) << " | " << (*it)["bytes"] << " (raw 8-bit) | | |\n";
  md << "\nRelight's best on this capture (HSH-9, from the earlier issue's table): 21.19 dB mean, "
        "worst light 18.84 dB; the hsh_9 row above is the same fit measured here.\n\n";
}

void TrackerTable(const Json& t, std::ostream& md) {
  if (!t.contains("variants")) {
    md << "Not measured: " << t.dump() << "\n\n";
    return;
  }
  md << "| variant | median deg | p95 deg | ms per frame | accepted |\n|---|---|---|---|---|\n";
  for (auto it = t["variants"].begin(); it != t["variants"].end(); ++it)
    md << "| " << it.key() << " | " << F((*it)["median_deg"]) << " | " << F((*it)["p95_deg"])
       << " | " << F((*it)["ms_per_frame"], 2) << " | " << F((*it)["accepted_frac"], 2) << " |\n";
  md << "\n";
}

// Keys of a result printed as a two-column table (those present).
void KeyTable(const Json& j, const std::vector<std::string>& keys, std::ostream& md) {
  if (j.contains("error") || j.contains("skipped")) {
    md << "Not measured: " << j.dump() << "\n\n";
    return;
  }
  md << "| figure | value |\n|---|---|\n";
  for (const std::string& k : keys)
    if (j.contains(k))
      md << "| `" << k << "` | " << (j[k].is_number() ? F(j[k], 4) : j[k].dump()) << " |\n";
  md << "\n";
}

void StabilityTable(const Json& rows, std::ostream& md) {
  md << "| case | lights | condition | solved condition | lambda | max abs coeff | RMS err sampled "
        "| RMS err hemisphere | kept |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const Json& r : rows)
    md << "| " << r["case"].get<std::string>() << " | " << r["lights"] << " | "
       << (r["condition"].is_null() ? "inf" : F(r["condition"], 0)) << " | "
       << F(r["condition_regularized"], 0) << " | " << r["lambda"].get<double>() << " | "
       << F(r["max_abs_coeff"], 3) << " | " << F(r["rms_err_sampled"], 4) << " | "
       << F(r["rms_err_hemisphere"], 4) << " | " << r["kept_samples"] << " |\n";
  md << "\n";
}

class BenchAllCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override {
    app->add_option("--out", o_.out_dir, "report folder (report.md, PNG plots, results.json)");
    app->add_option("--dome", o_.dome, "RTI capture for leave-one-out (skipped when absent)")
        ->capture_default_str();
    app->add_flag("--quick", o_.quick, "small scenes; no pipeline, tracker or calibration");
    app->add_option("--threads", o_.threads, "worker threads")->capture_default_str();
  }

  Status Run(CommandContext& ctx) override {
    if (o_.out_dir.empty()) return Status::InvalidInput("give --out DIR for the report");
    std::error_code ec;
    fs::create_directories(o_.out_dir, ec);
    if (ec || !fs::is_directory(o_.out_dir))
      return Status::IoError("cannot create the report folder '" + o_.out_dir + "'");
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<Section> sections = Plan();
    for (size_t i = 0; i < sections.size(); ++i)
      RunSection(&sections[i], ctx.err, int(i) + 1, int(sections.size()) + 1);
    ctx.err << "[" << sections.size() + 1 << "/" << sections.size() + 1
            << "] fit stability on hard light sets\n";
    const Json stability = MeasureFitStability(1);
    std::map<std::string, const Section*> by;
    for (const Section& s : sections) by[s.name] = &s;
    const double total_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Json results = Summary(by, stability, total_s);
    if (Status s = Plots(by); !s.ok()) return s;
    if (Status s = WriteFileAtomically(Path("results.json"), results.dump(2) + "\n"); !s.ok())
      return s;
    if (Status s = WriteFileAtomically(Path("report.md"), Report(sections, by, stability, results));
        !s.ok())
      return s;
    ctx.out << "wrote " << Path("report.md") << " and results.json in " << total_s << " s\n";
    return Status::Ok();
  }

 private:
  std::string Path(const std::string& name) const { return (fs::path(o_.out_dir) / name).string(); }

  std::vector<Section> Plan() const {
    const std::vector<std::string> small = {"--width",    "128", "--height",      "64",
                                            "--lights",   "100", "--test-lights", "8",
                                            "--lmax-max", "6",   "--quality",     "40,60,75"};
    std::vector<std::string> adaptive = {"bench", "adaptive", "--json", "--threads", o_.threads};
    if (o_.quick) {
      adaptive.insert(adaptive.end(), small.begin(), small.end());
    } else {
      adaptive.insert(adaptive.end(), {"--quality", "35,50,65"});
    }
    std::vector<std::string> matte = adaptive;
    matte.push_back("--matte");
    std::vector<Section> s = {{"adaptive_glossy", adaptive}, {"adaptive_matte", matte}};
    const std::string dome = o_.quick ? "" : o_.dome;
    s.push_back({"dome_fixed", {"bench", "rti", "--json", "--data", dome, "--lmax", "2,3,4,5"}});
    s.push_back({"dome_adaptive",
                 {"bench", "rti", "--json", "--data", dome, "--lmax", "5", "--order", "auto",
                  "--baselines", "false"}});
    std::vector<std::string> relight = {"bench", "relight", "--json"};
    if (o_.quick)
      relight.insert(relight.end(), {"--width", "256", "--height", "64", "--fit-width", "0"});
    s.push_back({"relight", relight});
    if (!o_.quick) {
      s.push_back({"pipeline", {"bench", "pipeline", "--json"}});
      s.push_back({"tracker",
                   {"bench", "tracker", "--json", "--frames", "24", "--width", "960", "--height",
                    "540", "--real", ""}});
      s.push_back({"calibration", {"bench", "calibration", "--json"}});
    }
    return s;
  }

  Json Summary(const std::map<std::string, const Section*>& by, const Json& stability,
               double total_s) const {
    const Json& glossy = by.at("adaptive_glossy")->result;
    Json r;
    r["machine"] = Machine();
    r["build_type"] = BuildType();
    r["command"] =
        std::string("build/pif bench all --out ") + o_.out_dir + (o_.quick ? " --quick" : "");
    r["adaptive_bytes_saving"] = glossy.value("adaptive_bytes_saving", Json(nullptr));
    r["oracle_psnr_db"] = glossy.value("oracle_psnr_db", Json(nullptr));
    r["adaptive_psnr_db"] = glossy.value("adaptive_psnr_db", Json(nullptr));
    r["adaptive_oracle_psnr_db"] = glossy.value("adaptive_oracle_psnr_db", Json(nullptr));
    // The default model of `pif build --images --lp` (lmax 4, fixed order) leave-one-out.
    r["dome_loo_psnr_db"] = nullptr;
    const Json& dome = by.at("dome_fixed")->result;
    if (dome.contains("rows"))
      for (const Json& row : dome["rows"])
        if (row["lmax"] == 4) r["dome_loo_psnr_db"] = row["loo_psnr_db"];
    Json baselines = Json::object();
    if (glossy.contains("configs"))
      for (const Json& c : glossy["configs"]) {
        const std::string name = c["config"];
        if (name.rfind("fixed_", 0) != 0) continue;
        Json b;
        b["coeffs"] = std::stoi(name.substr(6));
        b["rows"] = c["rows"];
        baselines[name] = b;
      }
    baselines["nearest_sample"] = {
        {"psnr_db", glossy.value("nearest_sample_psnr_db", Json(nullptr))}};
    if (glossy.contains("rti_baselines"))
      for (auto it = glossy["rti_baselines"].begin(); it != glossy["rti_baselines"].end(); ++it)
        baselines[it.key()] = *it;
    if (dome.contains("rows"))
      for (const Json& row : dome["rows"])
        baselines["dome_fixed_lmax" + std::to_string(row["lmax"].get<int>())] = {
            {"loo_psnr_db", row["loo_psnr_db"]},
            {"loo_min_db", row["loo_min_db"]},
            {"bytes", row["bytes"]}};
    if (dome.contains("baselines"))
      for (auto it = dome["baselines"].begin(); it != dome["baselines"].end(); ++it)
        baselines["dome_" + it.key()] = {{"loo_psnr_db", (*it)["loo_psnr_db"]},
                                         {"loo_min_db", (*it)["loo_min_db"]},
                                         {"bytes", (*it)["bytes"]}};
    baselines["relight_hsh9_dome"] = {{"loo_psnr_db", 21.19},
                                      {"loo_min_db", 18.84},
                                      {"source", "the earlier issue's table (relight-cli)"}};
    r["baselines"] = baselines;
    Json sections = Json::object();
    for (const auto& [name, s] : by)
      sections[name] = {
          {"command", CommandLine(s->args)}, {"seconds", s->seconds}, {"result", s->result}};
    r["sections"] = sections;
    r["stability"] = stability;
    r["total_s"] = total_s;
    return r;
  }

  Status Plots(const std::map<std::string, const Section*>& by) const {
    for (const char* scene : {"glossy", "matte"}) {
      const Json& a = by.at(std::string("adaptive_") + scene)->result;
      if (!a.contains("configs")) continue;
      PlotSpec rd{std::string("relit PSNR against bytes, ") + scene + " scene (true renders)",
                  "bytes (log)", "PSNR dB", true};
      if (Status s =
              WriteLinePlot(Path(std::string("rd_") + scene + ".png"), rd, RdSeries(a, "bytes"));
          !s.ok())
        return s;
      PlotSpec enc{std::string("relit PSNR against encode time, ") + scene, "encode s (log)",
                   "PSNR dB", true};
      if (Status s = WriteLinePlot(Path(std::string("encode_") + scene + ".png"), enc,
                                   RdSeries(a, "encode_s"));
          !s.ok())
        return s;
      PlotSpec rel{std::string("relit PSNR against relight time, ") + scene,
                   "relight ms per frame (log)", "PSNR dB", true};
      if (Status s = WriteLinePlot(Path(std::string("relight_") + scene + ".png"), rel,
                                   RdSeries(a, "relight_ms"));
          !s.ok())
        return s;
    }
    const Json& dome = by.at("dome_fixed")->result;
    if (dome.contains("rows")) {
      std::vector<PlotSeries> series(1, PlotSeries{"fixed order", {}});
      for (const Json& r : dome["rows"])
        series[0].points.emplace_back(r["bytes"], r["loo_psnr_db"]);
      const Json& auto_rows = by.at("dome_adaptive")->result;
      if (auto_rows.contains("rows")) {
        series.push_back({"per-block order", {}});
        for (const Json& r : auto_rows["rows"])
          series.back().points.emplace_back(r["bytes"], r["loo_psnr_db"]);
      }
      PlotSpec spec{"rti-dome-synthetic leave-one-out PSNR against bytes", "bytes (log)",
                    "LOO PSNR dB", true};
      if (Status s = WriteLinePlot(Path("rd_dome.png"), spec, series); !s.ok()) return s;
    }
    if (by.count("tracker") && by.at("tracker")->result.contains("variants")) {
      std::vector<PlotSeries> series;
      const Json& v = by.at("tracker")->result["variants"];
      for (auto it = v.begin(); it != v.end(); ++it)
        series.push_back({it.key(), {{(*it)["ms_per_frame"], (*it)["median_deg"]}}});
      PlotSpec spec{"tracker: median error against time per frame", "ms per frame (log)",
                    "median error deg", true};
      if (Status s = WriteLinePlot(Path("tracker.png"), spec, series); !s.ok()) return s;
    }
    return Status::Ok();
  }

  std::string Report(const std::vector<Section>& sections,
                     const std::map<std::string, const Section*>& by, const Json& stability,
                     const Json& r) const {
    std::ostringstream md;
    md << "# pif bench all\n\nMachine: " << r["machine"].get<std::string>() << "; build "
       << r["build_type"].get<std::string>() << ". Reproduce with `"
       << r["command"].get<std::string>() << "` (" << F(r["total_s"], 0) << " s).\n\n";
    md << "## Headline\n\n| figure | value |\n|---|---|\n"
       << "| `adaptive_bytes_saving` (glossy scene, against fixed 25 at equal PSNR) | "
       << F(r["adaptive_bytes_saving"]) << " |\n"
       << "| `oracle_psnr_db` (fixed 25 from true renders, uncoded) | " << F(r["oracle_psnr_db"], 2)
       << " |\n| `adaptive_oracle_psnr_db` (per-block order, uncoded) | "
       << F(r["adaptive_oracle_psnr_db"], 2) << " |\n"
       << "| `adaptive_psnr_db` (coded, at fixed 25's bytes) | " << F(r["adaptive_psnr_db"], 2)
       << " |\n| `dome_loo_psnr_db` (default build, leave-one-out) | "
       << F(r["dome_loo_psnr_db"], 2) << " |\n\n";
    auto cmd = [&](const std::string& name) {
      const Section* s = by.at(name);
      return "`" + CommandLine(s->args) + "` (" + F(Json(s->seconds), 1) + " s)";
    };
    md << "## Model only what a scene needs: glossy scene with cast shadows\n\n"
       << cmd("adaptive_glossy")
       << "\n\n![rd](rd_glossy.png)\n![encode](encode_glossy.png)\n![relight](relight_glossy.png)"
          "\n\n";
    AdaptiveTable(by.at("adaptive_glossy")->result, md);
    md << "## Matte scene\n\n" << cmd("adaptive_matte") << "\n\n![rd](rd_matte.png)\n\n";
    AdaptiveTable(by.at("adaptive_matte")->result, md);
    md << "## rti-dome-synthetic, leave-one-out\n\n"
       << cmd("dome_fixed") << "; " << cmd("dome_adaptive") << "\n\n";
    if (by.at("dome_fixed")->result.contains("rows")) md << "![dome](rd_dome.png)\n\n";
    DomeTable(by.at("dome_fixed")->result, by.at("dome_adaptive")->result, md);
    if (by.count("pipeline")) {
      md << "## The user's chain (synthetic rig, nothing from the truth)\n\n"
         << cmd("pipeline") << "\n\n";
      KeyTable(
          by.at("pipeline")->result,
          {"relit_psnr_db", "relit_psnr_covered_db", "oracle_psnr_db", "oracle_psnr_covered_db",
           "truth_lights_psnr_db", "truth_rig_psnr_db", "tracker_median_deg", "tracker_p95_deg",
           "sphere_center_mm_err", "plane_normal_deg_err", "build_s", "total_s", "peak_rss_mb",
           "resampling", "near_light_model"},
          md);
    }
    if (by.count("tracker")) {
      md << "## Tracker: error against time per frame\n\n"
         << cmd("tracker") << "\n\n![tracker](tracker.png)\n\n";
      TrackerTable(by.at("tracker")->result, md);
      if (by.at("tracker")->result.contains("estimated_rig_calibration"))
        md << "With the rig calibrated from the same capture: `"
           << by.at("tracker")->result["estimated_rig_calibration"].dump() << "`\n\n";
    }
    if (by.count("calibration")) {
      md << "## Calibration: true and estimated inputs\n\n" << cmd("calibration") << "\n\n";
      KeyTable(by.at("calibration")->result,
               {"sphere_center_mm_err", "sphere_center_mm_err_calibrated_camera",
                "sphere_center_mm_err_radii_known", "plane_normal_deg_err",
                "plane_normal_deg_err_calibrated_camera", "radius_rel_err",
                "radius_rel_err_calibrated_camera", "focal_rel_err", "camera_rms_px"},
               md);
    }
    md << "## Relighting speed\n\n" << cmd("relight") << "\n\n";
    KeyTable(by.at("relight")->result,
             {"width", "height", "coeffs", "relight_ms", "stream_ms", "relight_over_stream",
              "relight_gb_per_s", "relight_max_abs_err"},
             md);
    md << "## Stability of the SH fit on hard light sets (lmax 4, ShFitter)\n\n";
    StabilityTable(stability, md);
    md << "## Sections\n\n| section | seconds |\n|---|---|\n";
    for (const Section& s : sections)
      md << "| " << s.name << " | " << F(Json(s.seconds), 1) << " |\n";
    return md.str();
  }

  BenchAllOptions o_;
};

}  // namespace

std::unique_ptr<Command> MakeBenchAllCommand() { return std::make_unique<BenchAllCommand>(); }

}  // namespace pif
