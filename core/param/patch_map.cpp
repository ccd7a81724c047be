#include "core/param/patch_map.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <cmath>
#include <map>
#include <unordered_map>

#include "core/base/error.h"
#include "core/param/distortion.h"

namespace mm {

std::vector<double> arc_parameters(const TriMesh& mesh, const std::vector<VertexHandle>& path) {
  std::vector<double> t(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) t[i] = t[i - 1] + (mesh.point(path[i]) - mesh.point(path[i - 1])).norm();
  const double total = t.empty() ? 0 : t.back();
  for (auto& x : t) x = total > 0 ? x / total : 0;
  if (!t.empty()) t.back() = 1.0;
  return t;
}

MergedSide merge_parameters(const std::vector<double>& s, const std::vector<double>& t, double tolerance) {
  MM_ASSERT(s.size() >= 2 && t.size() >= 2, "a side path has at least two vertices");
  MergedSide m;
  size_t i = 0, j = 0;
  while (i < s.size() || j < t.size()) {
    const double a = i < s.size() ? s[i] : 2.0, b = j < t.size() ? t[j] : 2.0;
    if (std::abs(a - b) <= tolerance || (i == s.size() - 1 && j == t.size() - 1)) {
      // Ends always merge: both paths end at the side's nodes.
      m.params.push_back(i == 0 || i == s.size() - 1 ? a : (a + b) / 2);
      m.source_index.push_back(static_cast<int>(i++));
      m.target_index.push_back(static_cast<int>(j++));
    } else if (a < b) {
      m.params.push_back(a);
      m.source_index.push_back(static_cast<int>(i++));
      m.target_index.push_back(-1);
    } else {
      m.params.push_back(b);
      m.source_index.push_back(-1);
      m.target_index.push_back(static_cast<int>(j++));
    }
  }
  MM_ASSERT(m.params.front() == 0.0 && m.params.back() == 1.0, "merged parameters do not span the side");
  return m;
}

PatchBoundary patch_boundary(const Patch& patch, const std::vector<MergedSide>& merged) {
  PatchBoundary b;
  const int k = static_cast<int>(patch.darts.size());
  for (int i = 0; i < k; ++i) {
    const int d = patch.darts[i];
    const double a0 = 2 * M_PI * i / k, a1 = 2 * M_PI * (i + 1) / k;
    b.points.push_back({d, patch.corners[i], -1, a0});
    const auto& m = merged[dart_side(d)];
    const int n = static_cast<int>(m.params.size());
    for (int q = 1; q + 1 < n; ++q) {
      const int idx = dart_reversed(d) ? n - 1 - q : q;
      const double u = dart_reversed(d) ? 1.0 - m.params[idx] : m.params[idx];
      b.points.push_back({d, -1, idx, a0 + u * (a1 - a0)});
    }
  }
  return b;
}

namespace {

// Maps whose smallest triangle holds less than this share of the disk are spread before snapping
// (a cell of the exact grid holds about 1e-25 of it; 1e-14 leaves ten orders of magnitude).
constexpr double kCrowdedShare = 1e-14;

// tan(theta / 2) of the angle between a and b.
double half_tan(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double denom = a.norm() * b.norm() + a.dot(b);
  return denom > 0 ? a.cross(b).norm() / denom : std::numeric_limits<double>::infinity();
}

}  // namespace

PatchMap map_patch(const SideLayout& L, int p, const PatchBoundary& boundary, const std::vector<MergedSide>& merged,
                   int which, const PatchMap* reference, bool low_distortion) {
  const auto& m = L.region.mesh();
  PatchMap out;
  std::unordered_map<int, int> map_of;  // region vertex -> map vertex
  // Boundary points.
  for (size_t i = 0; i < boundary.points.size(); ++i) {
    const auto& bp = boundary.points[i];
    VertexHandle rv;
    Eigen::Vector3d position;
    if (bp.corner >= 0) {
      rv = L.nodes[bp.corner];
    } else {
      const int s = dart_side(bp.dart);
      const auto& path = L.sides[s].path;
      const int idx = which == 0 ? merged[s].source_index[bp.merged] : merged[s].target_index[bp.merged];
      if (idx >= 0) {
        rv = path[idx];
      } else {
        // A point of the other side's parameters, inserted on this side's path.
        const auto t = arc_parameters(m, path);
        const double u = merged[s].params[bp.merged];
        size_t k = 0;
        while (k + 2 < t.size() && t[k + 1] < u) ++k;
        const double w = t[k + 1] > t[k] ? (u - t[k]) / (t[k + 1] - t[k]) : 0.0;
        position = to_eigen(m.point(path[k])) * (1 - w) + to_eigen(m.point(path[k + 1])) * w;
      }
    }
    const int index = static_cast<int>(out.map.points.size());
    out.map.points.push_back(exact::snap(std::cos(bp.angle), std::sin(bp.angle)));
    out.boundary_point.push_back(static_cast<int>(i));
    if (rv.is_valid()) {
      MM_ASSERT(!map_of.count(rv.idx()), "patch boundary visits vertex ", rv.idx(), " twice");
      map_of[rv.idx()] = index;
      out.position.push_back(to_eigen(m.point(rv)));
      out.region_vertex.push_back(rv.idx());
    } else {
      out.position.push_back(position);
      out.region_vertex.push_back(-1);
    }
  }
  const int n_boundary = static_cast<int>(out.map.points.size());

  // Interior vertices.
  std::vector<FaceHandle> faces;
  for (size_t f = 0; f < L.face_patch.size(); ++f)
    if (L.face_patch[f] == p) faces.push_back(m.face_handle(static_cast<int>(f)));
  std::vector<int> interior;
  for (auto f : faces)
    for (auto v : m.fv_range(f))
      if (!map_of.count(v.idx())) {
        map_of[v.idx()] = n_boundary + static_cast<int>(interior.size());
        interior.push_back(v.idx());
      }
  const int n = static_cast<int>(interior.size());

  // Solve for the interior positions, with mean-value weights first, uniform if those fail.
  Eigen::MatrixXd uv(n, 2);
  // Per map vertex, a factor on the weights towards it (stretch reweighting below; 1 at first).
  std::vector<double> factor(n_boundary + n, 1.0);
  auto solve = [&](bool mean_value) -> bool {
    std::vector<Eigen::Triplet<double>> triplets;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(n, 2);
    for (int i = 0; i < n; ++i) {
      const auto v = m.vertex_handle(interior[i]);
      const Eigen::Vector3d xi = to_eigen(m.point(v));
      double sum = 0;
      for (auto h : m.voh_range(v)) {
        const auto j = h.to();
        double w = 1.0;
        if (mean_value) {
          const Eigen::Vector3d xj = to_eigen(m.point(j)) - xi;
          const Eigen::Vector3d next = to_eigen(m.point(h.next().to())) - xi;
          const Eigen::Vector3d prev = to_eigen(m.point(h.opp().next().to())) - xi;
          w = (half_tan(xj, next) + half_tan(prev, xj)) / xj.norm();
          if (!std::isfinite(w) || w <= 0) return false;
        }
        const int mj = map_of.at(j.idx());
        w *= factor[mj];
        sum += w;
        if (mj < n_boundary) {
          rhs(i, 0) += w * std::cos(boundary.points[mj].angle);
          rhs(i, 1) += w * std::sin(boundary.points[mj].angle);
        } else {
          triplets.emplace_back(i, mj - n_boundary, -w);
        }
      }
      triplets.emplace_back(i, i, sum);
    }
    Eigen::SparseMatrix<double> A(n, n);
    A.setFromTriplets(triplets.begin(), triplets.end());
    if (mean_value) {
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
      lu.compute(A);
      if (lu.info() != Eigen::Success) return false;
      uv = lu.solve(rhs);
    } else {
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
      ldlt.compute(A);
      if (ldlt.info() != Eigen::Success) return false;
      uv = ldlt.solve(rhs);
    }
    return uv.allFinite();
  };

  // Triangles, with inserted boundary points fanned into the boundary triangles they split.
  auto build = [&]() {
    out.map.triangles.clear();
    std::map<std::pair<int, int>, std::vector<int>> inserted;  // boundary edge (a, b) -> points between
    for (int i = 0; i < n_boundary;) {
      if (out.region_vertex[i] < 0) {
        ++i;
        continue;
      }
      int j = (i + 1) % n_boundary;
      std::vector<int> between;
      while (out.region_vertex[j] < 0) {
        between.push_back(j);
        j = (j + 1) % n_boundary;
      }
      if (!between.empty()) inserted[{out.region_vertex[i], out.region_vertex[j]}] = between;
      if (j <= i) break;
      i = j;
    }
    for (auto f : faces) {
      std::array<int, 3> rv;
      int k = 0;
      for (auto v : m.fv_range(f)) rv[k++] = v.idx();
      // The triangle's boundary with the inserted points, and the edges that have some.
      std::vector<int> polygon;
      int split_edges = 0, split = -1;
      for (int e = 0; e < 3; ++e) {
        polygon.push_back(map_of.at(rv[e]));
        auto it = inserted.find({rv[e], rv[(e + 1) % 3]});
        if (it == inserted.end()) continue;
        polygon.insert(polygon.end(), it->second.begin(), it->second.end());
        ++split_edges;
        split = e;
      }
      if (split_edges == 0) {
        out.map.triangles.push_back({polygon[0], polygon[1], polygon[2]});
        continue;
      }
      // With one split edge, fan from the opposite corner (it may be inside the disk). With more,
      // every corner lies on a split edge, and a fan from it would make triangles whose three points
      // lie on one edge of the surface (zero area in 3D although not in the map); fan from a new
      // point at the triangle's centroid instead. All three corners are then boundary points on the
      // circle, so the polygon is convex and contains the centroid.
      if (split_edges == 1) {
        const int apex = map_of.at(rv[(split + 2) % 3]);
        std::rotate(polygon.begin(), std::find(polygon.begin(), polygon.end(), apex), polygon.end());
        for (size_t i = 1; i + 1 < polygon.size(); ++i) out.map.triangles.push_back({polygon[0], polygon[i], polygon[i + 1]});
        continue;
      }
      Eigen::Vector3d centre3 = Eigen::Vector3d::Zero();
      double cx = 0, cy = 0;
      for (int e = 0; e < 3; ++e) {
        const int mv = map_of.at(rv[e]);
        centre3 += out.position[mv] / 3.0;
        cx += static_cast<double>(out.map.points[mv].x) / 3.0;
        cy += static_cast<double>(out.map.points[mv].y) / 3.0;
      }
      const int centre = static_cast<int>(out.map.points.size());
      out.map.points.push_back({static_cast<int64_t>(std::llround(cx)), static_cast<int64_t>(std::llround(cy))});
      out.position.push_back(centre3);
      out.region_vertex.push_back(-1);
      out.boundary_point.push_back(-1);
      for (size_t i = 0; i < polygon.size(); ++i)
        out.map.triangles.push_back({centre, polygon[i], polygon[(i + 1) % polygon.size()]});
    }
  };

  // Issue 15: the convex-combination map, made usable and close to the other side's (distortion.h).
  auto optimise = [&](bool mean_value) {
    if (n == 0) return;
    std::vector<std::array<int, 3>> triangles;
    triangles.reserve(faces.size());
    for (auto f : faces) {
      std::array<int, 3> t;
      int k = 0;
      for (auto v : m.fv_range(f)) t[k++] = map_of.at(v.idx());
      triangles.push_back(t);
    }
    std::vector<Eigen::Vector3d> surface(out.position.begin(), out.position.begin() + n_boundary);
    for (int i = 0; i < n; ++i) surface.push_back(to_eigen(m.point(m.vertex_handle(interior[i]))));
    Eigen::MatrixX2d all(n_boundary + n, 2);
    for (int i = 0; i < n_boundary; ++i) all.row(i) << std::cos(boundary.points[i].angle), std::sin(boundary.points[i].angle);
    auto gather = [&]() {
      for (int i = 0; i < n; ++i) all.row(n_boundary + i) = uv.row(i);
    };
    gather();
    // A protrusion inside the patch (a leg, a tail without a feature vertex) is crowded
    // exponentially: on SHREC'07 fourleg 383 the smallest triangles of the mean-value map hold
    // 1e-30 of the disk, far below the exact grid, and snapping folds them. Such a map is first
    // spread by the stretch-minimising reweighting of Yoshizawa, Belyaev and Seidel 2004: the
    // weights towards each vertex divided by its stretch, so that crowded regions push their
    // neighbours away. Every round is again a convex-combination map (bijective).
    auto smallest_share = [&]() {
      double lo = std::numeric_limits<double>::infinity(), total = 0;
      for (const auto& t : triangles) {
        const Eigen::Vector2d a = all.row(t[0]), b = all.row(t[1]), c = all.row(t[2]);
        const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
        lo = std::min(lo, area);
        total += area;
      }
      return total > 0 ? lo / total : 0.0;
    };
    // Rounds are kept while they lower (triangles not counter-clockwise, energy).
    auto badness = [&]() {
      int folded = 0;
      for (const auto& t : triangles) {
        const Eigen::Vector2d a = all.row(t[0]), b = all.row(t[1]), c = all.row(t[2]);
        folded += !((b - a).x() * (c - a).y() - (b - a).y() * (c - a).x() > 0);
      }
      return std::make_pair(folded, folded ? 0.0 : symmetric_dirichlet(triangles, surface, all));
    };
    auto current = badness();
    for (int round = 0; round < 12 && smallest_share() < kCrowdedShare; ++round) {
      const auto stretch = vertex_stretch(triangles, surface, all);
      const auto kept_factor = factor;
      const Eigen::MatrixXd kept = uv;
      for (size_t v = 0; v < factor.size(); ++v) factor[v] /= stretch[v];
      bool better = solve(mean_value);
      if (better) {
        gather();
        const auto next = badness();
        better = next < current;
        if (better) current = next;
      }
      if (!better) {
        factor = kept_factor;
        uv = kept;
        gather();
        break;
      }
    }
    // Then, with the other side's map as reference, the distortion of the composed map (SLIM),
    // which is what the morph and the overlay see.
    if (low_distortion && reference) {
      Eigen::MatrixX2d ref_uv(reference->map.points.size(), 2);
      for (size_t i = 0; i < reference->map.points.size(); ++i)
        ref_uv.row(i) << exact::unsnap(reference->map.points[i].x), exact::unsnap(reference->map.points[i].y);
      const ReferenceMap ref(reference->map.triangles, reference->position, ref_uv);
      const auto r = minimise_distortion(triangles, surface, n_boundary, all, {}, &ref);
      out.distortion_before = r.initial_energy;
      out.distortion_after = r.final_energy;
      uv = all.bottomRows(n);
    }
  };

  bool mean_value = n > 0 && solve(true);
  out.mean_value = mean_value;
  if (!mean_value && n > 0) {
    const bool ok = solve(false);
    MM_ASSERT(ok, "uniform Tutte system could not be solved");
  }
  optimise(mean_value);
  out.map.points.resize(n_boundary);
  for (int i = 0; i < n; ++i) {
    out.map.points.push_back(exact::snap(std::clamp(uv(i, 0), -1.0, 1.0), std::clamp(uv(i, 1), -1.0, 1.0)));
    out.position.push_back(to_eigen(m.point(m.vertex_handle(interior[i]))));
    out.region_vertex.push_back(interior[i]);
    out.boundary_point.push_back(-1);
  }
  build();
  auto count_flips = [&]() {
    int flips = 0;
    for (const auto& t : out.map.triangles)
      flips += exact::orient(out.map.points[t[0]], out.map.points[t[1]], out.map.points[t[2]]) <= 0;
    return flips;
  };
  out.flipped = count_flips();
  if (out.flipped > 0 && mean_value && n > 0) {
    // Mean-value maps are bijective in exact arithmetic; rounding can still fold a sliver. Fall back
    // to uniform weights, which distribute the interior more evenly.
    std::fill(factor.begin(), factor.end(), 1.0);
    if (solve(false)) {
      out.mean_value = false;
      optimise(false);
      for (int i = 0; i < n; ++i)
        out.map.points[n_boundary + i] = exact::snap(std::clamp(uv(i, 0), -1.0, 1.0), std::clamp(uv(i, 1), -1.0, 1.0));
      out.flipped = count_flips();
    }
  }
  return out;
}

}  // namespace mm
