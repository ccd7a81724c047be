// Transparent huge pages for glibc's malloc in the two programs (issue 19).
//
// A large mesh allocates hundreds of megabytes that are each touched once. On the project's VMs the
// first touch of a 4 KiB page costs about 10 µs (shared/MEASURED.md): 106k page faults were a third
// of `metamorph-cli info` on a 1.49M-triangle mesh. glibc backs its heap with 2 MiB pages when its
// tunable `glibc.malloc.hugetlb=1` is set and the kernel's transparent huge pages are in `madvise`
// or `always` mode (madvise on the project's machines), and large mmap and trim thresholds let freed
// blocks be reused instead of returned and faulted in again.
// glibc reads tunables only when a process starts, so `use_large_pages` runs the program again,
// once, with them set (the same process: exec keeps the process id, arguments and open files).
//
// It does nothing when GLIBC_TUNABLES is already set (the user's own choice, or the second start),
// when METAMORPH_SMALL_PAGES is set, under AddressSanitizer (which has its own allocator), or when the
// program cannot be executed again (then it simply goes on).
#pragma once

namespace mm::app {

void use_large_pages(char** argv);

// The tunables use_large_pages sets (for tests and docs/performance.md).
inline constexpr const char* kLargePageTunables =
    "glibc.malloc.hugetlb=1:glibc.malloc.mmap_threshold=33554432:glibc.malloc.trim_threshold=1073741824";

}  // namespace mm::app
