#pragma once
// The system-call seam under the V4L2 frame source: open, close, ioctl, mmap, munmap and poll
// behind one small interface, so tests can script a device (libcamera's error model: every call
// returns 0 or a value on success and -errno on failure, nothing throws).

#include <sys/types.h>

#include <cstddef>
#include <string>

namespace pif {

// The device calls a V4L2 capture makes. SystemV4l2Io() is the real one; tests implement a fake.
class V4l2Io {
 public:
  virtual ~V4l2Io() = default;
  // open(2): a file descriptor, or -errno.
  virtual int Open(const std::string& path, int flags) = 0;
  // close(2): 0, or -errno.
  virtual int Close(int fd) = 0;
  // ioctl(2): 0 (or the driver's non-negative result), or -errno.
  virtual int Ioctl(int fd, unsigned long request, void* arg) = 0;
  // mmap(2) of `length` bytes at `offset`, read/write and shared: the address, or nullptr with
  // errno set.
  virtual void* Mmap(size_t length, int fd, off_t offset) = 0;
  // munmap(2): 0, or -errno.
  virtual int Munmap(void* addr, size_t length) = 0;
  // poll(2) for readability: > 0 ready (or in error: the next ioctl says which), 0 on timeout,
  // or -errno.
  virtual int Poll(int fd, int timeout_ms) = 0;
};

// The real system calls (ioctl is retried on EINTR; poll is not, its caller decides).
V4l2Io& SystemV4l2Io();

// Owns one file descriptor opened through a V4l2Io and closes it through the same V4l2Io.
class V4l2Fd {
 public:
  V4l2Fd() = default;
  // Takes ownership of `fd` (a negative fd holds nothing).
  V4l2Fd(V4l2Io* io, int fd) : io_(io), fd_(fd) {}
  ~V4l2Fd() { Reset(); }
  V4l2Fd(V4l2Fd&& other) noexcept;
  V4l2Fd& operator=(V4l2Fd&& other) noexcept;
  V4l2Fd(const V4l2Fd&) = delete;
  V4l2Fd& operator=(const V4l2Fd&) = delete;

  // The descriptor, or -1 when empty.
  int get() const { return fd_; }
  // True when a descriptor is held.
  bool valid() const { return fd_ >= 0; }
  // Closes the held descriptor, if any; returns close's result (0 when empty).
  int Reset();

 private:
  V4l2Io* io_ = nullptr;
  int fd_ = -1;
};

}  // namespace pif
