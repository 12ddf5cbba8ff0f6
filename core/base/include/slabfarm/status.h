// Status and Result<T>: the outcome of a fallible call at a module boundary.
//
// A Status is OK or carries a code and a one-line, user-facing message that names the input
// and where it went wrong ("out.psd: layer 3 'glow': width 0"). No exception crosses a module
// boundary, the C API or a socket; callers test ok() and pass the message on.
// Values are plain copyable data: safe to move between threads, not shared.
#pragma once

#include <optional>
#include <string>
#include <utility>
#include <variant>

namespace slabfarm {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // the caller's input is out of range or inconsistent
  kIoError,          // the file system refused (permission, disk full, missing file)
  kCorrupt,          // an input file does not follow its format
  kUnsupported,      // a valid input this build does not handle
  kCancelled,        // the user (or the job's owner) cancelled the work
};

class Status {
 public:
  Status() = default;  // OK
  static Status ok() { return Status(); }
  static Status invalidArgument(std::string m) { return Status(StatusCode::kInvalidArgument, std::move(m)); }
  static Status ioError(std::string m) { return Status(StatusCode::kIoError, std::move(m)); }
  static Status corrupt(std::string m) { return Status(StatusCode::kCorrupt, std::move(m)); }
  static Status unsupported(std::string m) { return Status(StatusCode::kUnsupported, std::move(m)); }
  static Status cancelled(std::string m) { return Status(StatusCode::kCancelled, std::move(m)); }

  bool isOk() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // The same status with "prefix: " before its message (adds context on the way up).
  Status withContext(const std::string& prefix) const {
    return isOk() ? *this : Status(code_, prefix + ": " + message_);
  }

 private:
  Status(StatusCode c, std::string m) : code_(c), message_(std::move(m)) {}
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

// Either a value or a non-OK Status. REQUIRES: value() only when ok().
template <class T>
class Result {
 public:
  Result(T value) : v_(std::move(value)) {}              // NOLINT: implicit by design
  Result(Status status) : v_(std::move(status)) {}       // NOLINT: REQUIRES: !status.isOk()
  bool ok() const { return std::holds_alternative<T>(v_); }
  const T& value() const& { return std::get<T>(v_); }
  T& value() & { return std::get<T>(v_); }
  T&& value() && { return std::get<T>(std::move(v_)); }
  Status status() const { return ok() ? Status() : std::get<Status>(v_); }

 private:
  std::variant<T, Status> v_;
};

}  // namespace slabfarm
