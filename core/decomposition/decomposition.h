// Components, their boundaries, and the connectivity graph of one mesh (thesis 3.1.2, 3.2), with
// the interactive decomposition edits of the Appendix.
//
// A decomposition labels every face of a mesh with a component. Components have stable integer ids
// (never reused within one decomposition) and unique user-visible names. Everything else here is
// derived from the labels and recomputed after every edit: the boundary loops of each component
// (closed loops of halfedges with the component on their left, i.e. counter-clockwise seen from
// outside the component), the connections (maximal runs of edges where exactly two components meet;
// a connection between two components is normally a closed loop, and two components may share
// several loops, as a mug's body and handle do), and per-component statistics.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"

namespace mm {

using ComponentId = int;

struct Component {
  ComponentId id = -1;
  std::string name;
};

// A connection (thesis 3.2): where components `a` < `b` meet.
struct Connection {
  int index = -1;        // position in Decomposition::connections(); changes with every edit
  ComponentId a = -1, b = -1;
  // The edges, as halfedges of component `a` (a's face on their left), in walking order along a's
  // boundary. For a closed connection the last halfedge ends where the first begins.
  std::vector<HalfedgeHandle> halfedges;
  bool closed = false;  // false where the run ends at a vertex shared by three components or a hole
};

// One boundary loop of a component: the component is on the left of every halfedge.
struct BoundaryLoop {
  std::vector<HalfedgeHandle> halfedges;
  std::vector<int> connections;  // indices of the connections along the loop, in order
  int hole_edges = 0;            // edges on an open boundary of the mesh itself
};

struct ComponentStats {
  int triangles = 0;
  double area = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // area-weighted
  // Principal axes of the area-weighted distribution of the surface, as columns, largest spread
  // first; `spread` holds the matching standard deviations (same length units as the mesh).
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  Eigen::Vector3d spread = Eigen::Vector3d::Zero();
  int genus = 0;
  int boundaries = 0;  // boundary loops (connections and mesh holes)
  int pieces = 0;      // face-connected pieces (1 for a proper component)
};

// What an edit changed, so that the constraint tree (thesis 4.1.4.2) and the editor can follow.
struct EditReport {
  std::string description;             // one sentence for the user / the undo menu
  std::vector<ComponentId> removed;    // components that no longer exist
  std::vector<ComponentId> added;      // new components (for a split: the parts, in order)
  // Component pairs (by id, smaller first) that are adjacent after the edit but were not before,
  // and the reverse.
  std::vector<std::pair<ComponentId, ComponentId>> connections_added;
  std::vector<std::pair<ComponentId, ComponentId>> connections_removed;
  int faces_moved = 0;                 // faces whose component changed
};

struct Plane {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // need not be unit length; must not be zero
};

class Decomposition {
 public:
  // One component per entry of `names` that labels at least one face; `face_labels[f]` is an index
  // into `names` for every face f of `mesh`. Component ids are assigned in name order of appearance.
  Decomposition(std::shared_ptr<const TriMesh> mesh, const std::vector<int>& face_labels,
                const std::vector<std::string>& names);

  const TriMesh& mesh() const { return *mesh_; }
  const std::shared_ptr<const TriMesh>& mesh_ptr() const { return mesh_; }

  // Components in creation order (which is id order).
  const std::vector<Component>& components() const { return components_; }
  // nullptr if there is no such component.
  const Component* find(const std::string& name) const;
  const Component* find(ComponentId id) const;
  // The component called `name`; throws mm::Error listing the existing names otherwise.
  const Component& require(const std::string& name) const;
  ComponentId component_of(FaceHandle f) const { return labels_[f.idx()]; }
  const std::vector<ComponentId>& face_labels() const { return labels_; }
  std::vector<FaceHandle> faces_of(ComponentId id) const;
  // Does any face of component `id` use vertex `v`?
  bool touches(ComponentId id, VertexHandle v) const;

  // The connectivity graph: nodes are components(), edges are connections().
  const std::vector<Connection>& connections() const { return connections_; }
  // The connections between components `a` and `b` (either order).
  std::vector<const Connection*> connections_between(ComponentId a, ComponentId b) const;
  bool adjacent(ComponentId a, ComponentId b) const { return !connections_between(a, b).empty(); }
  // The components adjacent to `id`, sorted by id.
  std::vector<ComponentId> neighbours(ComponentId id) const;
  std::vector<BoundaryLoop> boundary_loops(ComponentId id) const;
  ComponentStats stats(ComponentId id) const;
  // stats() of every component, in the order of components(), in one pass over the faces.
  std::vector<ComponentStats> all_stats() const;
  // Vertices where three or more components meet (their connections cannot all be closed loops).
  std::vector<VertexHandle> junction_vertices() const;
  // Human-readable warnings about the decomposition (junctions, components in several pieces).
  std::vector<std::string> problems() const;
  // The same, given all_stats() (which it would compute).
  std::vector<std::string> problems(const std::vector<ComponentStats>& stats) const;

