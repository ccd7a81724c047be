// Assembles the meta-mesh M_st (thesis 4.2.5-4.2.6) from the compatible layouts of every component
// pair and the null components.
//
// Vertices are identified by keys, so that neighbouring patches, and neighbouring component pairs
// along a component boundary, share their boundary vertices and the meta-mesh glues without cracks:
// a patch corner by its source and target vertices; a point of a component-boundary loop arc by the
// arc (its source path, walked in a canonical direction) and its merged-parameter index; a point of
// a link or feature line inside a pair by the pair, the side and the index; everything else is local
// to its patch.
#pragma once

#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "core/base/side.h"
#include "core/param/meta_mesh.h"
#include "core/param/patch_map.h"
#include "core/patches/layout.h"

namespace mm {

struct MetaMeshStats {
  int patches = 0;
  int flipped_triangles = 0;     // map triangles not counter-clockwise (must be 0)
  int degenerate_triangles = 0;  // meta-mesh triangles of zero area on the source or target surface (non-null parts)
  int uniform_fallbacks = 0;     // patches mapped with uniform weights because mean-value weights failed
};

// kOverlay: the topological merging of 4.2.5 — the common refinement of both meshes, exact at both
// ends. kResample: the source connectivity (with any refinement vertices), each source vertex mapped
// onto the target through the patch maps — much smaller and faster, for previews; frame 1 then only
// approximates the target surface (check_meta_mesh reports how well).
enum class MetaMeshMode { kOverlay, kResample };

class MetaMeshBuilder {
 public:
  // `low_distortion`: each target patch map is optimised against its source map, then the source
  // map against the optimised target map (map_patch).
  MetaMeshBuilder(const TriMesh& source, const TriMesh& target, MetaMeshMode mode = MetaMeshMode::kOverlay,
                  bool low_distortion = false)
      : source_(source), target_(target), mode_(mode), low_distortion_(low_distortion) {}

  // Maps and overlays every patch pair of a component pair; `node` is its G_st node index. Throws
  // mm::Error naming the pair if a map folds over.
  // Keep the patch maps' domains in the meta-mesh (MetaMesh::charts) for the compatible remesh; call
  // before add_pair (overlay mode only).
  void keep_charts() { charts_ = std::make_shared<MetaCharts>(); }

  void add_pair(int node, const CompatibleLayouts& layouts, const std::string& name);

  // A component without counterpart (thesis 4.2.6, first case): `faces` of the `side` mesh, every
  // boundary loop of which lies on a component pair already added. Its boundary triangles are split
  // at the points the neighbouring pairs inserted on its boundary (Fig 4.21); each vertex moves to
  // the counterpart of its nearest boundary vertex.
  void add_null(int node, Side side, const std::vector<FaceHandle>& faces, const std::string& name);

  // The meta-mesh; throws mm::Error if the pieces do not glue into a manifold surface. Called once:
  // the vertex arrays move into the result.
  MetaMesh finish();

  const MetaMeshStats& stats() const { return stats_; }

 private:
  using Key = std::tuple<int, int, int, int, int>;
  // The meta-vertex of `key`, added with these attributes when the key is new.
  int vertex(const Key& key, const Eigen::Vector3d& source, const Eigen::Vector3d& target, MetaVertexOrigin origin,
             int source_vertex, int target_vertex, bool on_feature);
  // A meta-vertex no other patch shares (inside a patch's overlay): added without a key.
  int new_vertex(const Eigen::Vector3d& source, const Eigen::Vector3d& target, MetaVertexOrigin origin, int source_vertex,
                 int target_vertex, bool on_feature);

  const TriMesh& source_;
  const TriMesh& target_;
  MetaMeshMode mode_;
  bool low_distortion_;
  std::map<Key, int> index_;
  std::vector<Eigen::Vector3d> source_position_, target_position_;
  std::vector<MetaVertexOrigin> origin_;
  std::vector<int> source_vertex_, target_vertex_;
  std::vector<char> on_feature_;
  std::vector<std::array<int, 3>> faces_;
  std::vector<int> face_component_;
  // Along component boundaries, per original mesh (0 source, 1 target): the meta-vertex of each
  // boundary vertex and the meta-vertices inserted inside each directed boundary edge (a -> b).
  std::map<int, int> boundary_vertex_[2];
  std::map<std::pair<int, int>, std::vector<int>> boundary_edge_[2];
  MetaMeshStats stats_;
  std::shared_ptr<MetaCharts> charts_;  // null unless keep_charts()
};

}  // namespace mm
