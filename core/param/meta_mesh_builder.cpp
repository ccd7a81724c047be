#include "core/param/meta_mesh_builder.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <functional>
#include <limits>
#include <mutex>
#include <set>
#include <thread>

#include "core/base/error.h"
#include "core/param/overlay.h"

namespace mm {

namespace {

Eigen::Vector3d along(const TriMesh& m, const std::vector<VertexHandle>& path, const std::vector<double>& t, double u) {
  size_t k = 0;
  while (k + 2 < t.size() && t[k + 1] < u) ++k;
  const double w = t[k + 1] > t[k] ? std::clamp((u - t[k]) / (t[k + 1] - t[k]), 0.0, 1.0) : 0.0;
  return to_eigen(m.point(path[k])) * (1 - w) + to_eigen(m.point(path[k + 1])) * w;
}

// What one patch pair contributes before assembly (4.2.5): its boundary, both maps, their overlay.
struct PatchWork {
  PatchBoundary boundary;
  PatchMap smap, tmap;
  Overlay overlay;  // empty in kResample mode or when a map folds
};

// Computes PatchWork for patches 0 .. n-1 on the calling thread and one worker, while the caller
// takes them in order. The worker stays at most kAhead patches ahead of the caller, so only a few
// patches' maps and overlays are held at once. An exception of a patch is rethrown by take() of that
// patch, as computing patch by patch would have thrown it.
class PatchPipeline {
 public:
  static constexpr int kAhead = 2;

  PatchPipeline(int n, std::function<PatchWork(int)> compute)
      : compute_(std::move(compute)), slots_(static_cast<size_t>(n)), ready_(static_cast<size_t>(n), 0), errors_(n) {
    if (n > 1) worker_ = std::thread([this] { work(); });
  }
  ~PatchPipeline() {
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    if (worker_.joinable()) worker_.join();
  }
  PatchPipeline(const PatchPipeline&) = delete;
  PatchPipeline& operator=(const PatchPipeline&) = delete;

  PatchWork take(int p) {
    std::unique_lock lock(mutex_);
    if (next_ <= p) {
      // Not started yet: compute it here (the worker takes the ones after it).
      next_ = p + 1;
      lock.unlock();
      run(p);
      lock.lock();
    }
    changed_.wait(lock, [&] { return ready_[p] != 0; });
    taken_ = p + 1;
    lock.unlock();
    changed_.notify_all();
    if (errors_[p]) std::rethrow_exception(errors_[p]);
    return std::move(slots_[p]);
  }

 private:
  void run(int p) {
    try {
      slots_[p] = compute_(p);
    } catch (...) {
      errors_[p] = std::current_exception();
    }
    {
      std::lock_guard lock(mutex_);
      ready_[p] = 1;
    }
    changed_.notify_all();
  }
  void work() {
    for (;;) {
      int p;
      {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return stop_ || next_ >= static_cast<int>(slots_.size()) || next_ - taken_ < kAhead; });
        if (stop_ || next_ >= static_cast<int>(slots_.size())) return;
        p = next_++;
      }
      run(p);
    }
  }

  std::function<PatchWork(int)> compute_;
  std::vector<PatchWork> slots_;
  std::vector<char> ready_;
  std::vector<std::exception_ptr> errors_;
  std::mutex mutex_;
  std::condition_variable changed_;
  int next_ = 0;   // the first patch nobody has started
  int taken_ = 0;  // patches the caller has taken
  bool stop_ = false;
  std::thread worker_;
};

// The merged parameters of a side walked backwards; the indices refer to the reversed paths, of
// `source_size` and `target_size` vertices.
MergedSide reversed(const MergedSide& m, int source_size, int target_size) {
  MergedSide r;
  const size_t n = m.params.size();
  for (size_t i = 0; i < n; ++i) {
    const size_t j = n - 1 - i;
    r.params.push_back(i == 0 ? 0.0 : i == n - 1 ? 1.0 : 1.0 - m.params[j]);
    r.source_index.push_back(m.source_index[j] >= 0 ? source_size - 1 - m.source_index[j] : -1);
    r.target_index.push_back(m.target_index[j] >= 0 ? target_size - 1 - m.target_index[j] : -1);
  }
  return r;
}

}  // namespace