  // --- Edits (Appendix). Each either succeeds and returns what changed, or throws mm::Error with a
  // message naming the problem and leaves the decomposition exactly as it was.

  // Algorithm A.1: cuts component `c` by `plane`. The triangles the plane crosses, found by flooding
  // from the crossed triangle nearest to `seed` through crossed triangles, together with everything
  // reachable from the triangles above the plane (on the side `plane.normal` points to) without
  // crossing them, become `above_name`; the rest becomes `below_name`. Exactly two connected
  // components must result; both get new ids. Without a seed every crossing of the plane is cut at
  // once — an extension of A.1 that a handle needs: cutting a handle off a mug (thesis Fig 6.5)
  // means cutting both of its roots in one step, since one cut alone does not separate anything.
  EditReport cut_by_plane(ComponentId c, const Plane& plane, const std::optional<Eigen::Vector3d>& seed,
                          const std::string& above_name, const std::string& below_name);
  // The crossings of component `c` by `plane`: its triangles that the plane crosses (vertices on
  // both sides, as cut_by_plane classifies them), grouped into strips connected through shared
  // edges; a seed at the centroid of one of a strip's triangles makes cut_by_plane cut that strip.
  // Strips in order of their first face index; empty if the plane misses `c` (or `c` does not exist).
  std::vector<std::vector<FaceHandle>> plane_crossings(ComponentId c, const Plane& plane) const;

  // Algorithm A.2: the loop through `picks` (vertices of `c`, in order, at least three), closed with
  // shortest edge paths inside `c`, bounds a new component `inside_name` on its left (counter-
  // clockwise picks seen from outside enclose the region); the rest of `c` becomes `outside_name`.
  EditReport assign_by_loop(ComponentId c, const std::vector<VertexHandle>& picks, const std::string& inside_name,
                            const std::string& outside_name);

  // Merges two adjacent components into one named `name`; the connections between them vanish.
  EditReport merge(ComponentId c1, ComponentId c2, const std::string& name);

  // Passing triangles (Appendix): `picks` are vertices of `c` clicked counter-clockwise, the first
  // and last on the same boundary of `c`; the triangles of `c` on the left of the path through them
  // move to the adjacent component across that boundary. The connectivity graph must not change.
  EditReport pass_triangles(ComponentId c, const std::vector<VertexHandle>& picks);

  // Splits a component made of several face-connected pieces into one component per piece: the
  // largest piece keeps the name, the others get `name-2`, `name-3`, ... (made unique).
  EditReport split_connected(ComponentId c);

  EditReport rename(ComponentId c, const std::string& name);

  // A name not used by any component, derived from `base` (base, base-2, base-3, ...).
  std::string unique_name(const std::string& base) const;

 private:
  ComponentId add_component(const std::string& name);
  void validate_new_name(const std::string& name, ComponentId ignoring = -1) const;
  // Replaces the labels and recomputes everything derived; computes the connection changes.
  void commit(std::vector<ComponentId> labels, std::vector<Component> components, EditReport& report);
  void rebuild_derived();
  // The faces of each component (in the order of components_), each list in face order.
  std::vector<std::vector<FaceHandle>> faces_by_component() const;
  struct StatsScratch;
  ComponentStats stats_of(ComponentId id, const std::vector<FaceHandle>& faces, StatsScratch& scratch) const;
  std::vector<std::vector<FaceHandle>> pieces_of(ComponentId id, const std::vector<ComponentId>& labels) const;
  // Faces reachable from `seeds` within component `c`'s faces under `labels`, not crossing the
  // edges marked in `blocked` (by edge index).
  std::vector<char> flood(ComponentId c, const std::vector<FaceHandle>& seeds, const std::vector<char>& blocked) const;
  // The closed loop of shortest paths through picks; throws if a pair cannot be joined or the loop
  // crosses itself.
  std::vector<VertexHandle> loop_through(ComponentId c, const std::vector<VertexHandle>& picks, bool closed) const;

  std::shared_ptr<const TriMesh> mesh_;
  std::vector<ComponentId> labels_;     // per face
  std::vector<Component> components_;   // sorted by id
  ComponentId next_id_ = 0;
  std::vector<Connection> connections_;  // derived
};

// Name rules shared by every place that names a component: non-empty, at most 64 characters, no
// control characters, no leading or trailing spaces. Returns the problem, or nothing if valid.
std::optional<std::string> component_name_problem(const std::string& name);

}  // namespace mm
