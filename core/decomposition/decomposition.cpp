#include "core/decomposition/decomposition.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "core/base/error.h"
#include "core/base/two_threads.h"
#include "core/mesh/limits.h"
#include "core/mesh/paths.h"

namespace mm {

std::optional<std::string> component_name_problem(const std::string& name) {
  if (name.empty()) return std::string("a component name must not be empty");
  if (name.size() > 64) return cat("the name `", name.substr(0, 20), "...` is longer than 64 characters");
  for (unsigned char c : name)
    if (c < 32 || c == 127) return cat("the name `", name, "` contains a control character");
  // Names are saved in the JSON project file, which holds UTF-8 only (RFC 3629: no overlong forms,
  // no surrogates, nothing above U+10FFFF).
  for (size_t i = 0; i < name.size();) {
    const auto byte = [&](size_t k) { return i + k < name.size() ? static_cast<unsigned char>(name[i + k]) : 0; };
    const unsigned char c = byte(0);
    size_t n = 0;
    unsigned char lo = 0x80, hi = 0xbf;  // range of the second byte
    if (c < 0x80) n = 1;
    else if (c >= 0xc2 && c <= 0xdf) n = 2;
    else if (c >= 0xe0 && c <= 0xef) n = 3, lo = c == 0xe0 ? 0xa0 : 0x80, hi = c == 0xed ? 0x9f : 0xbf;
    else if (c >= 0xf0 && c <= 0xf4) n = 4, lo = c == 0xf0 ? 0x90 : 0x80, hi = c == 0xf4 ? 0x8f : 0xbf;
    bool valid = n > 0 && (n == 1 || (byte(1) >= lo && byte(1) <= hi));
    for (size_t k = 2; valid && k < n; ++k) valid = byte(k) >= 0x80 && byte(k) <= 0xbf;
    if (!valid) return std::string("a component name must be UTF-8 text");
    i += n;
  }
  if (name.front() == ' ' || name.back() == ' ') return cat("the name `", name, "` has leading or trailing spaces");
  return std::nullopt;
}

Decomposition::Decomposition(std::shared_ptr<const TriMesh> mesh, const std::vector<int>& face_labels,
                             const std::vector<std::string>& names)
    : mesh_(std::move(mesh)) {
  MM_ASSERT(mesh_, "decomposition without a mesh");
  MM_ASSERT(face_labels.size() == mesh_->n_faces(), face_labels.size(), " labels for ", mesh_->n_faces(), " faces");
  std::vector<int> id_of(names.size(), -1);
  labels_.resize(face_labels.size());
  for (size_t f = 0; f < face_labels.size(); ++f) {
    const int g = face_labels[f];
    MM_ASSERT(g >= 0 && g < static_cast<int>(names.size()), "face ", f, " has label ", g);
    if (id_of[g] < 0) id_of[g] = -2;  // used
  }
  for (size_t g = 0; g < names.size(); ++g) {
    if (id_of[g] != -2) continue;
    std::string name = names[g];
    if (component_name_problem(name) || find(name)) name = unique_name(component_name_problem(name) ? "part" : name);
    id_of[g] = add_component(name);
  }
  for (size_t f = 0; f < face_labels.size(); ++f) labels_[f] = id_of[face_labels[f]];
  rebuild_derived();
}

ComponentId Decomposition::add_component(const std::string& name) {
  components_.push_back({next_id_, name});
  return next_id_++;
}

const Component* Decomposition::find(const std::string& name) const {
  for (const auto& c : components_)
    if (c.name == name) return &c;
  return nullptr;
}

const Component* Decomposition::find(ComponentId id) const {
  auto it = std::lower_bound(components_.begin(), components_.end(), id,
                             [](const Component& c, ComponentId i) { return c.id < i; });
  return it != components_.end() && it->id == id ? &*it : nullptr;
}

const Component& Decomposition::require(const std::string& name) const {
  if (const auto* c = find(name)) return *c;
  std::string known;
  for (const auto& c : components_) known += (known.empty() ? "" : ", ") + c.name;
  throw Error(cat("there is no component `", name, "`; the components are: ", known));
}

std::vector<FaceHandle> Decomposition::faces_of(ComponentId id) const {
  std::vector<FaceHandle> faces;
  for (size_t f = 0; f < labels_.size(); ++f)
    if (labels_[f] == id) faces.push_back(mesh_->face_handle(static_cast<int>(f)));
  return faces;
}

bool Decomposition::touches(ComponentId id, VertexHandle v) const {
  for (auto f : mesh_->vf_range(v))
    if (labels_[f.idx()] == id) return true;
  return false;
}

std::vector<const Connection*> Decomposition::connections_between(ComponentId a, ComponentId b) const {
  if (a > b) std::swap(a, b);
  std::vector<const Connection*> out;
  for (const auto& c : connections_)
    if (c.a == a && c.b == b) out.push_back(&c);
  return out;
}

std::vector<ComponentId> Decomposition::neighbours(ComponentId id) const {
  std::set<ComponentId> out;
  for (const auto& c : connections_) {
    if (c.a == id) out.insert(c.b);
    if (c.b == id) out.insert(c.a);
  }
  return {out.begin(), out.end()};
}

namespace {

// Is h a boundary halfedge of the component labelled `id` (its face in the component, the face on
// the other side not)?
bool is_component_boundary(const TriMesh& mesh, const std::vector<ComponentId>& labels, ComponentId id,
                           OpenMesh::SmartHalfedgeHandle h) {
  auto f = h.face();
  if (!f.is_valid() || labels[f.idx()] != id) return false;
  auto g = h.opp().face();
  return !g.is_valid() || labels[g.idx()] != id;
}

// Boundary loops of one component under `labels`: from each unvisited boundary halfedge, walk to the
// next boundary halfedge by rotating around its end vertex through the component's faces.
// `faces` are the component's faces in face order.
std::vector<std::vector<HalfedgeHandle>> component_loops(const TriMesh& mesh, const std::vector<ComponentId>& labels,
                                                         ComponentId id, const std::vector<FaceHandle>& faces,
                                                         std::vector<char>& visited) {
  std::vector<std::vector<HalfedgeHandle>> loops;
  for (auto f : faces) {
    for (auto h : mesh.fh_range(f)) {
      if (visited[h.idx()] || !is_component_boundary(mesh, labels, id, h)) continue;
      std::vector<HalfedgeHandle> loop;
      auto cur = h;
      while (!visited[cur.idx()]) {
        visited[cur.idx()] = 1;
        loop.push_back(cur);
        auto next = cur.next();
        int guard = 0;
        while (!is_component_boundary(mesh, labels, id, next)) {
          next = next.opp().next();
          MM_ASSERT(++guard < 10000, "runaway boundary walk around vertex ", cur.to().idx());
        }
        cur = next;
      }
      MM_ASSERT(cur == loop.front(), "component boundary walk of ", id, " did not close");
      loops.push_back(std::move(loop));
    }
  }
  return loops;
}

// The component on the other side of boundary halfedge h, or -1 for a hole of the mesh.
ComponentId across(const std::vector<ComponentId>& labels, OpenMesh::SmartHalfedgeHandle h) {
  auto g = h.opp().face();
  return g.is_valid() ? labels[g.idx()] : -1;
}

}  // namespace

std::vector<std::vector<FaceHandle>> Decomposition::faces_by_component() const {
  ComponentId largest = -1;
  for (const auto& c : components_) largest = std::max(largest, c.id);
  std::vector<int> slot(static_cast<size_t>(largest + 1), -1);
  for (size_t i = 0; i < components_.size(); ++i) slot[components_[i].id] = static_cast<int>(i);
  std::vector<std::vector<FaceHandle>> faces(components_.size());
  for (size_t f = 0; f < labels_.size(); ++f) {
    const ComponentId c = labels_[f];
    if (c >= 0 && c <= largest && slot[c] >= 0) faces[slot[c]].push_back(mesh_->face_handle(static_cast<int>(f)));
  }
  return faces;
}

void Decomposition::rebuild_derived() {
  connections_.clear();
  std::vector<char> visited(mesh_->n_halfedges(), 0);
  const auto faces = faces_by_component();
  for (size_t i = 0; i < components_.size(); ++i) {
    const auto& comp = components_[i];
    for (auto& loop : component_loops(*mesh_, labels_, comp.id, faces[i], visited)) {
      const size_t n = loop.size();
      // Rotate so that the loop starts where the neighbour changes (if it ever does).
      size_t start = 0;
      for (size_t i = 0; i < n; ++i) {
        if (across(labels_, loop[i]) != across(labels_, loop[(i + n - 1) % n])) {
          start = i;
          break;
        }
      }
      std::rotate(loop.begin(), loop.begin() + start, loop.end());
      const bool single = start == 0;  // one neighbour along the whole loop
      for (size_t i = 0; i < n;) {
        const ComponentId other = across(labels_, loop[i]);
        size_t j = i;
        while (j < n && across(labels_, loop[j]) == other) ++j;
        if (other > comp.id) {  // record each connection once, from the smaller id's side
          Connection c;
          c.a = comp.id;
          c.b = other;
          c.halfedges.assign(loop.begin() + i, loop.begin() + j);
          c.closed = single;
          connections_.push_back(std::move(c));
        }
        i = j;
      }
    }
  }
  std::sort(connections_.begin(), connections_.end(), [](const Connection& x, const Connection& y) {
    if (x.a != y.a) return x.a < y.a;
    if (x.b != y.b) return x.b < y.b;
    return x.halfedges.front().idx() < y.halfedges.front().idx();
  });
  for (size_t i = 0; i < connections_.size(); ++i) connections_[i].index = static_cast<int>(i);
}

std::vector<BoundaryLoop> Decomposition::boundary_loops(ComponentId id) const {
  std::vector<char> visited(mesh_->n_halfedges(), 0);
  std::map<int, int> connection_of_halfedge;  // halfedge index -> connection (either side)
  for (const auto& c : connections_)
    for (auto h : c.halfedges) {
      connection_of_halfedge[h.idx()] = c.index;
      connection_of_halfedge[h.opp().idx()] = c.index;
    }
  std::vector<BoundaryLoop> out;
  for (auto& loop : component_loops(*mesh_, labels_, id, faces_of(id), visited)) {
    BoundaryLoop b;
    for (auto h : loop) {
      auto it = connection_of_halfedge.find(h.idx());
      if (it == connection_of_halfedge.end()) {
        ++b.hole_edges;
      } else if (b.connections.empty() || b.connections.back() != it->second) {
        b.connections.push_back(it->second);
      }
    }
    if (b.connections.size() > 1 && b.connections.front() == b.connections.back()) b.connections.pop_back();
    b.halfedges = std::move(loop);
    out.push_back(std::move(b));
  }
  return out;
}

// Scratch of the statistics, shared by the components of one all_stats() call: a half-edge or a
// face belongs to one component, so their marks need no clearing between components; vertices are
// shared, so theirs are stamps.
struct Decomposition::StatsScratch {
  std::vector<char> halfedge_visited, face_seen;
  std::vector<int> vertex_stamp;
  std::vector<FaceHandle> stack;
  int stamp = 0;
};

ComponentStats Decomposition::stats(ComponentId id) const {
  StatsScratch scratch;
  return stats_of(id, faces_of(id), scratch);
}

std::vector<ComponentStats> Decomposition::all_stats() const {
  const auto faces = faces_by_component();
  std::vector<ComponentStats> out(components_.size());
  // On a large mesh the components are shared between two threads (the larger ones first, each to
  // the thread with fewer faces so far). Each component's figures depend on its faces alone, so the
  // result is the same with either thread.
  std::vector<int> order(components_.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return faces[a].size() > faces[b].size(); });
  std::vector<int> thread_of(components_.size(), 0);
  const bool two = labels_.size() >= 200000 && components_.size() > 1;
  if (two) {
    size_t load[2] = {0, 0};
    for (int i : order) {
      thread_of[i] = load[1] < load[0] ? 1 : 0;
      load[thread_of[i]] += faces[i].size();
    }
  }
  auto run = [&](int thread) {
    StatsScratch scratch;
    for (int i : order)
      if (thread_of[i] == thread) out[i] = stats_of(components_[i].id, faces[i], scratch);
  };
  if (two) {
    on_two_threads([&] { run(0); }, [&] { run(1); });
  } else {
    run(0);
  }
  return out;
}

