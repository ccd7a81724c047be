#include "core/skeleton/skeleton.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <queue>
#include <set>

#include "core/base/error.h"

namespace mm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void join(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// One boundary of a region: its vertices and edges (shared with a face outside the region).
struct RegionBoundary {
  std::vector<int> vertices;
  std::vector<EdgeHandle> edges;
};

Eigen::Vector3d point(const TriMesh& mesh, int v) { return to_eigen(mesh.point(mesh.vertex_handle(v))); }

Eigen::Vector3d boundary_centroid(const TriMesh& mesh, const RegionBoundary& b) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight = 0;
  for (auto e : b.edges) {
    auto h = mesh.halfedge_handle(e, 0);
    const Eigen::Vector3d p = to_eigen(mesh.point(mesh.from_vertex_handle(h)));
    const Eigen::Vector3d q = to_eigen(mesh.point(mesh.to_vertex_handle(h)));
    const double l = (q - p).norm();
    sum += l * (p + q) / 2;
    weight += l;
  }
  if (weight > 0) return sum / weight;
  for (int v : b.vertices) sum += point(mesh, v);
  return sum / static_cast<double>(b.vertices.size());
}

// Centroid of the level curve {D = level} over the region's faces: each face the level crosses

// On a coarse mesh the level-curve centroids of a straight limb zigzag about its axis (a box of ten
// triangles has few level curves to average), and vertices bound to differently turned segments of
// a zigzag bone move apart during the morph. Inner skeletal vertices that all lie within
// kStraightTolerance of the chord's length from the chord are put on it (keeping their count and
// their order along it); a bone that really bends strays further and is left as it is.
constexpr double kStraightTolerance = 0.12;
void straighten(std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 3) return;
  const Eigen::Vector3d a = points.front(), chord = points.back() - a;
  const double length = chord.norm();
  if (!(length > 0)) return;
  const Eigen::Vector3d dir = chord / length;
  double previous = 0;
  std::vector<Eigen::Vector3d> projected{a};
  for (size_t i = 1; i + 1 < points.size(); ++i) {
    const double t = (points[i] - a).dot(dir);
    if ((points[i] - a - t * dir).norm() > kStraightTolerance * length) return;  // a real bend
    if (t <= previous || t >= length) return;  // not ordered along the chord
    previous = t;
    projected.push_back(a + t * dir);
  }
  projected.push_back(points.back());
  points = std::move(projected);
}

// contributes its crossing segment's midpoint, weighted by the segment's length.
std::optional<Eigen::Vector3d> level_centroid(const TriMesh& mesh, const std::vector<FaceHandle>& faces,
                                              const std::vector<double>& distance, double level) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero(), plain = Eigen::Vector3d::Zero();
  double weight = 0;
  int count = 0;
  for (auto f : faces) {
    int vs[3], k = 0;
    for (auto v : mesh.fv_range(f)) vs[k++] = v.idx();
    Eigen::Vector3d crossing[3];
    int n = 0;
    for (int i = 0; i < 3; ++i) {
      const int a = vs[i], b = vs[(i + 1) % 3];
      const double da = distance[a], db = distance[b];
      if (!std::isfinite(da) || !std::isfinite(db)) continue;
      if ((da < level) == (db < level)) continue;
      const double t = (level - da) / (db - da);
      if (n < 3) crossing[n++] = point(mesh, a) + t * (point(mesh, b) - point(mesh, a));
    }
    if (n != 2) continue;
    const double l = (crossing[1] - crossing[0]).norm();
    sum += l * (crossing[0] + crossing[1]) / 2;
    plain += (crossing[0] + crossing[1]) / 2;
    weight += l;
    ++count;
  }
  if (weight > 0) return sum / weight;
  if (count > 0) return plain / count;
  return std::nullopt;
}

Bone axis_bone(const TriMesh& mesh, const std::vector<FaceHandle>& faces, const std::vector<int>& vertices, int segments) {
  double area = 0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (auto f : faces) {
    const double a = face_area(mesh, f);
    const Eigen::Vector3d c = face_centroid(mesh, f);
    area += a;
    centroid += a * c;
    second += a * c * c.transpose();
  }
  Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  if (area > 0) {
    centroid /= area;
    const Eigen::Matrix3d covariance = second / area - centroid * centroid.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    axis = solver.eigenvectors().col(2).normalized();
  } else {
    centroid.setZero();
    for (int v : vertices) centroid += point(mesh, v);
    centroid /= static_cast<double>(vertices.size());
  }
  int k = 0;
  axis.cwiseAbs().maxCoeff(&k);
  if (axis[k] < 0) axis = -axis;
  double lo = kInf, hi = -kInf;
  for (int v : vertices) {
    const double s = (point(mesh, v) - centroid).dot(axis);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  Bone bone;
  for (int i = 0; i <= segments; ++i)
    bone.points.push_back(centroid + axis * (lo + (hi - lo) * static_cast<double>(i) / segments));
  return bone;
}

}  // namespace

