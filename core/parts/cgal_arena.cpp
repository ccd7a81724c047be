#include "core/parts/cgal_arena.h"

#include <sys/mman.h>

#include <cstdint>

namespace mm::parts {

namespace {

thread_local ArenaScope* active = nullptr;

// Ranges of 16 GiB down to 256 MiB are tried (a system that does not overcommit may refuse the
// larger ones).
constexpr std::size_t kLargest = std::size_t{16} << 30, kSmallest = std::size_t{256} << 20;

bool inside(const void* p, const char* begin, const char* end) {
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  return a >= reinterpret_cast<std::uintptr_t>(begin) && a < reinterpret_cast<std::uintptr_t>(end);
}

}  // namespace

ArenaScope::ArenaScope() : outer_(active) {
  for (std::size_t size = kLargest; size >= kSmallest; size /= 2) {
    void* p = mmap(nullptr, size, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
    if (p == MAP_FAILED) continue;
    begin_ = next_ = static_cast<char*>(p);
    end_ = begin_ + size;
    size_ = size;
    break;
  }
  active = this;
}

ArenaScope::~ArenaScope() {
  active = outer_;
  if (begin_) munmap(begin_, size_);
}

void* ArenaScope::allocate(std::size_t bytes, std::size_t alignment) {
  if (ArenaScope* a = active; a && a->begin_) {
    const auto at = (reinterpret_cast<std::uintptr_t>(a->next_) + alignment - 1) & ~(std::uintptr_t{alignment} - 1);
    if (at + bytes <= reinterpret_cast<std::uintptr_t>(a->end_)) {
      a->next_ = reinterpret_cast<char*>(at + bytes);
      return reinterpret_cast<void*>(at);
    }
    ++a->overflows_;
  }
  return ::operator new(bytes, std::align_val_t{alignment});
}

void ArenaScope::deallocate(void* p, std::size_t alignment) {
  // Memory of the range is given back when the scope ends. A scope's memory must not outlive it:
  // everything CGAL allocated inside it is freed inside it (auto_parts.cpp).
  for (ArenaScope* a = active; a; a = a->outer_)
    if (inside(p, a->begin_, a->end_)) return;
  ::operator delete(p, std::align_val_t{alignment});
}

}  // namespace mm::parts