ComponentStats Decomposition::stats_of(ComponentId id, const std::vector<FaceHandle>& faces, StatsScratch& scratch) const {
  ComponentStats s;
  s.triangles = static_cast<int>(faces.size());
  if (faces.empty()) return s;
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (auto f : faces) {
    const double a = face_area(*mesh_, f);
    const Eigen::Vector3d c = face_centroid(*mesh_, f);
    s.area += a;
    s.centroid += a * c;
    second += a * c * c.transpose();
  }
  if (s.area > 0) {
    s.centroid /= s.area;
    const Eigen::Matrix3d covariance = second / s.area - s.centroid * s.centroid.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    for (int k = 0; k < 3; ++k) {
      s.axes.col(k) = solver.eigenvectors().col(2 - k);
      s.spread[k] = std::sqrt(std::max(0.0, solver.eigenvalues()[2 - k]));
    }
    if (s.axes.determinant() < 0) s.axes.col(2) *= -1;
  }
  // Genus from the component's own Euler characteristic: chi = V - E + F = 2p - 2g - b. Counted
  // without node containers (two std::sets were a fifth of `info` on 1.49M triangles, issue 19): a
  // vertex at its first corner met, an edge from the smaller of its two half-edges when both of
  // its faces are the component's.
  if (scratch.vertex_stamp.empty()) {
    scratch.vertex_stamp.assign(mesh_->n_vertices(), -1);
    scratch.halfedge_visited.assign(mesh_->n_halfedges(), 0);
    scratch.face_seen.assign(mesh_->n_faces(), 0);
  }
  const int stamp = scratch.stamp++;
  int vertices = 0, edges = 0;
  for (auto f : faces) {
    for (auto h : mesh_->fh_range(f)) {
      if (int& mark = scratch.vertex_stamp[h.to().idx()]; mark != stamp) {
        mark = stamp;
        ++vertices;
      }
      const auto g = h.opp().face();
      if (!g.is_valid() || labels_[g.idx()] != id || h.idx() < h.opp().idx()) ++edges;
    }
  }
  s.boundaries = static_cast<int>(component_loops(*mesh_, labels_, id, faces, scratch.halfedge_visited).size());
  // Face-connected pieces.
  for (auto f : faces) {
    if (scratch.face_seen[f.idx()]) continue;
    ++s.pieces;
    scratch.face_seen[f.idx()] = 1;
    scratch.stack.assign(1, f);
    while (!scratch.stack.empty()) {
      const auto g = scratch.stack.back();
      scratch.stack.pop_back();
      for (auto n : mesh_->ff_range(g))
        if (labels_[n.idx()] == id && !scratch.face_seen[n.idx()]) {
          scratch.face_seen[n.idx()] = 1;
          scratch.stack.push_back(n);
        }
    }
  }
  const int chi = vertices - edges + s.triangles;
  s.genus = (2 * s.pieces - chi - s.boundaries) / 2;
  return s;
}

