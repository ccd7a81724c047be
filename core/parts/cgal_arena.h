// Memory for CGAL's containers in core/parts/ that hands out increasing addresses, so that what CGAL
// orders by address is ordered the same way on every run.
//
// CGAL's mean-curvature-flow skeleton (CGAL 5.5) keeps its working mesh in a Polyhedron_3 whose
// vertices and halfedges are allocated one by one, and it collapses edges in the order of a
// std::set of halfedge handles, that is by address. With the ordinary heap those addresses depend on
// what the process allocated and freed before, so the same mesh gave different skeletons (measured:
// 278 to 298 points for the demo cow) and different parts in a long-lived editor. Inside an
// ArenaScope every allocation of CGAL_ALLOCATOR comes from one reserved range, in increasing order,
// and nothing is reused until the scope ends: the order is the order of creation, the same on every
// run. auto_parts.cpp defines CGAL_ALLOCATOR as ArenaAllocator before it includes CGAL (no other
// translation unit includes CGAL).
#pragma once

#include <cstddef>
#include <new>

namespace mm::parts {

// One reserved range of address space (pages are committed as they are touched), active on the
// thread that made it until it is destroyed. Allocations past its end, or on threads without an
// active arena, go to the ordinary heap.
class ArenaScope {
 public:
  ArenaScope();
  ~ArenaScope();
  ArenaScope(const ArenaScope&) = delete;
  ArenaScope& operator=(const ArenaScope&) = delete;
  // Whether the range could be reserved (the order is then the order of creation).
  bool reserved() const { return begin_ != nullptr; }
  std::size_t used() const { return static_cast<std::size_t>(next_ - begin_); }
  // Heap allocations made because the range was full.
  std::size_t overflows() const { return overflows_; }

  static void* allocate(std::size_t bytes, std::size_t alignment);
  static void deallocate(void* p, std::size_t alignment);

 private:
  char *begin_ = nullptr, *next_ = nullptr, *end_ = nullptr;
  std::size_t size_ = 0, overflows_ = 0;
  ArenaScope* outer_ = nullptr;
};

template <class T>
struct ArenaAllocator {
  using value_type = T;
  ArenaAllocator() noexcept = default;
  template <class U>
  ArenaAllocator(const ArenaAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(ArenaScope::allocate(n * sizeof(T), alignof(T))); }
  void deallocate(T* p, std::size_t) noexcept { ArenaScope::deallocate(p, alignof(T)); }
  template <class U>
  struct rebind {
    using other = ArenaAllocator<U>;
  };
  friend bool operator==(const ArenaAllocator&, const ArenaAllocator&) noexcept { return true; }
  friend bool operator!=(const ArenaAllocator&, const ArenaAllocator&) noexcept { return false; }
};

}  // namespace mm::parts
