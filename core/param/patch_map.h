// Patch maps (thesis 4.2.5): each patch of a compatible layout is mapped onto the unit disk, its
// corners at equal angles in walk order, the vertices along each side at the angles given by the
// side's merged parameters, the interior by a convex-combination map (Floater mean-value weights,
// falling back to uniform Tutte weights), which is bijective for a convex boundary.
//
// Merged side parameters: both sides' vertices along a layout side, by normalised arc length from
// the side's first node, are merged into one sorted list. Every merged parameter becomes a boundary
// point of the patch on both maps — a side vertex on the map that has it, a point inserted into a
// boundary edge on the other — so the two maps share their boundary exactly and both patches beside
// a side (and both component pairs beside a boundary loop) cut the side at the same points.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/param/overlay.h"
#include "core/patches/layout.h"

namespace mm {

// Normalised arc length (0 at the first vertex, 1 at the last) of every vertex of a path.
std::vector<double> arc_parameters(const TriMesh& mesh, const std::vector<VertexHandle>& path);

struct MergedSide {
  std::vector<double> params;   // ascending, first 0 and last 1
  std::vector<int> source_index;  // per parameter: index into the source side path, or -1
  std::vector<int> target_index;  // per parameter: index into the target side path, or -1
};
// Merges two parameter lists; parameters closer than `tolerance` become one point (keeping both
// vertices, each at its own surface position).
MergedSide merge_parameters(const std::vector<double>& source, const std::vector<double>& target, double tolerance = 1e-9);

// One side's map of one patch.
struct PatchMap {
  PlanarMap map;
  std::vector<Eigen::Vector3d> position;  // per map vertex, on that side's surface
  std::vector<int> region_vertex;         // per map vertex, or -1 for an inserted boundary point
  // Per map vertex: its index in the patch's boundary point list (PatchBoundary), or -1 inside.
  std::vector<int> boundary_point;
  int flipped = 0;        // triangles not counter-clockwise after the solve (0 when the map is valid)
  bool mean_value = true;  // false when the uniform fallback was used
  // Symmetric Dirichlet energy per unit area of the composed map (distortion.h) before and after
  // the low-distortion step; both 0 when it did not run (first map of a pair, no interior vertex,
  // or switched off).
  double distortion_before = 0, distortion_after = 0;
};

// The boundary points of a patch in walk order: per dart its start corner, then the merged
// parameters strictly inside the side, in the dart's direction.
struct PatchBoundary {
  struct Point {
    int dart = -1;
    int corner = -1;  // node id for a corner, else -1
    int merged = -1;  // index into the side's MergedSide for a side point, else -1
    double angle = 0;
  };
  std::vector<Point> points;
};
PatchBoundary patch_boundary(const Patch& patch, const std::vector<MergedSide>& merged);

// Maps patch `p` of `layout` (which = 0: source, 1: target of the merged sides).
// A map crowded beyond the exact grid is first spread (stretch reweighting). With a `reference`
// (the other side's map of the same patch) and `low_distortion`, the map is then optimised so that
// the composed map between the two surfaces has low distortion (distortion.h; issue 15).
PatchMap map_patch(const SideLayout& layout, int p, const PatchBoundary& boundary, const std::vector<MergedSide>& merged,
                   int which, const PatchMap* reference = nullptr, bool low_distortion = false);

}  // namespace mm