std::vector<VertexHandle> Decomposition::junction_vertices() const {
  std::vector<VertexHandle> out;
  for (auto v : mesh_->vertices()) {
    ComponentId first = -1, second = -1;
    bool junction = false;
    for (auto f : v.faces()) {
      const ComponentId c = labels_[f.idx()];
      if (first < 0 || c == first) {
        first = c;
      } else if (second < 0 || c == second) {
        second = c;
      } else {
        junction = true;
        break;
      }
    }
    if (junction) out.push_back(v);
  }
  return out;
}

std::vector<std::string> Decomposition::problems() const { return problems(all_stats()); }

std::vector<std::string> Decomposition::problems(const std::vector<ComponentStats>& stats) const {
  std::vector<std::string> out;
  const auto junctions = junction_vertices();
  if (!junctions.empty())
    out.push_back(cat(junctions.size(), " vertices are shared by three or more components (the first: vertex ",
                      file_index(*mesh_, junctions.front()) + 1,
                      "); the connections there are not closed loops, which later stages need. Move a cut"));
  for (size_t i = 0; i < components_.size(); ++i) {
    const auto& c = components_[i];
    const auto pieces = stats[i].pieces;
    if (pieces > 1)
      out.push_back(cat("component `", c.name, "` is made of ", pieces, " separate pieces; split it into its connected parts"));
  }
  return out;
}

