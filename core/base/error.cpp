#include "core/base/error.h"

namespace mm {

void fail_invariant(const char* condition, const char* file, int line, const std::string& detail) {
  std::string message = cat("internal error (a bug in Metamorph): ", condition, " failed at ", file, ":", line);
  if (!detail.empty()) message += cat(": ", detail);
  throw InternalError(message);
}

}  // namespace mm
