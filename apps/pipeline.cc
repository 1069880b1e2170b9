#include "apps/pipeline.h"

#include <filesystem>
#include <nlohmann/json.hpp>
#include <ostream>

namespace pif {

bool PipelineOptions::Check(std::string* why) const {
  if (out_dir.empty()) return *why = "--out must name a folder", false;
  if (frames < 1 || frames > 100000) return *why = "--frames must be in [1, 100000]", false;
  return true;
}

std::vector<PipelineStage> PipelineStages() {
  return {
      {"render", "synthetic tabletop capture with a handheld light", false},
      {"calibrate", "camera, spheres, table plane, response", false},
      {"track", "light direction and position per frame", false},
      {"build", "SH fit per pixel, DCT-coded SH maps, .pif dataset", false},
      {"relight", "relit images under new lights", false},
  };
}

Status RunPipeline(const PipelineOptions& options, CommandContext& ctx) {
  const std::vector<PipelineStage> stages = PipelineStages();
  nlohmann::ordered_json report = nlohmann::ordered_json::array();
  int ran = 0;
  for (const PipelineStage& stage : stages) {
    nlohmann::ordered_json row = {{"stage", stage.name}, {"what", stage.what}};
    row["status"] = stage.available ? "ran" : "not built yet";
    ran += stage.available ? 1 : 0;
    report.push_back(row);
  }
  if (options.json) {
    ctx.out << nlohmann::ordered_json{{"out_dir", options.out_dir}, {"stages", report}}.dump(2)
            << "\n";
    return Status::Ok();
  }
  ctx.out << "pif run: " << ran << " of " << stages.size()
          << " pipeline stages exist in this build\n";
  for (const auto& row : report) {
    ctx.out << "  " << row["stage"].get<std::string>() << ": " << row["status"].get<std::string>()
            << "  (" << row["what"].get<std::string>() << ")\n";
  }
  return Status::Ok();
}

}  // namespace pif
