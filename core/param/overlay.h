// Topological merging of two planar maps (thesis 4.2.5, Fig 4.19): the overlay of a source and a
// target triangulation of the same convex domain, triangulated, with every merged vertex located
// on both maps. All combinatorial decisions use the exact predicates of exact.h.
#pragma once

#include <array>
#include <vector>

#include "core/param/exact.h"

namespace mm {

// A triangulated planar map: counter-clockwise triangles over snapped points.
struct PlanarMap {
  std::vector<exact::Point> points;
  std::vector<std::array<int, 3>> triangles;
};

// Where a merged vertex lies on one map: a convex combination of up to three map vertices.
struct MapLocation {
  std::array<int, 3> vertices{-1, -1, -1};
  std::array<double, 3> weights{0, 0, 0};
};

struct OverlayVertex {
  enum class Kind { kSource, kTarget, kBoth, kCrossing };
  Kind kind = Kind::kCrossing;
  MapLocation on_source, on_target;
};

struct Overlay {
  std::vector<OverlayVertex> vertices;
  std::vector<std::array<int, 3>> triangles;  // counter-clockwise in the domain
};

// Point location in a planar map through a uniform grid of its triangles' bounding boxes; exact
// containment tests (a point on an edge or a vertex is found in an incident triangle).
class PointLocator {
 public:
  explicit PointLocator(const PlanarMap& map);
  // The map triangle containing `p` as barycentric weights of its corners, or vertices all -1 if
  // `p` lies outside the map.
  MapLocation locate(const exact::Point& p) const;

 private:
  const PlanarMap& map_;
  int64_t lo_x_ = 0, lo_y_ = 0;
  double cell_w_ = 1, cell_h_ = 1;
  int cells_ = 1;
  std::vector<std::vector<int>> grid_;
};

// Overlays `source` and `target`, two triangulations of the same convex region whose boundary
// vertices coincide exactly (same snapped points). Every triangle of both maps must be strictly
// counter-clockwise (MM_ASSERT). Each face of the overlay is the intersection of a source and a
// target triangle, a convex polygon, triangulated by a fan.
Overlay overlay_maps(const PlanarMap& source, const PlanarMap& target);

}  // namespace mm
