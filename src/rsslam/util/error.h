// Errors and checks shared by every module.
//
// - InputError: the user gave us something we cannot use (a file, a flag, a calibration). Its
//   message is one line, "file:line: what was expected, what was found", and the CLI prints it
//   and exits non-zero. Parsers throw it; nothing else should catch it except apps/.
// - RSSLAM_CHECK: a broken internal invariant (a bug), never caused by input. Throws
//   InternalError with the source location so a test or the CLI reports it instead of aborting.
// Expected outcomes (tracking lost, no loop found) are return values, not exceptions.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>

namespace rsslam {

class InputError : public std::runtime_error {
 public:
  // `file` may be empty (e.g. a command-line flag); `line` 0 means "the whole file".
  InputError(std::string file, int line, const std::string& what)
      : std::runtime_error(Format(file, line, what)), file_(std::move(file)), line_(line) {}

  const std::string& file() const { return file_; }
  int line() const { return line_; }

 private:
  static std::string Format(const std::string& file, int line, const std::string& what) {
    std::ostringstream s;
    if (!file.empty()) {
      s << file;
      if (line > 0) s << ':' << line;
      s << ": ";
    }
    s << what;
    return s.str();
  }
  std::string file_;
  int line_;
};

class InternalError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

namespace detail {
[[noreturn]] inline void CheckFailed(const char* expr, const char* file, int line,
                                     const std::string& msg) {
  std::ostringstream s;
  s << file << ':' << line << ": internal check failed: " << expr;
  if (!msg.empty()) s << " (" << msg << ')';
  throw InternalError(s.str());
}
}  // namespace detail

}  // namespace rsslam

#define RSSLAM_CHECK(cond)                                                 \
  do {                                                                     \
    if (!(cond)) ::rsslam::detail::CheckFailed(#cond, __FILE__, __LINE__, ""); \
  } while (0)

// RSSLAM_CHECK_MSG(cond, a << b): message built only on failure.
#define RSSLAM_CHECK_MSG(cond, stream_expr)                                     \
  do {                                                                          \
    if (!(cond)) {                                                              \
      std::ostringstream rsslam_check_s_;                                       \
      rsslam_check_s_ << stream_expr;                                           \
      ::rsslam::detail::CheckFailed(#cond, __FILE__, __LINE__, rsslam_check_s_.str()); \
    }                                                                           \
  } while (0)
