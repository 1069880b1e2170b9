#pragma once
// Atomic file output: write to a temporary name in the target's folder, fsync, rename over the
// target, fsync the folder. A reader sees the old file or the whole new one, never a half-written
// one.

#include <cstddef>
#include <string>
#include <string_view>

#include "pif/util/status.h"

namespace pif {

// Writes one file atomically. Usage: Open(), Write()..., Commit(). If Commit() is not reached (an
// error, an exception) the destructor removes the temporary file and the target is untouched.
class AtomicFileWriter {
 public:
  AtomicFileWriter() = default;
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  // Creates the temporary file beside `path`. Fails (kIoError/kNotFound) if the folder is missing
  // or not writable.
  Status Open(const std::string& path);
  // Appends bytes.
  Status Write(const void* data, size_t size);
  Status Write(std::string_view bytes) { return Write(bytes.data(), bytes.size()); }
  // Flushes to disk and renames over the target.
  Status Commit();
  // Removes the temporary file without touching the target.
  void Abort();

  // Bytes written so far.
  size_t size() const { return size_; }

 private:
  int fd_ = -1;
  std::string path_;
  std::string temp_path_;
  size_t size_ = 0;
};

// Writes `bytes` to `path` atomically in one call.
Status WriteFileAtomically(const std::string& path, std::string_view bytes);

// Reads a whole file; fails with kNotFound or kIoError and a message naming the path.
Status ReadFile(const std::string& path, std::string* bytes);

}  // namespace pif
