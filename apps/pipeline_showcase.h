#pragma once
// The stages of `pif run` after the build that show a person what the capture gave: the coverage
// review (coverage.png), relighting with every light type (distant, point, spot, environment),
// the point and spot relights beside the renderer's truth for the same lights, the exports in
// every format, and the report (summary.json, report.html). Each is a typed step of the pipeline
// (apps/pipeline.h) calling the library functions the commands wrap.

#include <cstdint>
#include <string>
#include <vector>

#include "pif/util/status.h"

namespace pif {

struct PipelineOptions;
struct PipelineSession;

// One relit image of the showcase.
struct ShowcaseRelight {
  std::string name;        // "directional", "point", "spot", "environment"
  std::string spec;        // the light specs, as `pif relight --light` takes them (dataset frame)
  std::string file;        // relit PNG in the session folder
  std::string truth_file;  // the renderer's image for the same light ("" when none)
  double psnr_db = -1;     // against the truth after one gain (8-bit sRGB); -1: no truth
  double seconds = 0;      // the relight's time
};

// One export of the showcase.
struct ShowcaseExport {
  std::string format;         // exr, rti, ptm, relight, lp
  std::string path;           // inside the session folder
  int64_t bytes = 0;          // file, or the folder's files
  double refit_psnr_db = -1;  // against the dataset (rti, ptm, relight); -1: not a refit
  double seconds = 0;
};

// What the showcase stages produced.
struct ShowcaseResult {
  double coverage_max_gap_deg = -1;  // largest empty cap above 10 deg of elevation
  double coverage_covered_sr = 0;    // solid angle within 10 deg of a light
  double tracker_median_deg = -1, tracker_p95_deg = -1;  // accepted frames against the truth
  std::vector<double> tracked_az_el, true_az_el;         // per frame: azimuth, elevation (deg)
  std::vector<ShowcaseRelight> relights;
  std::vector<ShowcaseExport> exports;
};

// Typed stages (see PipelineStage): each fills session->showcase and writes its files.
Status CoverageStage(const PipelineOptions& o, PipelineSession* s, std::string* out);
Status RelightShowcaseStage(const PipelineOptions& o, PipelineSession* s, std::string* out);
Status ExportStage(const PipelineOptions& o, PipelineSession* s, std::string* out);
// summary.json and report.html from everything the session holds (run last).
Status ReportStage(const PipelineOptions& o, PipelineSession* s, std::string* out);

}  // namespace pif
