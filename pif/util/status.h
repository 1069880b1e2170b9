#pragma once
// Status for expected failures at file and device boundaries (libcamera's error model, COLMAP's
// one-line messages): a code and one human-readable line saying what is wrong and what to do.

#include <string>
#include <utility>

namespace pif {

// Kinds of failure; the CLI maps kInvalidInput/kNotFound to exit code 2 and the rest to 1.
enum class StatusCode { kOk = 0, kInvalidInput, kNotFound, kIoError, kDeviceError, kInternal };

// The result of an operation that can fail for reasons outside the program's control.
class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}

  static Status Ok() { return Status(); }
  static Status InvalidInput(std::string m) { return {StatusCode::kInvalidInput, std::move(m)}; }
  static Status NotFound(std::string m) { return {StatusCode::kNotFound, std::move(m)}; }
  static Status IoError(std::string m) { return {StatusCode::kIoError, std::move(m)}; }
  static Status DeviceError(std::string m) { return {StatusCode::kDeviceError, std::move(m)}; }
  static Status Internal(std::string m) { return {StatusCode::kInternal, std::move(m)}; }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  // One line: what is wrong and what to do.
  const std::string& message() const { return message_; }
  // The exit code the CLI uses for this status: 0, 1 (runtime failure) or 2 (bad input).
  int exit_code() const;

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// Thrown by command code to abort with a status (caught once, in the CLI's dispatcher).
class StatusError : public std::exception {
 public:
  explicit StatusError(Status status) : status_(std::move(status)) {}
  const char* what() const noexcept override { return status_.message().c_str(); }
  const Status& status() const { return status_; }

 private:
  Status status_;
};

// Throws StatusError if `status` is not ok.
inline void ThrowIfError(Status status) {
  if (!status.ok()) throw StatusError(std::move(status));
}

}  // namespace pif