std::vector<std::vector<FaceHandle>> Decomposition::pieces_of(ComponentId id, const std::vector<ComponentId>& labels) const {
  std::vector<std::vector<FaceHandle>> pieces;
  std::vector<char> seen(labels.size(), 0);
  std::vector<FaceHandle> stack;
  for (size_t f = 0; f < labels.size(); ++f) {
    if (labels[f] != id || seen[f]) continue;
    std::vector<FaceHandle> piece;
    seen[f] = 1;
    stack.push_back(mesh_->face_handle(static_cast<int>(f)));
    while (!stack.empty()) {
      auto g = stack.back();
      stack.pop_back();
      piece.push_back(g);
      for (auto n : mesh_->ff_range(g)) {
        if (labels[n.idx()] == id && !seen[n.idx()]) {
          seen[n.idx()] = 1;
          stack.push_back(n);
        }
      }
    }
    pieces.push_back(std::move(piece));
  }
  return pieces;
}

std::vector<char> Decomposition::flood(ComponentId c, const std::vector<FaceHandle>& seeds,
                                       const std::vector<char>& blocked) const {
  std::vector<char> in(labels_.size(), 0);
  std::vector<FaceHandle> stack;
  for (auto s : seeds) {
    if (labels_[s.idx()] == c && !in[s.idx()]) {
      in[s.idx()] = 1;
      stack.push_back(s);
    }
  }
  while (!stack.empty()) {
    auto f = stack.back();
    stack.pop_back();
    for (auto h : mesh_->fh_range(f)) {
      if (blocked[h.edge().idx()]) continue;
      auto g = h.opp().face();
      if (g.is_valid() && labels_[g.idx()] == c && !in[g.idx()]) {
        in[g.idx()] = 1;
        stack.push_back(g);
      }
    }
  }
  return in;
}

std::string Decomposition::unique_name(const std::string& base) const {
  if (!find(base)) return base;
  for (int k = 2;; ++k) {
    std::string candidate = cat(base, "-", k);
    if (!find(candidate)) return candidate;
  }
}

void Decomposition::validate_new_name(const std::string& name, ComponentId ignoring) const {
  if (auto problem = component_name_problem(name)) throw Error(*problem);
  if (const auto* c = find(name); c && c->id != ignoring)
    throw Error(cat("a component called `", name, "` already exists on this mesh; choose another name"));
}

void Decomposition::commit(std::vector<ComponentId> labels, std::vector<Component> components, EditReport& report) {
  auto pairs = [](const std::vector<Connection>& list) {
    std::set<std::pair<ComponentId, ComponentId>> out;
    for (const auto& c : list) out.insert({c.a, c.b});
    return out;
  };
  const auto before = pairs(connections_);
  for (size_t f = 0; f < labels.size(); ++f) report.faces_moved += labels[f] != labels_[f];
  labels_ = std::move(labels);
  components_ = std::move(components);
  std::sort(components_.begin(), components_.end(), [](const Component& a, const Component& b) { return a.id < b.id; });
  rebuild_derived();
  const auto after = pairs(connections_);
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(report.connections_added));
  std::set_difference(before.begin(), before.end(), after.begin(), after.end(),
                      std::back_inserter(report.connections_removed));
}

