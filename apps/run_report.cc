// The report of `pif run`: summary.json (the figures scripts read) and report.html, one
// self-contained page (images embedded as data URIs, no network) that a person reads: the coverage
// plot, the tracked against the true light directions, the relit images beside the true renders,
// the rate-distortion-speed table, the stage timings, and what to do next with a real camera.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/pipeline.h"
#include "capture/coverage.h"
#include "pif/io/atomic_file.h"

namespace pif {
namespace fs = std::filesystem;

namespace {

using Json = nlohmann::ordered_json;

std::string Base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (size_t i = 0; i < bytes.size(); i += 3) {
    const uint32_t b0 = static_cast<unsigned char>(bytes[i]);
    const uint32_t b1 = i + 1 < bytes.size() ? static_cast<unsigned char>(bytes[i + 1]) : 0;
    const uint32_t b2 = i + 2 < bytes.size() ? static_cast<unsigned char>(bytes[i + 2]) : 0;
    const uint32_t v = (b0 << 16) | (b1 << 8) | b2;
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < bytes.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? k[v & 63] : '=';
  }
  return out;
}

// An <img> of a PNG in the session folder, embedded; a note when the file is missing.
std::string Img(const PipelineOptions& o, const std::string& name, const std::string& alt) {
  std::ifstream in(SessionPath(o, name), std::ios::binary);
  if (!in) return "<p class=note>(" + name + " missing)</p>";
  std::ostringstream bytes;
  bytes << in.rdbuf();
  return "<img alt=\"" + alt + "\" src=\"data:image/png;base64," + Base64(bytes.str()) + "\">";
}

std::string Fixed(double v, int digits = 2) {
  if (v < -0.5 && v > -1.5) return "&ndash;";  // -1: not measured
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

Json Summary(const PipelineOptions& o, const PipelineSession& s) {
  Json j;
  j["tracker_median_deg"] = s.tracker.median_deg;
  j["tracker_p95_deg"] = s.tracker.p95_deg;
  j["coverage_max_gap_deg"] = s.showcase.coverage_max_gap_deg;
  j["relit_psnr_db"] = s.score.psnr_db;
  j["relit_psnr_covered_db"] = s.score.psnr_covered_db;
  j["relit_psnr_uncovered_db"] = s.score.psnr_uncovered_db;
  j["oracle_psnr_db"] = s.oracle.psnr_db;
  j["oracle_psnr_covered_db"] = s.oracle.psnr_covered_db;
  std::error_code ec;
  j["dataset_bytes"] = static_cast<int64_t>(fs::file_size(SessionPath(o, "scene.pif"), ec));
  j["codec_psnr_db"] = s.build.codec.psnr_db;
  j["frames_accepted"] = s.lights.accepted();
  j["frames_rejected"] = static_cast<int>(s.lights.frames.size()) - s.lights.accepted();
  j["frames_built"] = s.build.frames_used;
  j["light_model"] = BuildLightModelName(s.build.model);
  j["light_model_reason"] = s.build.model_reason;
  Json relit = Json::object();
  for (const ShowcaseRelight& r : s.showcase.relights)
    if (r.psnr_db >= 0) relit[r.name] = r.psnr_db;
  j["local_light_psnr_db"] = relit;
  Json exports = Json::object();
  for (const ShowcaseExport& e : s.showcase.exports)
    exports[e.format] = {{"path", e.path},
                         {"bytes", e.bytes},
                         {"refit_psnr_db", e.refit_psnr_db >= 0 ? Json(e.refit_psnr_db) : Json()}};
  j["exports"] = exports;
  Json stages = Json::object();
  for (const auto& row : s.report)
    if (row.contains("seconds")) stages[row["stage"].get<std::string>()] = row["seconds"];
  j["stage_s"] = stages;
  j["total_s"] = std::round(s.total_s * 100) / 100;
  return j;
}

// An SVG of the tracked (blue) and true (orange) directions on the hemisphere disc (equal-area
// projection, x right, y up, as coverage.png draws it), joined per frame.
std::string DirectionsSvg(const TrackerDirErrors& t) {
  std::ostringstream svg;
  const double r = 140, c = 150;
  svg << "<svg width=300 height=300 viewBox=\"0 0 300 300\"><circle cx=150 cy=150 r=140 "
         "fill=#f6f6f6 stroke=#999 />";
  for (double e : {30.0, 60.0}) {
    const double rr =
        r * HemisphereToDisk(Eigen::Vector3d(std::cos(e * M_PI / 180), 0, std::sin(e * M_PI / 180)))
                .norm();
    svg << "<circle cx=150 cy=150 r=" << rr << " fill=none stroke=#ccc />";
  }
  for (size_t i = 0; i < t.tracked_in_table.size(); ++i) {
    const Eigen::Vector2d a = HemisphereToDisk(t.tracked_in_table[i]);
    const Eigen::Vector2d b = HemisphereToDisk(t.true_in_table[i]);
    svg << "<line x1=" << c + r * b.x() << " y1=" << c - r * b.y() << " x2=" << c + r * a.x()
        << " y2=" << c - r * a.y() << " stroke=#888 />"
        << "<circle cx=" << c + r * b.x() << " cy=" << c - r * b.y()
        << " r=2.5 fill=#e67e22 /><circle cx=" << c + r * a.x() << " cy=" << c - r * a.y()
        << " r=2 fill=#2471a3 />";
  }
  svg << "</svg>";
  return svg.str();
}

std::string Html(const PipelineOptions& o, const PipelineSession& s, const Json& sum) {
  std::ostringstream h;
  h << "<!doctype html><html><head><meta charset=utf-8><title>pif run report</title><style>"
       "body{font:14px/1.45 sans-serif;max-width:1100px;margin:2em auto;color:#222}"
       "img{max-width:100%;border:1px solid #ddd}table{border-collapse:collapse;margin:.5em 0}"
       "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}th{background:#f0f0f0}"
       "td:first-child,th:first-child{text-align:left}.pair{display:flex;gap:12px}"
       ".pair div{flex:1}.note{color:#666}h2{margin-top:1.6em}</style></head><body>";
  h << "<h1>pif run: the built-in tabletop, captured, tracked, built and relit</h1>"
       "<p>A synthetic camera on a tripod looked at a table with calibration spheres while a "
       "simulated person moved a spotlight around it. Every stage below ran on estimates only "
       "(the camera from board views, spheres and table from the sphere frames, the light from "
       "the spheres' highlights); the truth is used only to score.</p>";
  h << "<h2>Summary</h2><table><tr><th>figure</th><th>value</th></tr>"
    << "<tr><td>dataset relit at 20 held-out lights, PSNR (covered region)</td><td>"
    << Fixed(s.score.psnr_db) << " dB (" << Fixed(s.score.psnr_covered_db) << " dB)</td></tr>"
    << "<tr><td>oracle: the same build from true renders (covered)</td><td>"
    << Fixed(s.oracle.psnr_db) << " dB (" << Fixed(s.oracle.psnr_covered_db) << " dB)</td></tr>"
    << "<tr><td>tracked light direction error, median / p95</td><td>" << Fixed(s.tracker.median_deg)
    << "&deg; / " << Fixed(s.tracker.p95_deg) << "&deg;</td></tr>"
    << "<tr><td>largest coverage gap above 10&deg; elevation</td><td>"
    << Fixed(s.showcase.coverage_max_gap_deg, 1) << "&deg;</td></tr>"
    << "<tr><td>frames accepted / rejected / built</td><td>" << sum["frames_accepted"] << " / "
    << sum["frames_rejected"] << " / " << sum["frames_built"] << "</td></tr>"
    << "<tr><td>dataset</td><td>" << sum["dataset_bytes"] << " bytes, codec "
    << Fixed(s.build.codec.psnr_db) << " dB, light model " << BuildLightModelName(s.build.model)
    << "</td></tr><tr><td>total time</td><td>" << Fixed(s.total_s, 1) << " s</td></tr></table>";
  h << "<h2>Coverage</h2><div class=pair><div>" << Img(o, "coverage.png", "coverage")
    << "</div><div><p>Tracked (blue) against true (orange) light directions, seen from above:"
    << "</p>" << DirectionsSvg(s.tracker) << "</div></div>";
  h << "<h2>Relit images</h2><p class=note>Each relit image is shown with its 99th percentile "
       "as white. Point and spot relights are scored against the renderer under the same light "
       "after one exposure gain (the dataset's unit is relative to the capture light's unknown "
       "power).</p>";
  for (const ShowcaseRelight& r : s.showcase.relights) {
    h << "<h3>" << r.name << " <code>" << r.spec << "</code></h3><div class=pair><div>"
      << Img(o, r.file, r.name) << "<p>relit (" << Fixed(r.seconds, 3) << " s)</p></div>";
    if (!r.truth_file.empty())
      h << "<div>" << Img(o, r.truth_file, "truth")
        << "<p>the renderer's truth: " << Fixed(r.psnr_db) << " dB</p></div>";
    h << "</div>";
  }
  h << "<h2>Rate, distortion, speed</h2><table><tr><th>artefact</th><th>bytes</th>"
       "<th>PSNR (dB)</th><th>seconds</th></tr><tr><td>scene.pif (DCT-coded SH, against the "
       "uncoded fit)</td><td>"
    << sum["dataset_bytes"] << "</td><td>" << Fixed(s.build.codec.psnr_db) << "</td><td>"
    << Fixed(s.build.seconds) << " (build)</td></tr>";
  for (const ShowcaseExport& e : s.showcase.exports)
    h << "<tr><td>" << e.path << " (" << e.format
      << (e.refit_psnr_db >= 0 ? ", refit against the dataset" : "") << ")</td><td>" << e.bytes
      << "</td><td>" << (e.refit_psnr_db >= 0 ? Fixed(e.refit_psnr_db) : std::string("not a refit"))
      << "</td><td>" << Fixed(e.seconds) << "</td></tr>";
  h << "</table><h2>Stages</h2><table><tr><th>stage</th><th>status</th><th>seconds</th></tr>";
  for (const auto& row : s.report)
    h << "<tr><td>" << row["stage"].get<std::string>() << "</td><td>"
      << row["status"].get<std::string>() << "</td><td>"
      << (row.contains("seconds") ? Fixed(row["seconds"].get<double>()) : "") << "</td></tr>";
  h << "</table><h2>Next: a real scene</h2><ol>"
       "<li>Put two or more calibration spheres (a chrome one, a matte white one) on the table, "
       "the camera on a tripod, exposure and focus fixed.</li>"
       "<li><code>pif calibrate camera</code> from board views, <code>pif calibrate response"
       "</code> with dark frames, <code>pif calibrate spheres</code> from a few lit frames.</li>"
       "<li><code>pif capture --source v4l2:/dev/video0</code> (or <code>libcamera:0</code>): move "
       "the light where the live coverage plot shows gaps.</li>"
       "<li><code>pif build SESSION</code>, then <code>pif view</code>, <code>pif relight</code>, "
       "<code>pif export</code>.</li></ol><p class=note>Written by pif run into "
    << o.out_dir << ".</p></body></html>\n";
  return h.str();
}

}  // namespace

Status ReportStage(const PipelineOptions& o, PipelineSession* s, std::string* out) {
  const Json sum = Summary(o, *s);
  if (Status st = WriteFileAtomically(SessionPath(o, "summary.json"), sum.dump(2) + "\n"); !st.ok())
    return st;
  if (Status st = WriteFileAtomically(SessionPath(o, "report.html"), Html(o, *s, sum)); !st.ok())
    return st;
  *out = "wrote summary.json and report.html (open it in a browser)\n";
  return Status::Ok();
}

}  // namespace pif
