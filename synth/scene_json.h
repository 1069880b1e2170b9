#pragma once
// The scene description as JSON (schema: docs/synth.md; example: fixtures/tabletop.json). Keys left
// out keep the values of DefaultScene(); a list given (spheres, boxes, reliefs) replaces the
// default list; an unknown key is an error (it is usually a typo).

#include <nlohmann/json_fwd.hpp>
#include <string>

#include "pif/util/status.h"
#include "synth/scene.h"

namespace pif {

// Parses a scene; InvalidInput naming the key on a bad value, then Scene::Check()'s rule.
Status SceneFromJson(const nlohmann::json& j, Scene* scene);
// Reads and parses a scene file (NotFound / InvalidInput with the path).
Status LoadScene(const std::string& path, Scene* scene);
// The full JSON of a scene (every key), parseable by SceneFromJson().
nlohmann::json SceneToJson(const Scene& scene);
// The camera as scene.json, truth.json and board.json write it: width, height, fx, fy, cx, cy,
// distortion [k1, k2, p1, p2, k3].
nlohmann::json CameraToJson(const Camera& camera);

}  // namespace pif