namespace {
// Checks an edit result that replaces one component by parts: every part non-empty and in one piece,
// and no new vertices where three components meet.
void require_valid_parts(const Decomposition& before, const std::vector<ComponentId>& labels,
                         const std::vector<std::pair<ComponentId, std::string>>& parts, const std::string& what,
                         const std::function<size_t(ComponentId)>& pieces, const std::function<size_t()>& junctions) {
  for (const auto& [id, name] : parts) {
    const auto count = std::count(labels.begin(), labels.end(), id);
    if (count == 0) throw Error(cat(what, " would leave `", name, "` empty; the cut must separate the component into two parts"));
    const size_t p = pieces(id);
    if (p != 1)
      throw Error(cat(what, " would make `", name, "` ", p,
                      " separate pieces instead of one; place the cut so that each side is a single piece"));
  }
  if (junctions() > before.junction_vertices().size())
    throw Error(cat(what, " would create vertices shared by three components, where connections could not be closed "
                          "loops; keep the cut away from the component's other boundaries"));
}
}  // namespace

std::vector<std::vector<FaceHandle>> Decomposition::plane_crossings(ComponentId c, const Plane& plane) const {
  std::vector<std::vector<FaceHandle>> strips;
  if (!find(c) || !(plane.normal.norm() > 0)) return strips;
  const Eigen::Vector3d n = plane.normal.normalized();
  auto side = [&](VertexHandle v) { return n.dot(to_eigen(mesh_->point(v)) - plane.point) >= 0; };
  std::vector<char> crossed(labels_.size(), 0);
  for (size_t f = 0; f < labels_.size(); ++f) {
    if (labels_[f] != c) continue;
    int above = 0;
    for (auto v : mesh_->fv_range(mesh_->face_handle(static_cast<int>(f)))) above += side(v);
    crossed[f] = above == 1 || above == 2;
  }
  std::vector<char> seen(labels_.size(), 0);
  for (size_t f = 0; f < labels_.size(); ++f) {
    if (!crossed[f] || seen[f]) continue;
    std::vector<FaceHandle> strip, stack{mesh_->face_handle(static_cast<int>(f))};
    seen[f] = 1;
    while (!stack.empty()) {
      const FaceHandle x = stack.back();
      stack.pop_back();
      strip.push_back(x);
      for (auto g : mesh_->ff_range(x))
        if (crossed[g.idx()] && !seen[g.idx()]) {
          seen[g.idx()] = 1;
          stack.push_back(g);
        }
    }
    strips.push_back(std::move(strip));
  }
  return strips;
}

