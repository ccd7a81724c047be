// The raw input every reader produces before validation: positions and polygons as they are in the
// file, with file lines for messages. validate_and_build turns it into a LoadedMesh or refuses it.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "core/mesh/load.h"

namespace mm {

struct PolygonSoup {
  std::vector<Eigen::Vector3d> positions;  // index = file vertex index (0-based)
  std::vector<int> position_line;          // 1-based line of each vertex in the file, 0 if unknown
  // The polygons' vertex indices (0-based, as many as each face has), one polygon after the other:
  // polygon f is corners[polygon_start[f], polygon_start[f + 1]). Flat, so that a million faces are
  // not a million allocations.
  std::vector<int> corners;
  std::vector<size_t> polygon_start = {0};  // n_polygons() + 1 entries
  std::vector<int> polygon_line;            // 1-based line of each polygon, 0 if unknown
  std::vector<int> polygon_group;           // index into group_names
  std::vector<std::string> group_names;

  size_t n_polygons() const { return polygon_start.size() - 1; }
  std::span<const int> polygon(size_t f) const {
    return {corners.data() + polygon_start[f], polygon_start[f + 1] - polygon_start[f]};
  }
  // Appends a polygon (its corners' vertex indices); the caller appends its line and group.
  template <typename Range>
  void add_polygon(const Range& vertex_indices) {
    corners.insert(corners.end(), std::begin(vertex_indices), std::end(vertex_indices));
    polygon_start.push_back(corners.size());
  }
};

// Triangulates a simple polygon (given as positions in boundary order) by ear clipping in the plane
// of its Newell normal, so that no triangle flips against the polygon's orientation (fan
// triangulation flips on the triceratops's concave 11-gons). Returns index triples into `polygon`.
// Degenerate polygons (zero area) fall back to a fan.
std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Eigen::Vector3d>& polygon);

// Validates and repairs `soup` (see load.h for what is refused and what is repaired) and builds the
// OpenMesh mesh. Messages start with `display_name`.
LoadedMesh validate_and_build(PolygonSoup soup, const std::string& display_name);

}  // namespace mm
