#include "app/common/large_pages.h"

#include <unistd.h>

#include <cstdlib>

namespace mm::app {

void use_large_pages(char** argv) {
#if defined(__SANITIZE_ADDRESS__)
  (void)argv;
#else
  if (std::getenv("GLIBC_TUNABLES") != nullptr || std::getenv("METAMORPH_SMALL_PAGES") != nullptr) return;
  if (setenv("GLIBC_TUNABLES", kLargePageTunables, 1) != 0) return;
  execv("/proc/self/exe", argv);
  unsetenv("GLIBC_TUNABLES");  // not executed again: go on with the defaults
#endif
}

}  // namespace mm::app
