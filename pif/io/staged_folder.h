#pragma once
// Atomic folder output (the folder twin of AtomicFileWriter): files are written into a staging
// folder beside the target, which is renamed onto the target only when every file is written. A
// failure, an exception or a missing Commit() removes the staging folder; the target is never seen
// half-written.

#include <string>

#include "pif/util/status.h"

namespace pif {

// A folder written atomically. Usage: Open(dir), write files at PathOf(name)..., Commit().
class StagedFolder {
 public:
  StagedFolder() = default;
  ~StagedFolder();
  StagedFolder(const StagedFolder&) = delete;
  StagedFolder& operator=(const StagedFolder&) = delete;

  // Creates the staging folder beside `dir`. Fails with kInvalidInput if `dir` exists and is not
  // an empty folder, kNotFound if its parent folder is missing, kIoError if it is not writable.
  Status Open(const std::string& dir);
  // Where to write file `name` (a plain file name) before Commit().
  std::string PathOf(const std::string& name) const;
  // Renames the staging folder onto the target (removing an empty target first).
  Status Commit();

 private:
  std::string dir_;
  std::string staging_;
};

}  // namespace pif