std::vector<double> distance_field(const TriMesh& mesh, std::span<const Eigen::Vector3d> positions,
                                   std::span<const int> sources, const std::function<bool(EdgeHandle)>& allowed) {
  const size_t n = mesh.n_vertices();
  MM_ASSERT(positions.empty() || positions.size() == n, "distance_field: ", positions.size(), " positions for ", n, " vertices");
  std::vector<double> dist(n, kInf);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  for (int s : sources) {
    if (dist[s] == 0) continue;
    dist[s] = 0;
    queue.push({0.0, s});
  }
  auto pos = [&](int v) { return positions.empty() ? to_eigen(mesh.point(mesh.vertex_handle(v))) : positions[v]; };
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (d > dist[v]) continue;
    for (auto h : mesh.voh_range(mesh.vertex_handle(v))) {
      if (allowed && !allowed(h.edge())) continue;
      const int w = h.to().idx();
      const double nd = d + (pos(w) - pos(v)).norm();
      if (nd < dist[w]) {
        dist[w] = nd;
        queue.push({nd, w});
      }
    }
  }
  return dist;
}

Bone automatic_bone(const Decomposition& decomposition, std::span<const ComponentId> region, const AutoBoneOptions& options) {
  const TriMesh& mesh = decomposition.mesh();
  MM_ASSERT(options.tip_segments >= 1 && options.axis_segments >= 1, "bones have at least one segment");
  std::vector<char> in_face(mesh.n_faces(), 0);
  std::vector<FaceHandle> faces;
  for (auto f : mesh.faces()) {
    const ComponentId c = decomposition.component_of(f);
    if (std::find(region.begin(), region.end(), c) != region.end()) {
      in_face[f.idx()] = 1;
      faces.push_back(f);
    }
  }
  if (faces.empty()) throw Error("an automatic bone needs a component with at least one triangle");
  std::vector<char> in_vertex(mesh.n_vertices(), 0);
  for (auto f : faces)
    for (auto v : mesh.fv_range(f)) in_vertex[v.idx()] = 1;
  std::vector<int> vertices;
  for (size_t v = 0; v < in_vertex.size(); ++v)
    if (in_vertex[v]) vertices.push_back(static_cast<int>(v));

  // Boundary edges against other components, grouped into boundaries by shared vertices.
  std::vector<EdgeHandle> boundary_edges;
  for (auto e : mesh.edges()) {
    auto h0 = mesh.halfedge_handle(e, 0), h1 = mesh.halfedge_handle(e, 1);
    auto f0 = mesh.face_handle(h0), f1 = mesh.face_handle(h1);
    if (!f0.is_valid() || !f1.is_valid()) continue;
    if (in_face[f0.idx()] != in_face[f1.idx()]) boundary_edges.push_back(e);
  }
  UnionFind uf(mesh.n_vertices());
  for (auto e : boundary_edges) {
    auto h = mesh.halfedge_handle(e, 0);
    uf.join(mesh.from_vertex_handle(h).idx(), mesh.to_vertex_handle(h).idx());
  }
  std::map<int, RegionBoundary> groups;  // keyed by the smallest vertex index of the group
  for (auto e : boundary_edges) {
    auto h = mesh.halfedge_handle(e, 0);
    auto& g = groups[uf.find(mesh.from_vertex_handle(h).idx())];
    g.edges.push_back(e);
  }
  for (auto& [root, g] : groups) {
    std::set<int> vs;
    for (auto e : g.edges) {
      auto h = mesh.halfedge_handle(e, 0);
      vs.insert(mesh.from_vertex_handle(h).idx());
      vs.insert(mesh.to_vertex_handle(h).idx());
    }
    g.vertices.assign(vs.begin(), vs.end());
  }
  std::vector<const RegionBoundary*> boundaries;
  for (const auto& [root, g] : groups) boundaries.push_back(&g);

  if (boundaries.size() == 1 || boundaries.size() == 2) {
    const int n = options.tip_segments;
    auto allowed = [&](EdgeHandle e) {
      auto f0 = mesh.face_handle(mesh.halfedge_handle(e, 0)), f1 = mesh.face_handle(mesh.halfedge_handle(e, 1));
      return (f0.is_valid() && in_face[f0.idx()]) || (f1.is_valid() && in_face[f1.idx()]);
    };
    // u = D_a / (D_a + D_b): D_a the distance from the (first) boundary, D_b from the far end (the
    // other boundary, or the vertex farthest from the first). Its level curves stay close to cross
    // sections where the limb bends, where those of D_a alone lean toward the inner side.
    const auto from_start = distance_field(mesh, {}, boundaries[0]->vertices, allowed);
    std::vector<int> far_end;
    if (boundaries.size() == 2) {
      far_end = boundaries[1]->vertices;
    } else {
      // The far end: every vertex within 2 % of the greatest distance from the boundary, not just the
      // farthest one — the four corners of a box's end cap are equally far, and taking one of them
      // would tilt the level curves (and the bone) toward that corner.
      double farthest = 0;
      for (int v : vertices)
        if (std::isfinite(from_start[v])) farthest = std::max(farthest, from_start[v]);
      if (farthest > 0)
        for (int v : vertices)
          if (std::isfinite(from_start[v]) && from_start[v] >= 0.98 * farthest) far_end.push_back(v);
    }
    if (!far_end.empty()) {
      const auto from_end = distance_field(mesh, {}, far_end, allowed);
      std::vector<double> u(mesh.n_vertices(), std::numeric_limits<double>::infinity());
      for (int v : vertices) {
        const double sum = from_start[v] + from_end[v];
        if (std::isfinite(sum) && sum > 0) u[v] = from_start[v] / sum;
      }
      Bone bone;
      bone.points.push_back(boundary_centroid(mesh, *boundaries[0]));
      for (int i = 1; i < n; ++i)
        if (auto c = level_centroid(mesh, faces, u, static_cast<double>(i) / n)) bone.points.push_back(*c);
      if (boundaries.size() == 2) {
        bone.points.push_back(boundary_centroid(mesh, *boundaries[1]));
        straighten(bone.points);
      } else if (bone.points.size() >= 2) {
        straighten(bone.points);  // before the tip is aimed along the last segment
        // The tip: where the last skeletal line, continued, leaves the surface (the centre of a
        // limb's end cap); failing that, the centroid of the last level curve near the end.
        const Eigen::Vector3d c = bone.points.back();
        const Eigen::Vector3d d = (c - bone.points[bone.points.size() - 2]).normalized();
        double best = std::numeric_limits<double>::infinity();
        for (auto f : faces) {
          Eigen::Vector3d p[3];
          int k = 0;
          for (auto v : mesh.fv_range(f)) p[k++] = to_eigen(mesh.point(v));
          // Moller-Trumbore.
          const Eigen::Vector3d e1 = p[1] - p[0], e2 = p[2] - p[0], h = d.cross(e2);
          const double det = e1.dot(h);
          if (std::abs(det) < 1e-300) continue;
          const Eigen::Vector3d q = c - p[0];
          const double a = q.dot(h) / det;
          if (a < -1e-12 || a > 1 + 1e-12) continue;
          const Eigen::Vector3d r = q.cross(e1);
          const double b = d.dot(r) / det;
          if (b < -1e-12 || a + b > 1 + 1e-12) continue;
          const double t = e2.dot(r) / det;
          if (t > 0 && t < best) best = t;
        }
        if (std::isfinite(best)) {
          bone.points.push_back(c + best * d);
        } else if (auto e = level_centroid(mesh, faces, u, 1.0 - 0.25 / n)) {
          bone.points.push_back(*e);
        }
      }
      if (bone.points.size() >= 2 && bone.length() > 0) return bone;
    }
  }
  return axis_bone(mesh, faces, vertices, options.axis_segments);
}

