// Automatic parts from the mean-curvature-flow skeleton (issue 18, item 2); the method is described
// in auto_parts.h.
#include "core/parts/auto_parts.h"

// CGAL orders the skeleton's edge collapses by address: its containers take their memory from an
// arena that hands out increasing addresses (core/parts/cgal_arena.h), so the skeleton is the same on
// every run. Defined before any CGAL header.
#include "core/parts/cgal_arena.h"
#define CGAL_ALLOCATOR(T) mm::parts::ArenaAllocator<T>

#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <queue>
#include <thread>

#include "core/base/error.h"

namespace mm {

const char* part_kind_name(PartKind kind) {
  switch (kind) {
    case PartKind::kBody: return "body";
    case PartKind::kLeg: return "leg";
    case PartKind::kHead: return "head";
    case PartKind::kNeck: return "neck";
    case PartKind::kTail: return "tail";
    case PartKind::kHorn: return "horn";
    case PartKind::kEar: return "ear";
    case PartKind::kLimb: return "limb";
  }
  return "limb";
}

namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using SurfaceMesh = CGAL::Surface_mesh<Kernel::Point_3>;
using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<SurfaceMesh>;

// The skeleton as a rooted tree (step 1): per point its position, surface area and radius.
struct Tree {
  std::vector<Eigen::Vector3d> point;
  std::vector<double> area, radius;
  std::vector<std::vector<int>> adjacent;
  std::vector<int> parent;
  std::vector<std::vector<int>> children;
  std::vector<char> alive;
  int root = 0;
  int dropped_edges = 0;  // edges left out to make a tree (the mesh has handles)
};

Tree skeleton_tree(const TriMesh& mesh) {
  SurfaceMesh surface;
  std::vector<SurfaceMesh::Vertex_index> index(mesh.n_vertices());
  for (auto v : mesh.vertices()) {
    const auto& p = mesh.point(v);
    index[v.idx()] = surface.add_vertex(Kernel::Point_3(p[0], p[1], p[2]));
  }
  for (auto f : mesh.faces()) {
    std::array<SurfaceMesh::Vertex_index, 3> corners;
    int k = 0;
    for (auto v : mesh.fv_range(f)) corners[k++] = index[v.idx()];
    if (surface.add_face(corners[0], corners[1], corners[2]) == SurfaceMesh::null_face())
      throw Error("the mesh is not an oriented manifold surface, which the skeleton needs");
  }
  Skeletonization::Skeleton skeleton;
  std::string failure;
  // On a thread of its own, which nothing else allocates on while the arena is active.
  std::thread([&] {
    try {
      parts::ArenaScope arena;
      Skeletonization flow(surface);
      flow.contract_until_convergence();
      flow.convert_to_skeleton(skeleton);
    } catch (const std::exception& e) {
      failure = e.what();
    }
  }).join();
  if (!failure.empty()) throw Error(cat("the skeleton could not be computed (", failure, ")"));

  // Each mesh vertex's share of the surface.
  std::vector<double> vertex_area(mesh.n_vertices(), 0.0);
  for (auto f : mesh.faces()) {
    const double a = face_area(mesh, f) / 3;
    for (auto v : mesh.fv_range(f)) vertex_area[v.idx()] += a;
  }

  Tree t;
  const int n = static_cast<int>(boost::num_vertices(skeleton));
  t.point.resize(n);
  t.area.assign(n, 0.0);
  t.radius.assign(n, -1.0);
  t.adjacent.resize(n);
  for (int i = 0; i < n; ++i) {
    const auto& p = skeleton[i].point;
    t.point[i] = {p.x(), p.y(), p.z()};
    double sum = 0;
    for (auto v : skeleton[i].vertices) {
      const auto& q = mesh.point(VertexHandle(static_cast<int>(v.idx())));
      sum += (to_eigen(q) - t.point[i]).norm();
      t.area[i] += vertex_area[v.idx()];
    }
    if (!skeleton[i].vertices.empty()) t.radius[i] = sum / static_cast<double>(skeleton[i].vertices.size());
  }
  for (auto [e, end] = boost::edges(skeleton); e != end; ++e) {
    const int a = static_cast<int>(boost::source(*e, skeleton)), b = static_cast<int>(boost::target(*e, skeleton));
    t.adjacent[a].push_back(b);
    t.adjacent[b].push_back(a);
  }
  // Points without vertices take their neighbours' mean radius.
  for (bool changed = true; changed;) {
    changed = false;
    for (int i = 0; i < n; ++i) {
      if (t.radius[i] >= 0) continue;
      double sum = 0;
      int count = 0;
      for (int j : t.adjacent[i])
        if (t.radius[j] >= 0) sum += t.radius[j], ++count;
      if (count) t.radius[i] = sum / count, changed = true;
    }
  }
  for (auto& r : t.radius) r = std::max(r, 0.0);
  return t;
}

// Roots the tree at `root` by breadth-first search (edges closing a cycle are dropped); returns the
// points in that order.
std::vector<int> root_at(Tree& t, int root) {
  const int n = static_cast<int>(t.point.size());
  t.root = root;
  t.parent.assign(n, -2);
  t.children.assign(n, {});
  std::vector<int> order{root};
  t.parent[root] = -1;
  int tree_edges = 0, edges = 0;
  for (size_t k = 0; k < order.size(); ++k) {
    const int i = order[k];
    for (int j : t.adjacent[i]) {
      ++edges;
      if (t.parent[j] != -2) continue;
      t.parent[j] = i;
      t.children[i].push_back(j);
      order.push_back(j);
      ++tree_edges;
    }
  }
  t.dropped_edges = edges / 2 - tree_edges;
  return order;
}

// Step 2: the point whose removal leaves the most even areas.
int area_centroid(Tree& t) {
  const std::vector<int> order = root_at(t, 0);
  std::vector<double> below(t.point.size(), 0.0);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    below[*it] += t.area[*it];
    if (t.parent[*it] >= 0) below[t.parent[*it]] += below[*it];
  }
  const double total = below[0];
  int best = 0;
  double best_max = std::numeric_limits<double>::infinity();
  for (int i : order) {
    double worst = total - below[i];
    for (int c : t.children[i]) worst = std::max(worst, below[c]);
    if (worst < best_max) best_max = worst, best = i;
  }
  return best;
}

