// Errors and invariant checks shared by every core module.
//
// Two kinds of failure (DESIGN.md, "Errors"):
//  - mm::Error: bad input or an impossible request. The message says what is wrong, where, and how
//    to fix it; commands, the CLI and the GUI catch it and leave the document as it was.
//  - MM_ASSERT: a broken invariant, i.e. a bug in Metamorph. It is checked in every build type and
//    throws mm::InternalError naming file, line and condition, so tests fail loudly and the UI can
//    still refuse the operation instead of crashing.
#pragma once

#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

namespace mm {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

class InternalError : public std::logic_error {
 public:
  explicit InternalError(const std::string& message) : std::logic_error(message) {}
};

// Concatenates its arguments with operator<< (g++ 12 has no std::format).
template <typename... Args>
std::string cat(Args&&... args) {
  std::ostringstream out;
  (out << ... << std::forward<Args>(args));
  return out.str();
}

[[noreturn]] void fail_invariant(const char* condition, const char* file, int line, const std::string& detail);

}  // namespace mm

#define MM_ASSERT(condition, ...)                                                           \
  do {                                                                                      \
    if (!(condition)) ::mm::fail_invariant(#condition, __FILE__, __LINE__, ::mm::cat("" __VA_OPT__(, ) __VA_ARGS__)); \
  } while (false)
