// The meta-mesh M_st (thesis 4.2.5-4.2.6): one mesh with the common connectivity of source and
// target. It is the source surface at frame 0 and the target surface at frame 1; interpolation
// (core/interp) moves each vertex from its source to its target position.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/param/overlay.h"

namespace mm {

enum class MetaVertexOrigin : std::uint8_t {
  kSourceVertex,   // an original vertex of the source mesh (its position on the target is mapped)
  kTargetVertex,   // an original vertex of the target mesh
  kBothVertices,   // a source and a target vertex that correspond exactly (e.g. feature vertices)
  kIntersection,   // a crossing of a source edge and a target edge in a patch overlay
  kRefinement,     // a vertex added by refinement or on a null component, or moved or added by the remesh
};

// The common domains of the patch maps (4.2.5), kept for the compatible remesh (remesh.h) when
// MetaMeshBuilder is asked to: a point of a chart's disk is a point of the bijective map, on the
// source surface through map[0] and on the target surface through map[1].
struct MetaChart {
  std::array<PlanarMap, 2> map;                             // [0] source map, [1] target map
  std::array<std::vector<Eigen::Vector3d>, 2> position;    // per map vertex, on that side's surface
};
struct MetaCharts {
  struct Corner {
    int vertex = -1;
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // the corner's point in the face's chart
  };
  std::vector<MetaChart> charts;
  // Per meta-mesh face: its chart (-1 on a null component, which has none) and its corners there.
  std::vector<int> face_chart;
  std::vector<std::array<Corner, 3>> face_corners;
};

struct MetaMesh {
  // The common connectivity; its points are the source positions (frame 0). Faces are oriented
  // outward as on the source mesh.
  TriMesh mesh;
  // Per vertex, by vertex index: the position on the source surface (frame 0) and on the target
  // surface (frame 1).
  std::vector<Eigen::Vector3d> source_position, target_position;
  // Per face: the meta-component, i.e. the index of its correspondence node in G_st
  // (global::CommonGraph::nodes).
  std::vector<int> face_component;
  // Per vertex: where it comes from, and the original vertex (0-based index into the source or
  // target mesh's vertices, -1 if none) it coincides with on each side.
  std::vector<MetaVertexOrigin> origin;
  std::vector<int> source_vertex, target_vertex;
  // Per vertex: it lies on a local feature (a patch corner or side), so interpolation should keep it
  // on its correspondence exactly.
  std::vector<char> on_feature;
  // The patch maps' domains, only where the builder kept them (the exact overlay before a remesh);
  // shared by copies.
  std::shared_ptr<const MetaCharts> charts;

  size_t n_vertices() const { return mesh.n_vertices(); }
  size_t n_faces() const { return mesh.n_faces(); }
};

}  // namespace mm