Traversal traverse(const std::vector<std::vector<int>>& adjacency, int anchor, TraversalOrder order) {
  const int n = static_cast<int>(adjacency.size());
  Traversal t;
  t.anchor = anchor;
  t.reference.assign(n, -1);
  t.adjacent.assign(n, 0);
  if (n == 0) return t;
  MM_ASSERT(anchor >= 0 && anchor < n, "anchor ", anchor, " of ", n, " bones");
  std::vector<char> seen(n, 0);
  auto sorted = [&](int b) {
    auto list = adjacency[b];
    std::sort(list.begin(), list.end());
    list.erase(std::unique(list.begin(), list.end()), list.end());
    return list;
  };
  auto run = [&](int root) {
    seen[root] = 1;
    if (order == TraversalOrder::kBreadthFirst) {
      std::queue<int> queue;
      queue.push(root);
      while (!queue.empty()) {
        const int b = queue.front();
        queue.pop();
        t.order.push_back(b);
        for (int c : sorted(b)) {
          if (seen[c]) continue;
          seen[c] = 1;
          t.reference[c] = b;
          t.adjacent[c] = 1;
          queue.push(c);
        }
      }
    } else {
      // Pre-order depth-first; the stack holds (bone, next neighbour position).
      std::vector<std::pair<int, size_t>> stack{{root, 0}};
      std::vector<std::vector<int>> lists(n);
      lists[root] = sorted(root);
      t.order.push_back(root);
      while (!stack.empty()) {
        auto& [b, next] = stack.back();
        if (next >= lists[b].size()) {
          stack.pop_back();
          continue;
        }
        const int c = lists[b][next++];
        if (seen[c]) continue;
        seen[c] = 1;
        t.reference[c] = b;
        t.adjacent[c] = 1;
        t.order.push_back(c);
        lists[c] = sorted(c);
        stack.emplace_back(c, 0);
      }
    }
  };
  run(anchor);
  for (int b = 0; b < n; ++b) {
    if (seen[b]) continue;
    run(b);
    t.reference[b] = anchor;  // a new tree hangs from the anchor
  }
  return t;
}