int MetaMeshBuilder::vertex(const Key& key, const Eigen::Vector3d& source, const Eigen::Vector3d& target,
                            MetaVertexOrigin origin, int source_vertex, int target_vertex, bool on_feature) {
  auto [it, inserted] = index_.emplace(key, static_cast<int>(source_position_.size()));
  if (inserted) new_vertex(source, target, origin, source_vertex, target_vertex, on_feature);
  return it->second;
}

int MetaMeshBuilder::new_vertex(const Eigen::Vector3d& source, const Eigen::Vector3d& target, MetaVertexOrigin origin,
                                int source_vertex, int target_vertex, bool on_feature) {
  source_position_.push_back(source);
  target_position_.push_back(target);
  origin_.push_back(origin);
  source_vertex_.push_back(source_vertex);
  target_vertex_.push_back(target_vertex);
  on_feature_.push_back(on_feature);
  return static_cast<int>(source_position_.size()) - 1;
}

void MetaMeshBuilder::add_pair(int node, const CompatibleLayouts& l, const std::string& name) {
  const SideLayout* L[2] = {&l.source, &l.target};
  const size_t n_sides = l.source.sides.size();
  std::vector<MergedSide> merged(n_sides);
  // Per side: the key prefix of its points, and whether the side runs against its canonical direction.
  std::vector<Key> side_key(n_sides);
  std::vector<char> boundary_arc(n_sides, 0);
  std::vector<char> against(n_sides, 0);

  auto parent_id = [&](int k, VertexHandle v) {
    const auto p = L[k]->region.parent_vertex(v);
    return p.is_valid() ? p.idx() : -1;
  };

  // Corners.
  for (size_t n = 0; n < l.source.nodes.size(); ++n) {
    const auto sv = l.source.nodes[n], tv = l.target.nodes[n];
    const int so = parent_id(0, sv), to = parent_id(1, tv);
    const int id = vertex({0, so, to, 0, 0}, to_eigen(L[0]->region.mesh().point(sv)), to_eigen(L[1]->region.mesh().point(tv)),
                          MetaVertexOrigin::kBothVertices, so, to, true);
    if (so >= 0) boundary_vertex_[0][so] = id;
    if (to >= 0) boundary_vertex_[1][to] = id;
  }

  // Side points, merged in each side's canonical direction.
  for (size_t s = 0; s < n_sides; ++s) {
    const auto& sp = l.source.sides[s].path;
    const auto& tp = l.target.sides[s].path;
    const auto& sm = L[0]->region.mesh();
    const auto& tm = L[1]->region.mesh();
    const auto he = sm.find_halfedge(sp[0], sp[1]);
    boundary_arc[s] = l.source.sides[s].kind == SideKind::kLoopArc && sm.is_boundary(sm.edge_handle(he));
    if (boundary_arc[s]) {
      std::vector<int> so;
      for (auto v : sp) so.push_back(parent_id(0, v));
      const auto forward = std::make_tuple(so[0], so[1], so.back());
      const auto backward = std::make_tuple(so.back(), so[so.size() - 2], so[0]);
      against[s] = backward < forward;
      std::vector<VertexHandle> cs = sp, ct = tp;
      if (against[s]) std::reverse(cs.begin(), cs.end()), std::reverse(ct.begin(), ct.end());
      const auto c = against[s] ? backward : forward;
      side_key[s] = {1, std::get<0>(c), std::get<1>(c), std::get<2>(c), 0};
      merged[s] = merge_parameters(arc_parameters(sm, cs), arc_parameters(tm, ct));
      // Record the boundary vertices and the points inserted inside each boundary edge, in the
      // canonical direction (for null components beside this boundary).
      const auto& mc = merged[s];
      const auto ts = arc_parameters(sm, cs), tt = arc_parameters(tm, ct);
      for (int k = 0; k < 2; ++k) {
        const auto& path = k == 0 ? cs : ct;
        const auto& idx = k == 0 ? mc.source_index : mc.target_index;
        int last = -1;  // merged index of the last vertex of this mesh
        std::vector<int> between;
        for (size_t q = 0; q < mc.params.size(); ++q) {
          const bool corner = q == 0 || q + 1 == mc.params.size();
          int id;
          if (corner) {
            const int n = q == 0 ? (against[s] ? l.source.sides[s].to : l.source.sides[s].from)
                                 : (against[s] ? l.source.sides[s].from : l.source.sides[s].to);
            id = index_.at({0, parent_id(0, l.source.nodes[n]), parent_id(1, l.target.nodes[n]), 0, 0});
          } else if (mode_ == MetaMeshMode::kResample && mc.source_index[q] < 0) {
            continue;  // a target-only point: not part of the source connectivity
          } else {
            const int si = mc.source_index[q], ti = mc.target_index[q];
            const Eigen::Vector3d spos = si >= 0 ? to_eigen(sm.point(cs[si])) : along(sm, cs, ts, mc.params[q]);
            const Eigen::Vector3d tpos = ti >= 0 ? to_eigen(tm.point(ct[ti])) : along(tm, ct, tt, mc.params[q]);
            const auto origin = si >= 0 && ti >= 0 ? MetaVertexOrigin::kBothVertices
                                : si >= 0          ? MetaVertexOrigin::kSourceVertex
                                                   : MetaVertexOrigin::kTargetVertex;
            Key key = side_key[s];
            std::get<4>(key) = static_cast<int>(q);
            id = vertex(key, spos, tpos, origin, si >= 0 ? parent_id(0, cs[si]) : -1, ti >= 0 ? parent_id(1, ct[ti]) : -1, true);
          }
          if (idx[q] >= 0) {
            const int orig = parent_id(k, path[idx[q]]);
            boundary_vertex_[k][orig] = id;
            if (last >= 0) {
              const int a = parent_id(k, path[idx[last]]);
              boundary_edge_[k][{a, orig}] = between;
              std::vector<int> rev(between.rbegin(), between.rend());
              boundary_edge_[k][{orig, a}] = rev;
            }
            last = static_cast<int>(q);
            between.clear();
          } else {
            between.push_back(id);
          }
        }
      }
      if (against[s]) merged[s] = reversed(merged[s], static_cast<int>(sp.size()), static_cast<int>(tp.size()));
    } else {
      side_key[s] = {2, node, static_cast<int>(s), 0, 0};
      merged[s] = merge_parameters(arc_parameters(sm, sp), arc_parameters(tm, tp));
      const auto ts = arc_parameters(sm, sp), tt = arc_parameters(tm, tp);
      const auto& m = merged[s];
      for (size_t q = 1; q + 1 < m.params.size(); ++q) {
        const int si = m.source_index[q], ti = m.target_index[q];
        if (mode_ == MetaMeshMode::kResample && si < 0) continue;
        const Eigen::Vector3d spos = si >= 0 ? to_eigen(sm.point(sp[si])) : along(sm, sp, ts, m.params[q]);
        const Eigen::Vector3d tpos = ti >= 0 ? to_eigen(tm.point(tp[ti])) : along(tm, tp, tt, m.params[q]);
        const auto origin = si >= 0 && ti >= 0 ? MetaVertexOrigin::kBothVertices
                            : si >= 0          ? MetaVertexOrigin::kSourceVertex
                                               : MetaVertexOrigin::kTargetVertex;
        Key key = side_key[s];
        std::get<3>(key) = static_cast<int>(q);
        vertex(key, spos, tpos, origin, si >= 0 ? parent_id(0, sp[si]) : -1, ti >= 0 ? parent_id(1, tp[ti]) : -1, true);
      }
    }
  }

  // The key of a patch boundary point.
  auto boundary_key = [&](const PatchBoundary::Point& bp) -> Key {
    if (bp.corner >= 0) return {0, parent_id(0, l.source.nodes[bp.corner]), parent_id(1, l.target.nodes[bp.corner]), 0, 0};
    const int s = dart_side(bp.dart);
    Key key = side_key[s];
    if (boundary_arc[s]) {
      const int n = static_cast<int>(merged[s].params.size());
      std::get<4>(key) = against[s] ? n - 1 - bp.merged : bp.merged;
    } else {
      std::get<3>(key) = bp.merged;
    }
    return key;
  };

  // Each patch's maps and overlay depend on the layouts alone; they are computed on two threads
  // (PatchPipeline) and assembled here in patch order, so the meta-mesh is the one computed patch
  // by patch (issue 19).
  const MetaMeshMode mode = mode_;
  const bool low_distortion = low_distortion_;
  PatchPipeline pipeline(static_cast<int>(l.source.patches.size()), [&](int p) {
    PatchWork w;
    w.boundary = patch_boundary(l.source.patches[p], merged);
    w.smap = map_patch(l.source, p, w.boundary, merged, 0);
    w.tmap = map_patch(l.target, p, w.boundary, merged, 1, &w.smap, low_distortion);
    // Low-distortion maps: the target map was optimised against the source map; now the source map
    // against the optimised target map. A protrusion of the source without a counterpart (the
    // cow's horns and udder on the shared four-legged pairs) is squeezed by the source map into a
    // spot of the disk smaller than any target triangle, which the target's optimisation cannot
    // see; optimising the source side spreads it. 381/382 went from 4.34 to 2.01, 381/383 from
    // 5.16 to 2.28 (a third pass, the target again, made 381/383 worse: 3.32).
    if (low_distortion) w.smap = map_patch(l.source, p, w.boundary, merged, 0, &w.tmap, true);
    if (mode == MetaMeshMode::kOverlay && !w.smap.flipped && !w.tmap.flipped) w.overlay = overlay_maps(w.smap.map, w.tmap.map);
    return w;
  });
  for (size_t p = 0; p < l.source.patches.size(); ++p) {
    PatchWork work = pipeline.take(static_cast<int>(p));
    const auto& boundary = work.boundary;
    const auto& smap = work.smap;
    const auto& tmap = work.tmap;
    ++stats_.patches;
    stats_.uniform_fallbacks += !smap.mean_value + !tmap.mean_value;
    stats_.flipped_triangles += smap.flipped + tmap.flipped;
    if (smap.flipped || tmap.flipped)
      throw Error(cat(name, ": patch ", p, " folds over in its map (", smap.flipped, " source and ", tmap.flipped,
                      " target triangles flipped); add a feature pair near it or refine the mesh"));
    if (mode_ == MetaMeshMode::kResample) {
      // Each source vertex of the patch, located in the target map; the source triangles as they are.
      const PointLocator locate(tmap.map);
      std::map<int, int> meta_of;  // region vertex -> meta vertex
      for (size_t i = 0; i < smap.map.points.size(); ++i) {
        const int rv = smap.region_vertex[i];
        if (rv < 0) continue;
        if (smap.boundary_point[i] >= 0) {
          meta_of[rv] = index_.at(boundary_key(boundary.points[smap.boundary_point[i]]));
          continue;
        }
        const auto loc = locate.locate(smap.map.points[i]);
        MM_ASSERT(loc.vertices[0] >= 0, "a source vertex lies outside the target map");
        Eigen::Vector3d tpos = Eigen::Vector3d::Zero();
        for (int k = 0; k < 3; ++k)
          if (loc.vertices[k] >= 0) tpos += loc.weights[k] * tmap.position[loc.vertices[k]];
        const int so = parent_id(0, l.source.region.mesh().vertex_handle(rv));
        meta_of[rv] = new_vertex(smap.position[i], tpos, so >= 0 ? MetaVertexOrigin::kSourceVertex : MetaVertexOrigin::kRefinement,
                                 so, -1, false);
      }
      const auto& rm = l.source.region.mesh();
      for (size_t f = 0; f < l.source.face_patch.size(); ++f) {
        if (l.source.face_patch[f] != static_cast<int>(p)) continue;
        std::array<int, 3> t;
        int k = 0;
        for (auto v : rm.fv_range(rm.face_handle(static_cast<int>(f)))) t[k++] = meta_of.at(v.idx());
        faces_.push_back(t);
        face_component_.push_back(node);
      }
      continue;
    }
    const auto& ov = work.overlay;
    std::vector<int> ids(ov.vertices.size());
    // Each overlay vertex's point of the common domain, for the charts.
    std::vector<Eigen::Vector2d> uv;
    if (charts_) {
      uv.resize(ov.vertices.size(), Eigen::Vector2d::Zero());
      for (size_t i = 0; i < ov.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) {
          const int mv = ov.vertices[i].on_source.vertices[k];
          if (mv < 0) continue;
          const auto& q = smap.map.points[mv];
          uv[i] += ov.vertices[i].on_source.weights[k] * Eigen::Vector2d(exact::unsnap(q.x), exact::unsnap(q.y));
        }
    }
    for (size_t i = 0; i < ov.vertices.size(); ++i) {
      const auto& v = ov.vertices[i];
      const bool on_source_vertex = v.on_source.vertices[1] < 0;
      const int bp = on_source_vertex ? smap.boundary_point[v.on_source.vertices[0]] : -1;
      if (bp >= 0) {
        ids[i] = index_.at(boundary_key(boundary.points[bp]));
        continue;
      }
      Eigen::Vector3d spos = Eigen::Vector3d::Zero(), tpos = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) {
        if (v.on_source.vertices[k] >= 0) spos += v.on_source.weights[k] * smap.position[v.on_source.vertices[k]];
        if (v.on_target.vertices[k] >= 0) tpos += v.on_target.weights[k] * tmap.position[v.on_target.vertices[k]];
      }
      MetaVertexOrigin origin = MetaVertexOrigin::kIntersection;
      int so = -1, to = -1;
      if (v.kind == OverlayVertex::Kind::kSource || v.kind == OverlayVertex::Kind::kBoth) {
        const int rv = smap.region_vertex[v.on_source.vertices[0]];
        so = rv >= 0 ? parent_id(0, l.source.region.mesh().vertex_handle(rv)) : -1;
        origin = so >= 0 ? MetaVertexOrigin::kSourceVertex : MetaVertexOrigin::kRefinement;
      }
      if (v.kind == OverlayVertex::Kind::kTarget || v.kind == OverlayVertex::Kind::kBoth) {
        const int rv = tmap.region_vertex[v.on_target.vertices[0]];
        to = rv >= 0 ? parent_id(1, l.target.region.mesh().vertex_handle(rv)) : -1;
        origin = v.kind == OverlayVertex::Kind::kBoth ? MetaVertexOrigin::kBothVertices
                 : to >= 0                             ? MetaVertexOrigin::kTargetVertex
                                                       : MetaVertexOrigin::kRefinement;
      }
      ids[i] = new_vertex(spos, tpos, origin, so, to, false);
    }
    for (const auto& t : ov.triangles) {
      faces_.push_back({ids[t[0]], ids[t[1]], ids[t[2]]});
      face_component_.push_back(node);
    }
    if (charts_) {
      const int chart = static_cast<int>(charts_->charts.size());
      for (const auto& t : ov.triangles) {
        charts_->face_chart.push_back(chart);
        std::array<MetaCharts::Corner, 3> c;
        for (int k = 0; k < 3; ++k) c[k] = {ids[t[k]], uv[t[k]]};
        charts_->face_corners.push_back(c);
      }
      MetaChart mc;
      mc.map = {std::move(work.smap.map), std::move(work.tmap.map)};
      mc.position = {std::move(work.smap.position), std::move(work.tmap.position)};
      charts_->charts.push_back(std::move(mc));
    }
  }
}

