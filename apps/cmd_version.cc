// `pif version`: the version, the git hash of the build and the versions of every dependency.
#include <ceres/version.h>
#include <zstd.h>

#include <OpenEXR/OpenEXRConfig.h>
#include <CLI/Version.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <opencv2/core/version.hpp>
#include <ostream>

#include "apps/command.h"

#ifndef PIF_VERSION
#define PIF_VERSION "unknown"
#endif
#ifndef PIF_GIT_HASH
#define PIF_GIT_HASH "unknown"
#endif

namespace pif {
namespace {

#define PIF_STR2(x) #x
#define PIF_STR(x) PIF_STR2(x)

class VersionCommand : public Command {
 public:
  void AddOptions(OptionSet* app) override { app->add_flag("--json", json_, "print JSON"); }

  Status Run(CommandContext& ctx) override {
    nlohmann::ordered_json deps;
    deps["eigen"] = PIF_STR(EIGEN_WORLD_VERSION) "." PIF_STR(EIGEN_MAJOR_VERSION) "." PIF_STR(
        EIGEN_MINOR_VERSION);
    deps["opencv"] = CV_VERSION;
    deps["ceres"] = CERES_VERSION_STRING;
    deps["openexr"] = OPENEXR_VERSION_STRING;
    deps["zstd"] = ZSTD_versionString();
    deps["cli11"] = CLI11_VERSION;
    deps["nlohmann_json"] = PIF_STR(NLOHMANN_JSON_VERSION_MAJOR) "." PIF_STR(
        NLOHMANN_JSON_VERSION_MINOR) "." PIF_STR(NLOHMANN_JSON_VERSION_PATCH);
#ifdef PIF_LIBCAMERA_VERSION
    deps["libcamera"] = PIF_LIBCAMERA_VERSION;
#else
    deps["libcamera"] = "not built";
#endif
    if (json_) {
      nlohmann::ordered_json j;
      j["version"] = PIF_VERSION;
      j["git_hash"] = PIF_GIT_HASH;
      j["dependencies"] = deps;
      ctx.out << j.dump(2) << "\n";
      return Status::Ok();
    }
    ctx.out << "pif " << PIF_VERSION << " (git " << PIF_GIT_HASH << ")\n";
    for (const auto& [name, version] : deps.items()) {
      ctx.out << "  " << name << " " << version.get<std::string>() << "\n";
    }
    return Status::Ok();
  }

 private:
  bool json_ = false;
};

}  // namespace

std::unique_ptr<Command> MakeVersionCommand() { return std::make_unique<VersionCommand>(); }

}  // namespace pif