EditReport Decomposition::cut_by_plane(ComponentId c, const Plane& plane, const std::optional<Eigen::Vector3d>& seed,
                                       const std::string& above_name, const std::string& below_name) {
  const Component* comp = find(c);
  if (!comp) throw Error(cat("cannot cut: there is no component with id ", c));
  const std::string old_name = comp->name;
  if (!(plane.normal.norm() > 0) || !plane.normal.allFinite() || !plane.point.allFinite() || (seed && !seed->allFinite()))
    throw Error("cannot cut: the cutting plane needs a finite point and a non-zero normal");
  if (above_name == below_name) throw Error(cat("cannot cut: both parts would be called `", above_name, "`"));
  validate_new_name(above_name, c);
  validate_new_name(below_name, c);
  const Eigen::Vector3d n = plane.normal.normalized();
  auto side = [&](VertexHandle v) { return n.dot(to_eigen(mesh_->point(v)) - plane.point) >= 0; };

  // Classify the component's faces: crossed, above or below.
  enum Class : char { kOther, kAbove, kBelow, kCrossed };
  std::vector<char> cls(labels_.size(), kOther);
  FaceHandle start;
  double best = std::numeric_limits<double>::infinity();
  for (size_t f = 0; f < labels_.size(); ++f) {
    if (labels_[f] != c) continue;
    auto fh = mesh_->face_handle(static_cast<int>(f));
    int above = 0;
    for (auto v : mesh_->fv_range(fh)) above += side(v);
    cls[f] = above == 3 ? kAbove : above == 0 ? kBelow : kCrossed;
    if (cls[f] == kCrossed) {
      const double d = seed ? (face_centroid(*mesh_, fh) - *seed).squaredNorm() : static_cast<double>(f);
      if (d < best) {
        best = d;
        start = fh;
      }
    }
  }
  if (!start.is_valid()) throw Error(cat("cannot cut `", old_name, "`: the plane does not cross it"));

  // Steps 3-6: the strip of crossed triangles connected to the start, and their neighbours above.
  std::vector<char> marked(labels_.size(), 0);
  std::vector<FaceHandle> stack{start}, above_list;
  marked[start.idx()] = 1;
  if (!seed) {  // every crossing at once
    for (size_t f = 0; f < labels_.size(); ++f)
      if (cls[f] == kCrossed && !marked[f]) {
        marked[f] = 1;
        stack.push_back(mesh_->face_handle(static_cast<int>(f)));
      }
  }
  while (!stack.empty()) {
    auto f = stack.back();
    stack.pop_back();
    for (auto g : mesh_->ff_range(f)) {
      if (cls[g.idx()] == kCrossed && !marked[g.idx()]) {
        marked[g.idx()] = 1;
        stack.push_back(g);
      } else if (cls[g.idx()] == kAbove) {
        above_list.push_back(g);
      }
    }
  }
  // Step 7: flood from the triangles above over unmarked triangles of the component.
  std::vector<char> c1 = marked;
  stack = above_list;
  for (auto f : above_list) c1[f.idx()] = 1;
  while (!stack.empty()) {
    auto f = stack.back();
    stack.pop_back();
    for (auto g : mesh_->ff_range(f)) {
      if (labels_[g.idx()] == c && !c1[g.idx()] && !marked[g.idx()]) {
        c1[g.idx()] = 1;
        stack.push_back(g);
      }
    }
  }
  // Step 8.
  auto components = components_;
  std::erase_if(components, [&](const Component& x) { return x.id == c; });
  const ComponentId id1 = next_id_, id2 = next_id_ + 1;
  components.push_back({id1, above_name});
  components.push_back({id2, below_name});
  std::vector<ComponentId> labels = labels_;
  for (size_t f = 0; f < labels.size(); ++f)
    if (labels[f] == c) labels[f] = c1[f] ? id1 : id2;
  const std::string what = cat("cutting `", old_name, "`");
  require_valid_parts(
      *this, labels, {{id1, above_name}, {id2, below_name}}, what, [&](ComponentId id) { return pieces_of(id, labels).size(); },
      [&] {
        Decomposition probe = *this;
        probe.labels_ = labels;
        return probe.junction_vertices().size();
      });
  next_id_ += 2;
  EditReport report;
  report.description = cat("Cut `", old_name, "` into `", above_name, "` and `", below_name, "`");
  report.removed = {c};
  report.added = {id1, id2};
  commit(std::move(labels), std::move(components), report);
  return report;
}

std::vector<VertexHandle> Decomposition::loop_through(ComponentId c, const std::vector<VertexHandle>& picks,
                                                      bool closed) const {
  const std::string& name = find(c)->name;
  for (auto v : picks) {
    if (!v.is_valid() || v.idx() >= static_cast<int>(mesh_->n_vertices()))
      throw Error(cat("a picked vertex does not exist on this mesh"));
    if (!touches(c, v))
      throw Error(cat("vertex ", file_index(*mesh_, v) + 1, " is not on component `", name, "`; pick vertices of `", name, "`"));
  }
  // Paths use only edges inside the component (both faces in it).
  auto inside = [&](EdgeHandle e) {
    auto h = mesh_->halfedge_handle(e, 0);
    FaceHandle f = mesh_->face_handle(h), g = mesh_->opposite_face_handle(h);
    return f.is_valid() && g.is_valid() && labels_[f.idx()] == c && labels_[g.idx()] == c;
  };
  const auto cost = edge_length_cost(*mesh_);
  std::vector<VertexHandle> path;
  const size_t legs = closed ? picks.size() : picks.size() - 1;
  for (size_t i = 0; i < legs; ++i) {
    const auto from = picks[i], to = picks[(i + 1) % picks.size()];
    if (from == to) continue;
    auto leg = shortest_path(*mesh_, from, to, cost, inside);
    if (leg.empty())
      throw Error(cat("vertices ", file_index(*mesh_, from) + 1, " and ", file_index(*mesh_, to) + 1,
                      " cannot be joined by a path inside `", name, "`"));
    if (!path.empty()) leg.erase(leg.begin());
    path.insert(path.end(), leg.begin(), leg.end());
  }
  if (closed && path.size() > 1 && path.back() == path.front()) path.pop_back();
  std::set<int> seen;
  for (auto v : path)
    if (!seen.insert(v.idx()).second)
      throw Error(cat("the path through the picked vertices crosses itself at vertex ", file_index(*mesh_, v) + 1,
                      "; pick the vertices in order around the region"));
  return path;
}