std::vector<int> alive_children(const Tree& t, int i) {
  std::vector<int> out;
  for (int c : t.children[i])
    if (t.alive[c]) out.push_back(c);
  return out;
}

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::nth_element(v.begin(), v.begin() + static_cast<long>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

// A chain of skeleton points from a fork (exclusive) out to the next fork or end (inclusive).
struct Branch {
  int fork = -1;
  std::vector<int> points;
  std::vector<int> children;  // branches leaving from points.back()
};

// The chain from `start` (a child of a fork) out to the next point that forks or ends.
std::vector<int> chain_from(const Tree& t, int start) {
  std::vector<int> chain{start};
  for (;;) {
    const auto next = alive_children(t, chain.back());
    if (next.size() != 1) return chain;
    chain.push_back(next.front());
  }
}

// Step 2's folding of small leaf branches into their parents, until none is left.
void prune(Tree& t, const AutoPartsOptions& options, double total_area) {
  // One at a time, the smallest first: a spur inside a head goes before the head's own branch is
  // judged, which is then measured from the body, not from the spur's fork.
  for (;;) {
    double smallest = std::numeric_limits<double>::infinity();
    std::vector<int> folded;
    int folded_into = -1;
    for (int leaf = 0; leaf < static_cast<int>(t.point.size()); ++leaf) {
      if (!t.alive[leaf] || leaf == t.root || !alive_children(t, leaf).empty()) continue;
      std::vector<int> chain{leaf};
      int fork = t.parent[leaf];
      while (fork != t.root && alive_children(t, fork).size() == 1) {
        chain.push_back(fork);
        fork = t.parent[fork];
      }
      if (fork == t.root && alive_children(t, fork).size() == 1) continue;  // the whole rest of the tree
      // The branch's own radius: of its outer half, so that a thin end (a tail at the end of the
      // rump's chain) is measured as thin.
      double area = 0;
      std::vector<double> radii;
      for (size_t k = 0; k < chain.size(); ++k) {
        area += t.area[chain[k]];
        if (2 * k < chain.size()) radii.push_back(t.radius[chain[k]]);
      }
      const double reach = (t.point[leaf] - t.point[fork]).norm() - t.radius[fork];
      if ((area < options.min_area / 3 * total_area || reach < options.min_reach * median(radii)) && area < smallest) {
        smallest = area;
        folded = chain;
        folded_into = fork;
      }
    }
    if (folded.empty()) return;
    for (int i : folded) t.alive[i] = 0, t.area[folded_into] += t.area[i];
  }
}

// How a plane at one skeleton point crosses the part: the strip nearest the point.
struct Crossing {
  bool clean = false;
  double radius = 0;
  double flatness = 1;  // the loop's long over its short extent (square root of its spread's eigenvalues)
  Eigen::Vector3d seed = Eigen::Vector3d::Zero();
  Plane plane;
};

Crossing crossing_at(const Decomposition& d, ComponentId c, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal,
                     double round) {
  Crossing out;
  out.plane = {centre, normal};
  const auto strips = d.plane_crossings(c, out.plane);
  if (strips.empty()) return out;
  const TriMesh& mesh = d.mesh();
  size_t nearest_strip = 0;
  double nearest = std::numeric_limits<double>::infinity();
  for (size_t s = 0; s < strips.size(); ++s)
    for (auto f : strips[s]) {
      const Eigen::Vector3d p = face_centroid(mesh, f);
      const double dist = (p - centre).norm();
      if (dist < nearest) nearest = dist, nearest_strip = s, out.seed = p;
    }
  double sum = 0, farthest = 0;
  for (auto f : strips[nearest_strip]) {
    const double dist = (face_centroid(mesh, f) - centre).norm();
    sum += dist;
    farthest = std::max(farthest, dist);
  }
  out.radius = sum / static_cast<double>(strips[nearest_strip].size());
  // The loop must go round the skeleton point: no gap of more than a quarter turn between its
  // triangles, seen from the point in the plane.
  const Eigen::Vector3d n = normal.normalized();
  const Eigen::Vector3d u = n.unitOrthogonal(), w = n.cross(u);
  std::vector<double> angles;
  for (auto f : strips[nearest_strip]) {
    const Eigen::Vector3d q = face_centroid(mesh, f) - centre;
    angles.push_back(std::atan2(q.dot(w), q.dot(u)));
  }
  Eigen::Matrix2d spread = Eigen::Matrix2d::Zero();
  for (auto f : strips[nearest_strip]) {
    const Eigen::Vector3d q = face_centroid(mesh, f) - centre;
    const Eigen::Vector2d r(q.dot(u), q.dot(w));
    spread += r * r.transpose();
  }
  const Eigen::Vector2d extent = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(spread).eigenvalues();
  out.flatness = extent(0) > 0 ? std::sqrt(extent(1) / extent(0)) : 1e9;
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * M_PI - angles.back();
  for (size_t k = 1; k < angles.size(); ++k) gap = std::max(gap, angles[k] - angles[k - 1]);
  out.clean = farthest <= round * out.radius && strips[nearest_strip].size() >= 3 && gap <= M_PI / 2;
  return out;
}

// The widest clean loop at or after `from` (which is clean).
int widest_loop(const std::vector<Crossing>& loops, int from) {
  int widest = from;
  for (int j = from; j < static_cast<int>(loops.size()); ++j)
    if (loops[j].clean && loops[j].radius > loops[widest].radius) widest = j;
  return widest;
}

struct Builder {
  const AutoPartsOptions& options;
  Decomposition d;
  const Tree& t;
  std::vector<Branch> branches;
  double total_area = 0;
  std::string body_name;
  AutoParts out;
  int next_name = 1;
  std::map<std::string, std::string> necks;  // a neck part: the head cut off it

  // The area of a branch and everything beyond it.
  double subtree_area(int b) const {
    double a = 0;
    for (int i : branches[b].points) a += t.area[i];
    for (int c : branches[b].children) a += subtree_area(c);
    return a;
  }

  // `children`, each short one that forks again replaced by its own children (recursively).
  std::vector<int> looked_through(const std::vector<int>& children, double radius) const {
    std::vector<int> out;
    for (int c : children) {
      const auto& pts = branches[c].points;
      double length = (t.point[pts.front()] - t.point[branches[c].fork]).norm();
      for (size_t i = 1; i < pts.size(); ++i) length += (t.point[pts[i]] - t.point[pts[i - 1]]).norm();
      if (!branches[c].children.empty() && length < radius) {
        for (int g : looked_through(branches[c].children, radius)) out.push_back(g);
      } else {
        out.push_back(c);
      }
    }
    return out;
  }

  // A part cut off the body at loop `i` of its branch that is a neck carrying a head: the loops stay
  // thin for a while (at least `kNeckLength` of the cut's radius along the branch) and then widen by
  // `kHeadWidening` of the thinnest, to a head at least as wide as the cut. Returns the last loop of
  // the neck (before it widens by 15 %), or -1.
  static constexpr double kNeckLength = 1.2, kHeadWidening = 1.4;
  int neck_end(const std::vector<Crossing>& loops, const std::vector<double>& along, int i) const {
    const int n = static_cast<int>(loops.size());
    double thinnest = loops[i].radius;
    int last_thin = -1;
    for (int j = i + 1; j < n; ++j) {
      if (!loops[j].clean) continue;
      if (loops[j].radius >= kHeadWidening * thinnest) {
        // A head is at least as wide as its neck where the neck leaves the body (a hoof is not).
        const bool long_neck = along[j] - along[i] >= kNeckLength * loops[i].radius && last_thin >= 0 &&
                               along[last_thin] - along[i] >= 0.8 * thinnest;
        return long_neck && loops[widest_loop(loops, j)].radius >= loops[i].radius ? last_thin : -1;
      }
      thinnest = std::min(thinnest, loops[j].radius);
      if (loops[j].radius <= 1.15 * thinnest) last_thin = j;
    }
    return -1;
  }

  // The part `name` that `cut` made of what lay beyond it on `branch` (of `parent`); its kind comes
  // later (step 4). It points from the cut out to the branch's end (a leaf) or its centroid.
  AutoPart part_beyond(const Branch& branch, const std::string& name, const std::string& parent, const Crossing& cut,
                       const ComponentStats& stats) const {
    AutoPart part;
    part.name = name;
    part.kind = PartKind::kLimb;
    part.parent = parent;
    part.attach = cut.plane.point;
    part.radius = cut.radius;
    part.flatness = cut.flatness;
    part.centroid = stats.centroid;
    part.area = stats.area / total_area;
    const Eigen::Vector3d out_to = branch.children.empty() ? t.point[branch.points.back()] : stats.centroid;
    part.direction = (out_to - part.attach).norm() > 1e-12 ? (out_to - part.attach).normalized() : cut.plane.normal.normalized();
    return part;
  }

  // Cuts what lies beyond point `k` of `branch` off the part `from` (the head off a neck, an ear off
  // the end of a head); returns the new part's name, or empty (nothing changed) when the cut fails or
  // either part would be too small.
  std::string split_off(const Branch& branch, const std::string& from, int k) {
    const auto& pts = branch.points;
    const int n = static_cast<int>(pts.size());
    auto position = [&](int i) { return i < 0 ? t.point[branch.fork] : t.point[pts[std::min(i, n - 1)]]; };
    const Eigen::Vector3d tangent = position(k + 2) - position(k - 2);
    if (tangent.norm() < 1e-12) return {};
    const ComponentId from_id = d.require(from).id;
    const Crossing cut = crossing_at(d, from_id, t.point[pts[k]], tangent.normalized(), options.round);
    if (!cut.clean) return {};
    const std::string name = d.unique_name("part-" + std::to_string(next_name));
    Decomposition trial = d;
    try {
      trial.cut_by_plane(from_id, cut.plane, cut.seed, name, from);
    } catch (const Error&) {
      return {};
    }
    const ComponentStats beyond = trial.stats(trial.require(name).id), rest = trial.stats(trial.require(from).id);
    if (beyond.area < options.min_area * total_area || rest.area < options.min_area * total_area) return {};
    ++next_name;
    d = std::move(trial);
    out.cuts.push_back({from, cut.plane, cut.seed, name, from});
    for (AutoPart& p : out.parts)
      if (p.name == from) {
        p.centroid = rest.centroid;
        p.area = rest.area / total_area;
        if ((cut.plane.point - p.attach).norm() > 1e-12) p.direction = (cut.plane.point - p.attach).normalized();
      }
    out.parts.push_back(part_beyond(branch, name, from, cut, beyond));
    return name;
  }

  // Step 3 for one branch whose parent part is `parent`, `parent_radius` round; `rest_of_parent`: the
  // branch is the rest of `parent` (not to be cut off).
  void visit(int b, const std::string& parent, double parent_radius, bool rest_of_parent = false) {
    const Branch& branch = branches[b];
    const auto& pts = branch.points;
    const int n = static_cast<int>(pts.size());
    std::vector<double> along(n, 0.0);
    for (int i = 0; i < n; ++i)
      along[i] = (i ? along[i - 1] : 0.0) + (t.point[pts[i]] - t.point[i ? pts[i - 1] : branch.fork]).norm();
    auto position = [&](int i) { return i < 0 ? t.point[branch.fork] : t.point[pts[std::min(i, n - 1)]]; };
    const ComponentId parent_id = d.require(parent).id;
    // The loop round the branch at each of its points (not `clean` where the plane meets more than it).
    std::vector<Crossing> loops(n);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d tangent = position(i + 2) - position(i - 2);
      if (tangent.norm() < 1e-12) continue;
      loops[i] = crossing_at(d, parent_id, t.point[pts[i]], tangent.normalized(), options.round);
    }
    int start = -1;
    for (int i = 0; i < n && start < 0; ++i)
      if (loops[i].clean) start = i;
    // Where the branch leaves its parent (auto_parts.h, step 3). The narrowest clean loop before the
    // branch widens again by 10 % (if thinner than `neck` of the parent's), and whether it widens:
    auto narrowest = [&] {
      int best = -1;
      bool widens = false;
      for (int i = start; i < n; ++i) {
        if (!loops[i].clean) continue;
        if (along.back() - along[i] < 0.5 * loops[i].radius) break;
        if (best < 0 || loops[i].radius < loops[best].radius) {
          best = i;
        } else if (loops[i].radius > 1.1 * loops[best].radius) {
          widens = true;
          break;
        }
      }
      if (best >= 0 && loops[best].radius >= options.neck * parent_radius) best = -1;
      return std::pair(best, widens);
    };
    // A thin loop, and soon after it (within its radius) one thinner by half again with an elongated
    // part beyond it: the first was in a stump (the rump before the tail), and the part starts at the
    // second.
    auto thin_part = [&](int from, double limit) {
      int found = -1;
      for (int i = from; i < n && found < 0; ++i)
        if (loops[i].clean && loops[i].radius < limit) found = i;
      for (bool moved = found >= 0; moved;) {
        moved = false;
        for (int j = found + 1; j < n && along[j] - along[found] <= loops[found].radius; ++j)
          if (loops[j].clean && loops[j].radius < 0.5 * loops[found].radius && along.back() - along[j] >= 3 * loops[j].radius) {
            found = j;
            moved = true;
            break;
          }
      }
      return found;
    };
    int at = -1;
    bool bulb = false;  // cut where the branch narrows before it widens again (a head)
    const double thin = (parent == body_name ? 1.0 : 0.8) * options.continuation * parent_radius;
    if (start >= 0 && branch.children.empty()) {
      at = thin_part(start, thin);
      // Before it gets that thin, it narrows and widens again by 15 %: a head on the body.
      if (parent == body_name)
        if (const auto [best, widens] = narrowest(); best >= 0 && widens && (at < 0 || best < at)) {
          // ... over a length: out to its tip (the skeleton's end and its radius) it is at least
          // twice as long as its narrowest loop's radius (a head; not the top of a leg that meets
          // another leg's loops at the hip).
          const int widest = widest_loop(loops, best);
          if (loops[widest].radius >= 1.15 * loops[best].radius && along[widest] - along[best] >= loops[best].radius &&
              along.back() + loops[n - 1].radius - along[best] >= 2.0 * loops[best].radius)
            at = best, bulb = true;
        }
    } else if (start >= 0) {
      // Off the body, a branch that forks again and is thin early (a neck, its head beyond) is cut
      // there; the neck's head is cut off it below.
      if (parent == body_name) at = thin_part(start, thin);
      if (const int best = narrowest().first; at < 0 || (best >= 0 && best < at)) at = best;
      // A branch of the body that is mostly two branches of a size (a pelvis carrying the hind
      // legs; not a head carrying its ears) is more body: its branches are the parts.
      if (parent == body_name && branch.children.size() >= 2) {
        std::vector<double> sizes;
        for (int c : branch.children) sizes.push_back(subtree_area(c));
        std::sort(sizes.rbegin(), sizes.rend());
        if (sizes[1] >= 0.5 * sizes[0] && sizes[1] >= 0.3 * subtree_area(b)) at = -1;
      }
    }
    // A part's largest branch is the rest of it (a head's snout), not a part of its own.
    if (rest_of_parent) at = -1;
    std::string here = parent;
    double here_radius = parent_radius;
    std::string why;
    // A cut that meets another boundary is tried a little further out (eight points at most).
    for (int i = at, tries = 0; at >= 0 && i < n && tries < 8; ++i) {
      if (!loops[i].clean) continue;
      ++tries;
      const Crossing& cut = loops[i];
      const std::string name = d.unique_name("part-" + std::to_string(next_name));
      Decomposition trial = d;
      try {
        trial.cut_by_plane(parent_id, cut.plane, cut.seed, name, parent);
        const ComponentStats stats = trial.stats(trial.require(name).id);
        if (stats.area < options.min_area * total_area)
          throw Error(cat("it would be ", 100 * stats.area / total_area, " % of the surface, less than ", 100 * options.min_area, " %"));
        if (trial.stats(trial.require(parent).id).area < stats.area)
          throw Error(cat("it would be larger than what is left of `", parent, "`"));
        ++next_name;
        d = std::move(trial);
        out.cuts.push_back({parent, cut.plane, cut.seed, name, parent});
        out.parts.push_back(part_beyond(branch, name, parent, cut, stats));
        here = name;
        // The part's own radius, for its parts: its widest clean loop beyond the cut.
        here_radius = loops[widest_loop(loops, i)].radius;
        why.clear();
        if (parent == body_name)
          if (const int k = neck_end(loops, along, i); k >= 0)
            if (auto head = split_off(branch, name, k); !head.empty()) {
              necks[name] = head;
              here = head;
              here_radius = loops[widest_loop(loops, k)].radius;
            }
        // A head whose branch goes on into a thin end (an ear or a horn that is the skeleton's way
        // out of the head): that end is a part of the head.
        if (bulb && branch.children.empty()) {
          for (int j = widest_loop(loops, i); j < n; ++j)
            if (loops[j].clean && loops[j].radius < 0.8 * options.continuation * here_radius &&
                along.back() - along[j] >= 2 * loops[j].radius) {
              split_off(branch, here, j);
              break;
            }
        }
        break;
      } catch (const Error& e) {
        why = e.what();
      }
    }
    if (!why.empty())
      out.notes.push_back(cat("the branch of the skeleton at (", loops[at].plane.point.transpose(), ") was not cut off: ", why));
    // Of a part's branches, the largest is the rest of it (a head's snout) if it is at least twice
    // the next (else they are all parts: two ears of a size); short branches that fork
    // again at once (shorter than the part's radius) are looked through.
    std::vector<int> next = branch.children;
    if (here != body_name) next = looked_through(branch.children, here_radius);
    int rest = -1;
    if (here != body_name && (here != parent || rest_of_parent)) {
      double second = 0;
      for (int c : next)
        if (rest < 0 || subtree_area(c) > subtree_area(rest)) {
          if (rest >= 0) second = subtree_area(rest);
          rest = c;
        } else {
          second = std::max(second, subtree_area(c));
        }
      // Two of a size (a head's two ears, its snout pruned away) are both parts of it.
      if (rest >= 0 && subtree_area(rest) < 2 * second) rest = -1;
    }
    for (int c : next) visit(c, here, here_radius, c == rest);
  }
};

}  // namespace

