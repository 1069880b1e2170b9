#include "pif/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace pif {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

std::string ParentDir(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

AtomicFileWriter::~AtomicFileWriter() { Abort(); }

Status AtomicFileWriter::Open(const std::string& path) {
  Abort();
  path_ = path;
  const std::string dir = ParentDir(path);
  struct stat st {};
  if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    return Status::NotFound("output folder '" + dir + "' does not exist: create it first");
  }
  std::string pattern = path + ".tmp.XXXXXX";
  fd_ = mkstemp(pattern.data());
  if (fd_ < 0) {
    return Status::IoError("cannot write in '" + dir + "': " + ErrnoText() +
                           " (choose a writable output folder)");
  }
  fchmod(fd_, 0644);
  temp_path_ = pattern;
  size_ = 0;
  return Status::Ok();
}

Status AtomicFileWriter::Write(const void* data, size_t size) {
  if (fd_ < 0) return Status::Internal("AtomicFileWriter::Write before Open");
  const char* p = static_cast<const char*>(data);
  size_t left = size;
  while (left > 0) {
    const ssize_t n = ::write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = ErrnoText();
      Abort();
      return Status::IoError("writing '" + path_ + "' failed: " + why);
    }
    p += n;
    left -= static_cast<size_t>(n);
  }
  size_ += size;
  return Status::Ok();
}

Status AtomicFileWriter::Commit() {
  if (fd_ < 0) return Status::Internal("AtomicFileWriter::Commit before Open");
  if (fsync(fd_) != 0 || close(fd_) != 0) {
    fd_ = -1;
    const std::string why = ErrnoText();
    Abort();
    return Status::IoError("flushing '" + path_ + "' failed: " + why);
  }
  fd_ = -1;
  if (std::rename(temp_path_.c_str(), path_.c_str()) != 0) {
    const std::string why = ErrnoText();
    Abort();
    return Status::IoError("renaming onto '" + path_ + "' failed: " + why);
  }
  temp_path_.clear();
  const int dir_fd = ::open(ParentDir(path_).c_str(), O_RDONLY | O_DIRECTORY);
  if (dir_fd >= 0) {
    fsync(dir_fd);
    close(dir_fd);
  }
  return Status::Ok();
}

void AtomicFileWriter::Abort() {
  if (fd_ >= 0) close(fd_);
  fd_ = -1;
  if (!temp_path_.empty()) unlink(temp_path_.c_str());
  temp_path_.clear();
}

Status WriteFileAtomically(const std::string& path, std::string_view bytes) {
  AtomicFileWriter writer;
  if (Status s = writer.Open(path); !s.ok()) return s;
  if (Status s = writer.Write(bytes); !s.ok()) return s;
  return writer.Commit();
}

Status ReadFile(const std::string& path, std::string* bytes) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    return Status::NotFound("file '" + path + "' not found: check the path");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::IoError("cannot open '" + path + "': " + ErrnoText());
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::IoError("reading '" + path + "' failed");
  *bytes = std::move(ss).str();
  return Status::Ok();
}

}  // namespace pif