double distance_to_bone(const Bone& bone, const Eigen::Vector3d& p) {
  if (bone.points.size() == 1) return (bone.points[0] - p).norm();
  return (nearest_skeletal_point(bone, p).point - p).norm();
}

void orient_limbs(std::vector<Bone>& bones, const std::vector<char>& automatic, const std::vector<char>& is_null,
                  const Traversal& traversal) {
  for (int b : traversal.order) {
    if (b == traversal.anchor || !automatic[b] || is_null[b]) continue;
    int r = traversal.reference[b];
    while (r >= 0 && is_null[r]) r = traversal.reference[r];
    if (r < 0) continue;
    const double front = distance_to_bone(bones[r], bones[b].points.front());
    const double back = distance_to_bone(bones[r], bones[b].points.back());
    if (back < front) std::reverse(bones[b].points.begin(), bones[b].points.end());
  }
}

int orient_anchor(std::vector<Bone>& bones, const std::vector<char>& automatic, const Traversal& traversal, int anchor_child) {
  const int a = traversal.anchor;
  if (a < 0) return -1;
  Bone& anchor = bones[a];
  if (anchor_child < 0) {
    double best = -1;
    for (int b : traversal.order) {
      if (traversal.reference[b] != a || !traversal.adjacent[b]) continue;
      const Eigen::Vector3d p = bones[b].points.front();
      const double asymmetry = std::abs((p - anchor.points.front()).norm() - (p - anchor.points.back()).norm());
      if (asymmetry > best + 1e-12 * std::max(1.0, anchor.length())) {
        best = asymmetry;
        anchor_child = b;
      }
    }
  }
  if (anchor_child < 0 || !automatic[a]) return anchor_child;
  const Eigen::Vector3d p = bones[anchor_child].points.front();
  if ((p - anchor.points.back()).norm() < (p - anchor.points.front()).norm())
    std::reverse(anchor.points.begin(), anchor.points.end());
  return anchor_child;
}

Skeleton compute_skeleton(const Decomposition& decomposition, Side side, const SkeletonSpec& spec, const AutoBoneOptions& options) {
  Skeleton s;
  const auto& user = spec.bones[side_index(side)];
  for (const auto& [name, bone] : user)
    if (!decomposition.find(name))
      s.warnings.push_back(cat("the ", side_name(side), " bone of `", name, "` is ignored: there is no such component"));
  std::map<ComponentId, int> index;
  for (const auto& c : decomposition.components()) {
    index[c.id] = static_cast<int>(s.components.size());
    s.components.push_back(c.id);
    auto it = user.find(c.name);
    if (it != user.end()) {
      check_bone(it->second, cat(side_name(side), " bone of `", c.name, "`"));
      s.bones.push_back(it->second);
      s.automatic.push_back(0);
    } else {
      const ComponentId region[1] = {c.id};
      s.bones.push_back(automatic_bone(decomposition, region, options));
      s.automatic.push_back(1);
    }
  }
  s.adjacency.resize(s.components.size());
  for (size_t i = 0; i < s.components.size(); ++i)
    for (ComponentId n : decomposition.neighbours(s.components[i])) s.adjacency[i].push_back(index[n]);
  int anchor = 0;
  double best_area = -1;
  size_t best_degree = 0;
  for (size_t i = 0; i < s.components.size(); ++i) {
    const double area = decomposition.stats(s.components[i]).area;
    const size_t degree = s.adjacency[i].size();
    if (degree > best_degree || (degree == best_degree && area > best_area)) {
      anchor = static_cast<int>(i);
      best_degree = degree;
      best_area = area;
    }
  }
  s.traversal = traverse(s.adjacency, anchor, spec.traversal);
  const std::vector<char> no_null(s.bones.size(), 0);
  orient_limbs(s.bones, s.automatic, no_null, s.traversal);
  orient_anchor(s.bones, s.automatic, s.traversal);
  return s;
}

}  // namespace mm