AutoParts auto_parts(const Decomposition& decomposition, ComponentId component, const AutoPartsOptions& options) {
  const Component* whole = decomposition.find(component);
  if (!whole) throw Error(cat("there is no component with id ", component));
  if (decomposition.components().size() != 1)
    throw Error(cat("automatic parts start from a mesh in one component; this one has ",
                    decomposition.components().size(), " (undo the cuts, or merge them, first)"));
  const TriMesh& mesh = decomposition.mesh();
  AutoParts out;
  AutoPart body;
  body.name = whole->name;
  body.kind = PartKind::kBody;
  const TopologySummary topology = topology_summary(mesh);
  if (!topology.closed() || topology.pieces != 1) {
    out.notes.push_back(cat("no automatic parts: the mesh ",
                            !topology.closed() ? (topology.boundary_loops == 1 ? std::string("has a hole")
                                                                                 : cat("has ", topology.boundary_loops, " holes"))
                                               : cat("is in ", topology.pieces, " pieces"),
                            ", and the skeleton they come from needs one closed surface; cut it by hand"));
    out.parts.push_back(body);
    return out;
  }
  Tree t;
  try {
    t = skeleton_tree(mesh);
  } catch (const Error& e) {
    out.notes.push_back(cat("no automatic parts: ", e.what()));
    out.parts.push_back(body);
    return out;
  }
  out.skeleton_points = static_cast<int>(t.point.size());
  const int root = area_centroid(t);
  root_at(t, root);
  if (t.dropped_edges > 0)
    out.notes.push_back(cat("the mesh has handles (genus ", topology.genus,
                            "): their loops in the skeleton were opened, and cuts that cannot separate a part are skipped"));
  t.alive.assign(t.point.size(), 1);
  const double total_area = std::accumulate(t.area.begin(), t.area.end(), 0.0);
  prune(t, options, total_area);

  Builder builder{options, decomposition, t, {}, total_area, body.name, {}, 1, {}};
  // Branches, from the root outwards.
  std::vector<int> top;
  std::queue<std::pair<int, int>> todo;  // (first point, parent branch or -1)
  for (int c : alive_children(t, root)) todo.push({c, -1});
  while (!todo.empty()) {
    auto [start, parent_branch] = todo.front();
    todo.pop();
    Branch b;
    b.fork = t.parent[start];
    b.points = chain_from(t, start);
    const int id = static_cast<int>(builder.branches.size());
    builder.branches.push_back(b);
    if (parent_branch < 0) top.push_back(id); else builder.branches[parent_branch].children.push_back(id);
    for (int c : alive_children(t, builder.branches[id].points.back())) todo.push({c, id});
  }
  // The body's radius: the median of the loops round the skeleton next to its centre.
  std::vector<double> near;
  for (int c : alive_children(t, root)) {
    const Eigen::Vector3d along = t.point[c] - t.point[root];
    if (along.norm() < 1e-12) continue;
    const Crossing loop = crossing_at(decomposition, component, t.point[c], along.normalized(), options.round);
    if (loop.clean) near.push_back(loop.radius);
  }
  if (near.empty()) near.push_back(t.radius[root]);
  const double body_radius = median(near);

  builder.out.parts.push_back(body);
  builder.out.skeleton_points = out.skeleton_points;
  builder.out.notes = out.notes;
  // Short branches that fork again at once (a pelvis between two hind legs) are looked through here
  // too: their branches leave the body.
  for (int b : builder.looked_through(top, body_radius)) builder.visit(b, body.name, body_radius);
  out = std::move(builder.out);
  const Decomposition& d = builder.d;

  // The body's centroid, and each part's tip and length.
  {
    const ComponentStats stats = d.stats(d.require(body.name).id);
    out.parts.front().centroid = stats.centroid;
    out.parts.front().attach = stats.centroid;
    out.parts.front().area = stats.area / total_area;
    out.parts.front().radius = body_radius;
  }
  for (auto& part : out.parts) {
    if (part.kind == PartKind::kBody) continue;
    double best = -std::numeric_limits<double>::infinity();
    for (auto f : d.faces_of(d.require(part.name).id))
      for (auto v : mesh.fv_range(f)) {
        const double s = (to_eigen(mesh.point(v)) - part.attach).dot(part.direction);
        if (s > best) best = s, part.tip = v;
      }
    part.length = best;
  }

  // Step 4: kinds.
  auto index_of = [&](const std::string& name) {
    for (size_t i = 0; i < out.parts.size(); ++i)
      if (out.parts[i].name == name) return static_cast<int>(i);
    return -1;
  };
  std::vector<int> first;  // parts cut from the body
  for (size_t i = 1; i < out.parts.size(); ++i)
    if (out.parts[i].parent == body.name) first.push_back(static_cast<int>(i));
  // Legs: the largest set of body parts pointing about the same way (within 40 degrees of their
  // mean; splayed legs are 40 degrees apart); "down" is the normal of the ground their tips stand on;
  // then every body part within 50 degrees of down that stands as those on the ground do: it leaves
  // the body below its centroid at about their height and ends near their depth.
  std::vector<int> candidates;
  for (int i : first)
    if (!builder.necks.count(out.parts[i].name)) candidates.push_back(i);
  auto length_of = [&](const std::vector<int>& set) {
    double a = 0;
    for (int k : set) a += out.parts[k].length;
    return a;
  };
  auto mean_direction = [&](const std::vector<int>& set) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (int k : set) m += out.parts[k].direction;
    return m.norm() > 1e-12 ? Eigen::Vector3d(m.normalized()) : Eigen::Vector3d::Zero();
  };
  auto within = [&](const Eigen::Vector3d& way, double degrees) {
    std::vector<int> set;
    for (int k : candidates)
      if (out.parts[k].direction.dot(way) >= std::cos(degrees * M_PI / 180)) set.push_back(k);
    return set;
  };
  std::vector<int> legs;
  for (int i : candidates) {
    std::vector<int> set = within(out.parts[i].direction, 40);
    for (int round_ = 0; round_ < 3; ++round_) set = within(mean_direction(set), 40);
    if (set.size() > legs.size() || (set.size() == legs.size() && length_of(set) > length_of(legs))) legs = set;
  }
  // Down: the normal of the ground the tips stand on: of the planes through three tips, the one with
  // the most tips within 15 % of a leg's length of it (then the least sum of distances), refitted to
  // them; a drooping tail's tip is off it. With fewer than three tips, or tips in a line, their mean
  // direction.
  auto ground_of = [&](const std::vector<int>& set) {
    const Eigen::Vector3d mean = mean_direction(set);
    std::vector<double> lengths;
    std::vector<Eigen::Vector3d> tips;
    for (int k : set) lengths.push_back(out.parts[k].length), tips.push_back(to_eigen(mesh.point(out.parts[k].tip)));
    const double off = 0.15 * median(lengths);
    const size_t n = set.size();
    std::vector<int> best;
    double best_sum = std::numeric_limits<double>::infinity();
    Eigen::Vector3d best_normal = mean;
    for (size_t a = 0; a < n; ++a)
      for (size_t b = a + 1; b < n; ++b)
        for (size_t c = b + 1; c < n; ++c) {
          Eigen::Vector3d normal = (tips[b] - tips[a]).cross(tips[c] - tips[a]);
          if (normal.norm() < 1e-9 * std::max(1.0, (tips[b] - tips[a]).squaredNorm())) continue;
          normal.normalize();
          if (normal.dot(mean) < 0) normal = -normal;
          if (normal.dot(mean) < std::cos(45.0 * M_PI / 180)) continue;
          std::vector<int> on;
          double sum = 0;
          for (size_t k = 0; k < n; ++k)
            if (const double o = std::abs((tips[k] - tips[a]).dot(normal)); o <= off) on.push_back(set[k]), sum += o;
          if (on.size() > best.size() || (on.size() == best.size() && sum < best_sum)) best = on, best_sum = sum, best_normal = normal;
        }
    if (best.size() < 3) return std::pair(mean, set);
    // The plane through all of them (least squares).
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (int k : best) centre += to_eigen(mesh.point(out.parts[k].tip));
    centre /= static_cast<double>(best.size());
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (int k : best) {
      const Eigen::Vector3d q = to_eigen(mesh.point(out.parts[k].tip)) - centre;
      spread += q * q.transpose();
    }
    Eigen::Vector3d normal = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvectors().col(0);
    if (normal.dot(best_normal) < 0) normal = -normal;
    return std::pair(Eigen::Vector3d(normal), best);
  };
  auto standing = [&](const Eigen::Vector3d& down, const std::vector<int>& like, const std::vector<int>& of) {
    std::vector<double> heights, depths, lengths;
    for (int k : like) {
      heights.push_back(out.parts[k].attach.dot(down));
      depths.push_back(to_eigen(mesh.point(out.parts[k].tip)).dot(down));
      lengths.push_back(out.parts[k].length);
    }
    const double height = median(heights), ground = median(depths), reach = 0.35 * median(lengths);
    const double centre = out.parts.front().centroid.dot(down);
    std::vector<int> kept;
    for (int k : of) {
      const AutoPart& p = out.parts[k];
      if (p.direction.dot(down) >= std::cos(50.0 * M_PI / 180) && p.attach.dot(down) > centre &&
          std::abs(p.attach.dot(down) - height) <= body_radius &&
          std::abs(to_eigen(mesh.point(p.tip)).dot(down) - ground) <= reach)
        kept.push_back(k);
    }
    return kept;
  };
  if (legs.size() >= 2) {
    const auto [down, on_ground] = ground_of(legs);
    legs = standing(down, on_ground, candidates);
  }
  if (legs.size() < 2) legs.clear();
  double leg_area = 0;
  for (int i : legs) {
    out.parts[i].kind = PartKind::kLeg;
    out.down += out.parts[i].direction;
    leg_area += out.parts[i].area;
  }
  if (!legs.empty()) out.down.normalize(), leg_area /= static_cast<double>(legs.size());
  // The head: the largest other part of the body (with the head a neck carries), a long thin one
  // (a tail, longer than three times its radius where cut) counting for less in proportion.
  auto with_head = [&](int i) {
    const auto n = builder.necks.find(out.parts[i].name);
    return out.parts[i].area + (n == builder.necks.end() ? 0.0 : out.parts[index_of(n->second)].area);
  };
  auto head_score = [&](int i) {
    const auto n = builder.necks.find(out.parts[i].name);
    const AutoPart& bulb = n == builder.necks.end() ? out.parts[i] : out.parts[index_of(n->second)];
    const double elongation = bulb.length / std::max(bulb.radius, 1e-12);
    return with_head(i) * std::min(1.0, 3.0 / elongation);
  };
  for (auto& part : out.parts)
    if (part.kind != PartKind::kBody && part.kind != PartKind::kLeg) part.kind = PartKind::kLimb;
  int head = -1, neck = -1;
  for (int i : first)
    if (out.parts[i].kind == PartKind::kLimb && (head < 0 || head_score(i) > head_score(head))) head = i;
  if (head >= 0 && (legs.empty() || with_head(head) >= 0.5 * leg_area)) {
    if (const auto n = builder.necks.find(out.parts[head].name); n != builder.necks.end()) {
      neck = head;
      head = index_of(n->second);
      out.parts[neck].kind = PartKind::kNeck;
    }
    out.parts[head].kind = PartKind::kHead;
    Eigen::Vector3d front = out.parts[neck >= 0 ? neck : head].attach - out.parts.front().centroid;
    if (!legs.empty()) front -= front.dot(out.down) * out.down;
    // The tail: of the other parts of the body, the one that leaves it furthest behind (against the
    // head's side), if it leaves it behind the centre by half the body's radius or points away from
    // the head.
    const Eigen::Vector3d head_way = out.parts[neck >= 0 ? neck : head].direction;
    const Eigen::Vector3d ahead = front.norm() > 1e-12 ? Eigen::Vector3d(front.normalized()) : head_way;
    auto behind = [&](int i) { return -(out.parts[i].attach - out.parts.front().centroid).dot(ahead); };
    int tail = -1;
    for (int i : first)
      if (out.parts[i].kind == PartKind::kLimb &&
          (out.parts[i].direction.dot(head_way) < -0.3 || behind(i) > 0.5 * body_radius) &&
          (tail < 0 || behind(i) > behind(tail)))
        tail = i;
    if (tail >= 0) out.parts[tail].kind = PartKind::kTail;
    for (auto& part : out.parts)
      if (part.parent == out.parts[head].name)
        part.kind = part.flatness < 1.6 && part.length >= 2.5 * part.radius ? PartKind::kHorn : PartKind::kEar;
    front = out.parts[head].attach - out.parts.front().centroid;
    if (!legs.empty()) front -= front.dot(out.down) * out.down;
    if (front.norm() > 1e-12) out.front = front.normalized();
  } else {
    head = -1;
  }

  // Names: the kind, then front/back and left/right where there are several.
  std::map<std::string, std::string> rename;
  std::map<std::string, int> used;
  used[body.name] = 1;
  const Eigen::Vector3d up = -out.down;
  const Eigen::Vector3d left = up.cross(out.front);
  for (auto& part : out.parts) {
    if (part.kind == PartKind::kBody) continue;
    std::string name = part_kind_name(part.kind);
    const bool sided = part.kind == PartKind::kLeg || part.kind == PartKind::kHorn || part.kind == PartKind::kEar;
    const Eigen::Vector3d from = part.attach - (part.kind == PartKind::kLeg || head < 0
                                                    ? out.parts.front().centroid
                                                    : out.parts[head].centroid);
    if (sided && out.front.norm() > 0 && part.kind == PartKind::kLeg)
      name += from.dot(out.front) >= 0 ? "-front" : "-back";
    if (sided && out.front.norm() > 0 && out.down.norm() > 0) name += from.dot(left) >= 0 ? "-left" : "-right";
    std::string unique = name;
    for (int k = 2; used.count(unique); ++k) unique = name + "-" + std::to_string(k);
    used[unique] = 1;
    rename[part.name] = unique;
    part.name = unique;
  }
  for (auto& part : out.parts)
    if (rename.count(part.parent)) part.parent = rename[part.parent];
  for (auto& cut : out.cuts)
    for (std::string* s : {&cut.component, &cut.above, &cut.below})
      if (rename.count(*s)) *s = rename[*s];
  return out;
}

}  // namespace mm
