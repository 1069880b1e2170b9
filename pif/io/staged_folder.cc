#include "pif/io/staged_folder.h"

#include <stdlib.h>

#include <filesystem>
#include <system_error>

namespace pif {
namespace {

namespace fs = std::filesystem;

}  // namespace

StagedFolder::~StagedFolder() {
  if (staging_.empty()) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

Status StagedFolder::Open(const std::string& dir) {
  std::error_code ec;
  const fs::path target = fs::path(dir).lexically_normal();
  if (target.empty() || target.filename().empty()) {
    return Status::InvalidInput("output folder '" + dir + "': give a folder name");
  }
  if (fs::exists(target, ec) && (!fs::is_directory(target, ec) || !fs::is_empty(target, ec))) {
    return Status::InvalidInput("output folder '" + dir +
                                "' exists and is not empty: choose a new folder");
  }
  const fs::path parent = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(parent, ec)) {
    return Status::NotFound("folder '" + parent.string() + "' does not exist: create it first");
  }
  std::string pattern = (parent / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  if (mkdtemp(pattern.data()) == nullptr) {
    return Status::IoError("cannot write in '" + parent.string() + "' (choose a writable folder)");
  }
  dir_ = target.string();
  staging_ = pattern;
  return Status::Ok();
}

std::string StagedFolder::PathOf(const std::string& name) const {
  return (fs::path(staging_) / name).string();
}

Status StagedFolder::Commit() {
  if (staging_.empty()) return Status::Internal("StagedFolder::Commit before Open");
  std::error_code ec;
  if (fs::is_directory(dir_, ec) && fs::is_empty(dir_, ec)) fs::remove(dir_, ec);
  fs::rename(staging_, dir_, ec);
  if (ec) return Status::IoError("cannot move the output into '" + dir_ + "': " + ec.message());
  staging_.clear();
  return Status::Ok();
}

}  // namespace pif