void MetaMeshBuilder::add_null(int node, Side side, const std::vector<FaceHandle>& faces, const std::string& name) {
  const int k = side_index(side);
  if (mode_ == MetaMeshMode::kResample && side == Side::kTarget)
    throw Error(cat(name, ": a component that grows from nothing needs the full overlay; the resample preview keeps the source's "
                          "connectivity only. Use the overlay mode"));
  const TriMesh& m = k == 0 ? source_ : target_;
  std::set<int> in;
  for (auto f : faces) in.insert(f.idx());
  auto boundary_edge = [&](OpenMesh::SmartHalfedgeHandle h) {
    auto g = h.opp().face();
    return !g.is_valid() || !in.count(g.idx());
  };
  // Boundary vertices are the neighbouring pairs' meta-vertices.
  std::map<int, int> meta;
  std::vector<int> boundary_meta;
  for (auto f : faces)
    for (auto h : m.fh_range(f)) {
      if (!boundary_edge(h)) continue;
      const int v = h.from().idx();
      auto it = boundary_vertex_[k].find(v);
      if (it == boundary_vertex_[k].end())
        throw Error(cat(name, ": a boundary of this component without counterpart is not paired on the other mesh; pair it with "
                          "a feature there, or leave it unpaired so that the component merges into its neighbour"));
      meta[v] = it->second;
      boundary_meta.push_back(it->second);
    }
  std::sort(boundary_meta.begin(), boundary_meta.end());
  boundary_meta.erase(std::unique(boundary_meta.begin(), boundary_meta.end()), boundary_meta.end());
  auto own = [&](int id) -> const Eigen::Vector3d& { return k == 0 ? source_position_[id] : target_position_[id]; };
  auto other = [&](int id) -> const Eigen::Vector3d& { return k == 0 ? target_position_[id] : source_position_[id]; };
  // Thesis 4.2.6: every other vertex moves to the counterpart of the nearest boundary vertex.
  auto nearest_other = [&](const Eigen::Vector3d& p) {
    double best = std::numeric_limits<double>::infinity();
    Eigen::Vector3d out = Eigen::Vector3d::Zero();
    for (int b : boundary_meta) {
      const double d = (own(b) - p).squaredNorm();
      if (d < best) best = d, out = other(b);
    }
    return out;
  };
  auto make = [&](const Key& key, const Eigen::Vector3d& p, int original) {
    const Eigen::Vector3d q = nearest_other(p);
    return k == 0 ? vertex(key, p, q, MetaVertexOrigin::kSourceVertex, original, -1, false)
                  : vertex(key, q, p, MetaVertexOrigin::kTargetVertex, -1, original, false);
  };
  for (auto f : faces)
    for (auto v : m.fv_range(f))
      if (!meta.count(v.idx())) meta[v.idx()] = make({4, k, v.idx(), 0, 0}, to_eigen(m.point(v)), v.idx());
  // Fig 4.21: split boundary triangles at the inserted points.
  for (auto f : faces) {
    std::vector<int> polygon;
    int edges_with_points = 0, split_edge = -1, e = 0;
    std::array<int, 3> corner;
    for (auto h : m.fh_range(f)) {
      const int a = h.from().idx(), b = h.to().idx();
      corner[e] = meta.at(a);
      polygon.push_back(meta.at(a));
      if (boundary_edge(h)) {
        auto it = boundary_edge_[k].find({a, b});
        if (it != boundary_edge_[k].end() && !it->second.empty()) {
          polygon.insert(polygon.end(), it->second.begin(), it->second.end());
          ++edges_with_points;
          split_edge = e;
        }
      }
      ++e;
    }
    if (edges_with_points == 0) {
      faces_.push_back(corner);
    } else if (edges_with_points == 1) {
      // Fan from the corner opposite the split edge.
      const int apex = corner[(split_edge + 2) % 3];
      const auto at = std::find(polygon.begin(), polygon.end(), apex);
      std::rotate(polygon.begin(), at, polygon.end());
      for (size_t i = 1; i + 1 < polygon.size(); ++i) faces_.push_back({polygon[0], polygon[i], polygon[i + 1]});
    } else {
      // Several split edges: fan from a new centre vertex.
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (auto v : m.fv_range(f)) c += to_eigen(m.point(v));
      const int centre = make({5, k, f.idx(), 0, 0}, c / 3.0, -1);
      origin_[centre] = MetaVertexOrigin::kRefinement;
      for (size_t i = 0; i < polygon.size(); ++i) faces_.push_back({centre, polygon[i], polygon[(i + 1) % polygon.size()]});
    }
    while (face_component_.size() < faces_.size()) face_component_.push_back(node);
    if (charts_)
      while (charts_->face_chart.size() < faces_.size()) {
        charts_->face_chart.push_back(-1);
        charts_->face_corners.push_back({});
      }
  }
}

