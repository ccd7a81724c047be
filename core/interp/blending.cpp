#include "core/interp/blending.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <array>
#include <deque>
#include <limits>
#include <queue>

#include "core/base/error.h"
#include "core/base/two_threads.h"

namespace mm {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Incidence {
  std::vector<int> home, second;  // smallest and second smallest incident meta-component (-1: none)
  std::vector<char> boundary;     // the vertex has faces of two or more meta-components
};

Incidence incidence(const MetaMesh& mm) {
  const auto& mesh = mm.mesh;
  Incidence inc;
  const size_t n = mesh.n_vertices();
  inc.home.assign(n, -1);
  inc.second.assign(n, -1);
  inc.boundary.assign(n, 0);
  for (auto v : mesh.vertices()) {
    int a = -1, b = -1;
    for (auto f : mesh.vf_range(v)) {
      const int c = mm.face_component[f.idx()];
      if (c == a || c == b) continue;
      if (a < 0 || c < a) {
        b = a;
        a = c;
      } else if (b < 0 || c < b) {
        b = c;
      }
    }
    inc.home[v.idx()] = a;
    inc.second[v.idx()] = b;
    inc.boundary[v.idx()] = b >= 0;
  }
  return inc;
}

// The smallest meta-component at boundary vertex v other than c.
int other_than(const MetaMesh& mm, VertexHandle v, int c) {
  int best = -1;
  for (auto f : mm.mesh.vf_range(v)) {
    const int x = mm.face_component[f.idx()];
    if (x != c && (best < 0 || x < best)) best = x;
  }
  return best;
}

// Multi-source search from every boundary vertex into the interior vertices of each component,
// labelling each interior vertex with the component across its nearest boundary. `positions` empty:
// hop counts (breadth-first); else path lengths (Dijkstra).
void propagate(const MetaMesh& mm, const Incidence& inc, const std::vector<Eigen::Vector3d>* positions,
               std::vector<double>& dist, std::vector<int>& label) {
  const auto& mesh = mm.mesh;
  const size_t n = mesh.n_vertices();
  dist.assign(n, kInf);
  label.assign(n, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> heap;
  std::deque<int> fifo;
  for (size_t v = 0; v < n; ++v)
    if (inc.boundary[v]) {
      dist[v] = 0;
      if (positions) heap.push({0.0, static_cast<int>(v)});
      else fifo.push_back(static_cast<int>(v));
    }
  auto relax = [&](int v) {
    for (auto h : mesh.voh_range(mesh.vertex_handle(static_cast<int>(v)))) {
      const int w = h.to().idx();
      if (inc.boundary[w] || inc.home[w] < 0) continue;
      const double step = positions ? ((*positions)[w] - (*positions)[v]).norm() : 1.0;
      const double nd = dist[v] + step;
      if (nd < dist[w]) {
        dist[w] = nd;
        label[w] = inc.boundary[v] ? other_than(mm, mesh.vertex_handle(v), inc.home[w]) : label[v];
        if (positions) heap.push({nd, w});
        else fifo.push_back(w);
      }
    }
  };
  if (positions) {
    while (!heap.empty()) {
      const auto [d, v] = heap.top();
      heap.pop();
      if (d > dist[v]) continue;
      relax(v);
    }
  } else {
    while (!fifo.empty()) {
      const int v = fifo.front();
      fifo.pop_front();
      relax(v);
    }
  }
}

}  // namespace

BlendWeights blend_weights_of(const MetaMesh& mm, BlendMode blend, int blend_hops, double blend_distance);

BlendWeights blend_weights(const MetaMesh& mm, BlendMode blend, int blend_hops, double blend_distance,
                           const std::vector<char>& null_component) {
  BlendWeights w = blend_weights_of(mm, blend, blend_hops, blend_distance);
  if (null_component.empty() || blend == BlendMode::kNone) return w;
  auto is_null = [&](int c) { return c >= 0 && static_cast<size_t>(c) < null_component.size() && null_component[c]; };
  const auto& mesh = mm.mesh;
  for (size_t v = 0; v < w.home.size(); ++v) {
    if (w.partner[v] < 0) continue;
    if (is_null(w.home[v]) && is_null(w.partner[v])) {
      w.partner[v] = -1;
      w.u0[v] = w.u1[v] = 1.0;
    } else if (is_null(w.partner[v])) {
      // A non-null vertex next to a null component: its own bone only. On the boundary itself the
      // vertex becomes the non-null component's.
      w.partner[v] = -1;
      w.u0[v] = w.u1[v] = 1.0;
    } else if (is_null(w.home[v])) {
      bool on_boundary = false;
      for (auto f : mesh.vf_range(mesh.vertex_handle(static_cast<int>(v)))) on_boundary |= mm.face_component[f.idx()] != w.home[v];
      if (on_boundary) {
        w.home[v] = w.partner[v];
        w.partner[v] = -1;
        w.u0[v] = w.u1[v] = 1.0;
      } else {
        // w_b = u: stored as 2u - 1 in the formula w_b = 0.5 + 0.5 u.
        w.u0[v] = 2 * w.u0[v] - 1;
        w.u1[v] = 2 * w.u1[v] - 1;
      }
    }
  }
  return w;
}

BlendWeights blend_weights_of(const MetaMesh& mm, BlendMode blend, int blend_hops, double blend_distance) {
  const size_t n = mm.n_vertices();
  MM_ASSERT(mm.face_component.size() == mm.n_faces(), "face_component has ", mm.face_component.size(), " entries for ",
            mm.n_faces(), " faces");
  const Incidence inc = incidence(mm);
  BlendWeights w;
  w.home = inc.home;
  w.partner.assign(n, -1);
  w.u0.assign(n, 1.0);
  w.u1.assign(n, 1.0);
  if (blend == BlendMode::kNone) return w;
  for (size_t v = 0; v < n; ++v)
    if (inc.boundary[v]) {
      w.partner[v] = inc.second[v];
      w.u0[v] = w.u1[v] = 0.0;
    }
  std::vector<double> dist;
  std::vector<int> label;
  if (blend == BlendMode::kTopology) {
    MM_ASSERT(blend_hops >= 1, "blend_hops ", blend_hops);
    propagate(mm, inc, nullptr, dist, label);
    for (size_t v = 0; v < n; ++v) {
      if (inc.boundary[v] || label[v] < 0) continue;
      const double u = std::min(1.0, dist[v] / blend_hops);
      if (u < 1.0) {
        w.partner[v] = label[v];
        w.u0[v] = w.u1[v] = u;
      }
    }
    return w;
  }
  MM_ASSERT(blend_distance > 0, "blend_distance ", blend_distance);
  // Width per component and end.
  int components = 0;
  for (int c : mm.face_component) components = std::max(components, c + 1);
  std::array<std::vector<double>, 2> width;
  double diagonal = 0;
  {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(kInf), hi = -lo;
    for (const auto& p : mm.source_position) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    for (const auto& p : mm.target_position) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (n > 0) diagonal = (hi - lo).norm();
  }
  const std::vector<Eigen::Vector3d>* positions[2] = {&mm.source_position, &mm.target_position};
  std::array<std::vector<double>, 2> u;
  std::array<std::vector<int>, 2> labels;
  // The two ends are independent (each its own widths, search and distances): on two threads.
  auto end = [&](int e) {
    std::vector<double> area(components, 0.0);
    for (auto f : mm.mesh.faces()) {
      Eigen::Vector3d p[3];
      int k = 0;
      for (auto v : mm.mesh.fv_range(f)) p[k++] = (*positions[e])[v.idx()];
      area[mm.face_component[f.idx()]] += 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).norm();
    }
    width[e].resize(components);
    for (int c = 0; c < components; ++c) width[e][c] = blend_distance * std::sqrt(area[c]);
    std::vector<double> distance;
    propagate(mm, inc, positions[e], distance, labels[e]);
    u[e].assign(n, 1.0);
    for (size_t v = 0; v < n; ++v) {
      if (inc.boundary[v] || labels[e][v] < 0) continue;
      const double wd = width[e][inc.home[v]];
      u[e][v] = wd > 1e-9 * diagonal ? std::min(1.0, distance[v] / wd) : -1.0;  // -1: no width at this end
    }
  };
  on_two_threads([&] { end(0); }, [&] { end(1); });
  for (size_t v = 0; v < n; ++v) {
    if (inc.boundary[v]) continue;
    const int c = inc.home[v];
    if (c < 0) continue;
    double a = u[0][v], b = u[1][v];
    if (a < 0) a = b < 0 ? 1.0 : b;
    if (b < 0) b = a;
    if (std::min(a, b) >= 1.0) continue;
    const int partner = width[0][c] > 1e-9 * diagonal && labels[0][v] >= 0 ? labels[0][v] : labels[1][v];
    if (partner < 0) continue;
    w.partner[v] = partner;
    w.u0[v] = a;
    w.u1[v] = b;
  }
  return w;
}

}  // namespace mm
