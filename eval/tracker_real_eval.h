#pragma once
// The real-photograph rows of `pif bench tracker` (key "real"): the PSBox light probes
// (../shared/data/real-spheres-psbox), each probe tracked on its own from its 12 stills, the two
// probes compared per image (they are crops of the same frames: a real error measure without
// ground truth), and both compared with the toolbox's shipped directions (a simple estimate).
// Once with the hand-fitted circles of circle_data.txt, once with the sphere detected.

#include <nlohmann/json.hpp>
#include <string>

namespace pif {

// The figures, or {"skipped": why} when `data_dir` is absent.
nlohmann::ordered_json EvaluateRealProbes(const std::string& data_dir);

// The figures as text lines.
std::string RealProbesTable(const nlohmann::ordered_json& real);

}  // namespace pif