MetaMesh MetaMeshBuilder::finish() {
  MetaMesh out;
  // A closed triangle mesh has 3/2 edges per face; reserving saves regrowing every property array.
  out.mesh.reserve(source_position_.size(), faces_.size() * 3 / 2 + 3, faces_.size());
  for (const auto& p : source_position_) out.mesh.add_vertex(to_om(p));
  out.face_component.reserve(faces_.size());
  int failed = 0;
  for (size_t f = 0; f < faces_.size(); ++f) {
    const auto& t = faces_[f];
    auto fh = out.mesh.add_face(out.mesh.vertex_handle(t[0]), out.mesh.vertex_handle(t[1]), out.mesh.vertex_handle(t[2]));
    if (!fh.is_valid()) {
      ++failed;
      continue;
    }
    out.face_component.push_back(face_component_[f]);
  }
  if (failed > 0)
    throw Error(cat("the meta-mesh does not glue into a manifold surface: ", failed, " of ", faces_.size(),
                    " triangles could not be added (an internal error of the overlay; please report it)"));
  out.source_position = std::move(source_position_);
  out.target_position = std::move(target_position_);
  out.origin = std::move(origin_);
  out.source_vertex = std::move(source_vertex_);
  out.target_vertex = std::move(target_vertex_);
  out.on_feature = std::move(on_feature_);
  out.charts = std::move(charts_);
  return out;
}

}  // namespace mm