EditReport Decomposition::assign_by_loop(ComponentId c, const std::vector<VertexHandle>& picks,
                                         const std::string& inside_name, const std::string& outside_name) {
  const Component* comp = find(c);
  if (!comp) throw Error(cat("cannot assign: there is no component with id ", c));
  const std::string old_name = comp->name;
  if (picks.size() < 3) throw Error("assigning a component needs at least three picked vertices around the region");
  if (inside_name == outside_name) throw Error(cat("both parts would be called `", inside_name, "`"));
  validate_new_name(inside_name, c);
  validate_new_name(outside_name, c);
  // Algorithm A.2, step 1: the boundary B.
  const auto loop = loop_through(c, picks, true);
  if (loop.size() < 3) throw Error("the picked vertices do not enclose a region; pick at least three distinct vertices");
  std::vector<char> blocked(mesh_->n_edges(), 0);
  std::vector<FaceHandle> left, right;
  for (size_t i = 0; i < loop.size(); ++i) {
    auto h = mesh_->find_halfedge(loop[i], loop[(i + 1) % loop.size()]);
    MM_ASSERT(h.is_valid(), "loop vertices not adjacent");
    blocked[mesh_->edge_handle(h).idx()] = 1;
    left.push_back(mesh_->face_handle(h));  // step 3: the face in which v0 precedes v1
    right.push_back(mesh_->opposite_face_handle(h));
  }
  // Steps 4-5: collect triangles from the left side without crossing B.
  const auto in = flood(c, left, blocked);
  for (auto f : right)
    if (in[f.idx()])
      throw Error(cat("the loop does not divide `", old_name, "` into two regions (it may go around a handle); draw a loop "
                      "that encloses a patch of the surface"));
  auto components = components_;
  std::erase_if(components, [&](const Component& x) { return x.id == c; });
  const ComponentId id1 = next_id_, id2 = next_id_ + 1;
  components.push_back({id1, inside_name});
  components.push_back({id2, outside_name});
  std::vector<ComponentId> labels = labels_;
  for (size_t f = 0; f < labels.size(); ++f)
    if (labels[f] == c) labels[f] = in[f] ? id1 : id2;  // step 6
  require_valid_parts(
      *this, labels, {{id1, inside_name}, {id2, outside_name}}, cat("assigning a component in `", old_name, "`"),
      [&](ComponentId id) { return pieces_of(id, labels).size(); },
      [&] {
        Decomposition probe = *this;
        probe.labels_ = labels;
        return probe.junction_vertices().size();
      });
  next_id_ += 2;
  EditReport report;
  report.description = cat("Assign `", inside_name, "` inside `", old_name, "`");
  report.removed = {c};
  report.added = {id1, id2};
  commit(std::move(labels), std::move(components), report);
  return report;
}

EditReport Decomposition::merge(ComponentId c1, ComponentId c2, const std::string& name) {
  const Component* a = find(c1);
  const Component* b = find(c2);
  if (!a || !b) throw Error("cannot merge: a component to merge does not exist");
  if (c1 == c2) throw Error(cat("cannot merge `", a->name, "` with itself"));
  if (!adjacent(c1, c2))
    throw Error(cat("cannot merge `", a->name, "` and `", b->name,
                    "`: they are not adjacent; only components that share a boundary can be merged"));
  const std::string name_a = a->name, name_b = b->name;
  if (auto problem = component_name_problem(name)) throw Error(*problem);
  if (const auto* other = find(name); other && other->id != c1 && other->id != c2)
    throw Error(cat("a component called `", name, "` already exists on this mesh; choose another name"));
  auto components = components_;
  std::erase_if(components, [&](const Component& x) { return x.id == c1 || x.id == c2; });
  const ComponentId id = next_id_++;
  components.push_back({id, name});
  std::vector<ComponentId> labels = labels_;
  for (auto& l : labels)
    if (l == c1 || l == c2) l = id;
  EditReport report;
  report.description = cat("Merge `", name_a, "` and `", name_b, "` into `", name, "`");
  report.removed = {c1, c2};
  report.added = {id};
  commit(std::move(labels), std::move(components), report);
  return report;
}

