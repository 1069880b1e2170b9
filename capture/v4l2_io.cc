// The real V4L2 system calls behind the V4l2Io seam.
#include "capture/v4l2_io.h"

#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <utility>

namespace pif {
namespace {

// The kernel's calls, each returning -errno on failure.
class SystemIo : public V4l2Io {
 public:
  int Open(const std::string& path, int flags) override {
    int fd = ::open(path.c_str(), flags);
    return fd >= 0 ? fd : -errno;
  }
  int Close(int fd) override { return ::close(fd) == 0 ? 0 : -errno; }
  int Ioctl(int fd, unsigned long request, void* arg) override {
    int r;
    do {
      r = ::ioctl(fd, request, arg);
    } while (r == -1 && errno == EINTR);
    return r >= 0 ? r : -errno;
  }
  void* Mmap(size_t length, int fd, off_t offset) override {
    void* p = ::mmap(nullptr, length, PROT_READ | PROT_WRITE, MAP_SHARED, fd, offset);
    return p == MAP_FAILED ? nullptr : p;
  }
  int Munmap(void* addr, size_t length) override {
    return ::munmap(addr, length) == 0 ? 0 : -errno;
  }
  int Poll(int fd, int timeout_ms) override {
    pollfd p{fd, POLLIN, 0};
    int r = ::poll(&p, 1, timeout_ms);
    return r >= 0 ? r : -errno;
  }
};

}  // namespace

V4l2Io& SystemV4l2Io() {
  static SystemIo io;
  return io;
}

V4l2Fd::V4l2Fd(V4l2Fd&& other) noexcept : io_(other.io_), fd_(std::exchange(other.fd_, -1)) {}

V4l2Fd& V4l2Fd::operator=(V4l2Fd&& other) noexcept {
  if (this != &other) {
    Reset();
    io_ = other.io_;
    fd_ = std::exchange(other.fd_, -1);
  }
  return *this;
}

int V4l2Fd::Reset() {
  if (fd_ < 0 || io_ == nullptr) return 0;
  int r = io_->Close(std::exchange(fd_, -1));
  return r;
}

}  // namespace pif
