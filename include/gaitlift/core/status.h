// Status and StatusOr: how user-caused failures travel up to the CLI.
//
// A Status carries a code and one human-readable line that names the file,
// the line or field, and what was expected. Programmer errors use
// GAITLIFT_CHECK instead, which aborts (throws in test builds).
#pragma once

#include <optional>
#include <sstream>
#include <string>
#include <utility>

namespace gaitlift {

enum class StatusCode {
  kOk = 0,
  kInvalidArgument,  // Bad input file or bad option: CLI exit code 2.
  kIoError,          // A file cannot be opened, read or written: exit code 2.
  kFailedPrecondition,  // The input is valid but cannot be used (e.g. too few frames).
  kInternal,         // A bug; should never reach a user.
  kQualityGate,      // The fit is not a walking person: exit code 4, nothing written.
};

class [[nodiscard]] Status {
 public:
  Status() = default;
  Status(StatusCode code, std::string message) : code_(code), message_(std::move(message)) {}
  static Status Ok() { return Status(); }

  bool ok() const { return code_ == StatusCode::kOk; }
  StatusCode code() const { return code_; }
  const std::string& message() const { return message_; }

  // Returns a copy whose message is "prefix: message" (used to add a file name).
  Status WithPrefix(const std::string& prefix) const {
    if (ok()) return *this;
    return Status(code_, prefix + ": " + message_);
  }

 private:
  StatusCode code_ = StatusCode::kOk;
  std::string message_;
};

inline Status InvalidArgument(std::string message) {
  return Status(StatusCode::kInvalidArgument, std::move(message));
}
inline Status IoError(std::string message) { return Status(StatusCode::kIoError, std::move(message)); }
inline Status FailedPrecondition(std::string message) {
  return Status(StatusCode::kFailedPrecondition, std::move(message));
}
inline Status Internal(std::string message) { return Status(StatusCode::kInternal, std::move(message)); }
inline Status QualityGateFailed(std::string message) { return Status(StatusCode::kQualityGate, std::move(message)); }

template <typename T>
class [[nodiscard]] StatusOr {
 public:
  StatusOr(Status status) : status_(std::move(status)) {  // NOLINT: implicit by design
    if (status_.ok()) status_ = Internal("StatusOr constructed from an OK status without a value");
  }
  StatusOr(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design

  bool ok() const { return status_.ok(); }
  const Status& status() const { return status_; }
  T& value() & { return *value_; }
  const T& value() const& { return *value_; }
  T&& value() && { return std::move(*value_); }
  T* operator->() { return &*value_; }
  const T* operator->() const { return &*value_; }
  T& operator*() & { return *value_; }
  const T& operator*() const& { return *value_; }

 private:
  Status status_;
  std::optional<T> value_;
};

namespace internal {
[[noreturn]] void CheckFailed(const char* file, int line, const char* cond, const std::string& msg);

class CheckMessage {
 public:
  CheckMessage(const char* file, int line, const char* cond) : file_(file), line_(line), cond_(cond) {}
  [[noreturn]] ~CheckMessage() noexcept(false) { CheckFailed(file_, line_, cond_, stream_.str()); }
  template <typename V>
  CheckMessage& operator<<(const V& v) {
    stream_ << v;
    return *this;
  }

 private:
  const char* file_;
  int line_;
  const char* cond_;
  std::ostringstream stream_;
};
}  // namespace internal

// When set (tests do), a failed GAITLIFT_CHECK throws std::logic_error instead of aborting.
void SetCheckThrows(bool throws);

}  // namespace gaitlift

#define GAITLIFT_CHECK(cond) \
  if (cond) {                \
  } else                     \
    ::gaitlift::internal::CheckMessage(__FILE__, __LINE__, #cond)

#define GAITLIFT_CONCAT_INNER(a, b) a##b
#define GAITLIFT_CONCAT(a, b) GAITLIFT_CONCAT_INNER(a, b)

#define GAITLIFT_RETURN_IF_ERROR(expr)        \
  do {                                        \
    ::gaitlift::Status _gl_status = (expr);   \
    if (!_gl_status.ok()) return _gl_status;  \
  } while (0)

#define GAITLIFT_ASSIGN_OR_RETURN_IMPL(tmp, lhs, expr) \
  auto tmp = (expr);                                   \
  if (!tmp.ok()) return tmp.status();                  \
  lhs = std::move(tmp).value()

#define GAITLIFT_ASSIGN_OR_RETURN(lhs, expr) \
  GAITLIFT_ASSIGN_OR_RETURN_IMPL(GAITLIFT_CONCAT(_gl_statusor_, __LINE__), lhs, expr)