EditReport Decomposition::pass_triangles(ComponentId c, const std::vector<VertexHandle>& picks) {
  const Component* comp = find(c);
  if (!comp) throw Error(cat("cannot pass triangles: there is no component with id ", c));
  const std::string name = comp->name;
  if (picks.size() < 2) throw Error("passing triangles needs at least two picked vertices, the first and last on a boundary");
  for (auto v : picks)
    if (!v.is_valid() || v.idx() >= static_cast<int>(mesh_->n_vertices()) || !touches(c, v))
      throw Error(cat("vertex ", v.is_valid() ? file_index(*mesh_, v) + 1 : 0, " is not on component `", name, "`; pick vertices of `",
                      name, "`"));
  // The first and the last pick must lie on the same boundary loop of c.
  const auto loops = boundary_loops(c);
  auto loop_of = [&](VertexHandle v) {
    for (size_t i = 0; i < loops.size(); ++i)
      for (auto h : loops[i].halfedges)
        if (mesh_->from_vertex_handle(h) == v) return static_cast<int>(i);
    return -1;
  };
  const int first_loop = loop_of(picks.front()), last_loop = loop_of(picks.back());
  if (first_loop < 0 || last_loop < 0 || first_loop != last_loop)
    throw Error(cat("the first and the last picked vertex must both lie on the same boundary of `", name, "`"));
  const auto path = loop_through(c, picks, false);
  std::vector<char> blocked(mesh_->n_edges(), 0);
  std::vector<FaceHandle> left;
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    auto h = mesh_->find_halfedge(path[i], path[i + 1]);
    blocked[mesh_->edge_handle(h).idx()] = 1;
    left.push_back(mesh_->face_handle(h));
  }
  if (left.empty()) throw Error("the picked vertices do not mark any triangles to pass");
  const auto region = flood(c, left, blocked);
  const auto moved = std::count(region.begin(), region.end(), 1);
  if (moved == static_cast<long>(faces_of(c).size()))
    throw Error(cat("the path does not cut off part of `", name, "`; start and end it on the boundary with the component "
                    "that should receive the triangles"));
  // The receiving component: across the boundary edges of the region that are not on the path.
  std::set<ComponentId> receivers;
  for (size_t f = 0; f < region.size(); ++f) {
    if (!region[f]) continue;
    for (auto h : mesh_->fh_range(mesh_->face_handle(static_cast<int>(f)))) {
      if (blocked[h.edge().idx()]) continue;
      auto g = h.opp().face();
      if (!g.is_valid()) {
        receivers.insert(-1);
      } else if (labels_[g.idx()] != c) {
        receivers.insert(labels_[g.idx()]);
      }
    }
  }
  if (receivers.size() != 1 || *receivers.begin() < 0)
    throw Error(cat("the triangles on the left of the path border ", receivers.size(),
                    " other components or a hole; the region must touch exactly one adjacent component"));
  const ComponentId to = *receivers.begin();
  std::vector<ComponentId> labels = labels_;
  for (size_t f = 0; f < labels.size(); ++f)
    if (region[f]) labels[f] = to;
  // The connectivity graph must not change (Appendix: passing triangles keeps it).
  Decomposition probe = *this;
  probe.labels_ = labels;
  probe.rebuild_derived();
  auto signature = [](const Decomposition& d) {
    std::vector<std::pair<ComponentId, ComponentId>> out;
    for (const auto& x : d.connections_) out.push_back({x.a, x.b});
    return out;
  };
  if (signature(probe) != signature(*this) || probe.pieces_of(c, labels).size() != 1 ||
      probe.pieces_of(to, labels).size() != 1 || probe.junction_vertices().size() > junction_vertices().size())
    throw Error(cat("passing these triangles from `", name, "` to `", find(to)->name,
                    "` would change how the components connect; choose a path closer to their common boundary"));
  EditReport report;
  report.description = cat("Pass ", moved, " triangles from `", name, "` to `", find(to)->name, "`");
  commit(std::move(labels), components_, report);
  return report;
}

EditReport Decomposition::split_connected(ComponentId c) {
  const Component* comp = find(c);
  if (!comp) throw Error(cat("cannot split: there is no component with id ", c));
  const std::string name = comp->name;
  auto pieces = pieces_of(c, labels_);
  if (pieces.size() < 2) throw Error(cat("`", name, "` is already a single connected piece"));
  if (static_cast<std::int64_t>(components_.size() - 1 + pieces.size()) > limits::kMaxComponents)
    throw Error(cat("splitting `", name, "` would make ", pieces.size(), " components; Metamorph handles up to ",
                    limits::kMaxComponents, " components per mesh (see docs/limits.md). Merge the pieces first"));
  std::stable_sort(pieces.begin(), pieces.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  auto components = components_;
  std::erase_if(components, [&](const Component& x) { return x.id == c; });
  std::vector<ComponentId> labels = labels_;
  EditReport report;
  report.removed = {c};
  Decomposition names_probe = *this;  // for unique names including the ones assigned here
  names_probe.components_ = components;
  for (size_t i = 0; i < pieces.size(); ++i) {
    const std::string part_name = i == 0 ? name : names_probe.unique_name(cat(name, "-", i + 1));
    const ComponentId id = next_id_ + static_cast<int>(i);
    names_probe.components_.push_back({id, part_name});
    components.push_back({id, part_name});
    for (auto f : pieces[i]) labels[f.idx()] = id;
    report.added.push_back(id);
  }
  next_id_ += static_cast<int>(pieces.size());
  report.description = cat("Split `", name, "` into ", pieces.size(), " connected parts");
  commit(std::move(labels), std::move(components), report);
  return report;
}

EditReport Decomposition::rename(ComponentId c, const std::string& name) {
  const Component* comp = find(c);
  if (!comp) throw Error(cat("cannot rename: there is no component with id ", c));
  validate_new_name(name, c);
  EditReport report;
  report.description = cat("Rename `", comp->name, "` to `", name, "`");
  for (auto& x : components_)
    if (x.id == c) x.name = name;
  return report;
}

}  // namespace mm
