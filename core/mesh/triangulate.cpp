// Ear clipping for the polygons of OBJ, OFF and PLY files.
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <vector>

#include "core/mesh/polygon_soup.h"

namespace mm {
namespace {

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

// Is p inside or on the closed triangle (a, b, c), given counter-clockwise a, b, c?
bool in_triangle(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b, const Eigen::Vector2d& c) {
  return cross2(a, b, p) >= 0 && cross2(b, c, p) >= 0 && cross2(c, a, p) >= 0;
}

}  // namespace

std::vector<std::array<int, 3>> triangulate_polygon(const std::vector<Eigen::Vector3d>& polygon) {
  const int n = static_cast<int>(polygon.size());
  std::vector<std::array<int, 3>> out;
  if (n < 3) return out;
  if (n == 3) return {{0, 1, 2}};

  // Newell normal: robust plane normal of a non-planar polygon, oriented by the polygon's winding.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  for (int i = 0; i < n; ++i) {
    const auto& p = polygon[i];
    const auto& q = polygon[(i + 1) % n];
    normal += Eigen::Vector3d((p.y() - q.y()) * (p.z() + q.z()), (p.z() - q.z()) * (p.x() + q.x()),
                              (p.x() - q.x()) * (p.y() + q.y()));
  }
  auto fan = [&] {
    out.clear();
    for (int i = 1; i + 1 < n; ++i) out.push_back({0, i, i + 1});
    return out;
  };
  if (normal.norm() == 0 || !std::isfinite(normal.norm())) return fan();
  normal.normalize();
  const Eigen::Vector3d u = normal.unitOrthogonal();
  const Eigen::Vector3d w = normal.cross(u);
  std::vector<Eigen::Vector2d> p2(n);
  for (int i = 0; i < n; ++i) p2[i] = {polygon[i].dot(u), polygon[i].dot(w)};  // counter-clockwise in (u, w)

  std::vector<int> ring(n);
  for (int i = 0; i < n; ++i) ring[i] = i;
  int guard = 0;
  while (ring.size() > 3 && guard < 4 * n * n) {
    const int m = static_cast<int>(ring.size());
    // Prefer the convex ear with the largest smallest angle proxy (area / longest edge^2), so that
    // slivers are avoided where the polygon allows.
    int best = -1;
    double best_quality = -1;
    for (int i = 0; i < m; ++i) {
      ++guard;
      const int a = ring[(i + m - 1) % m], b = ring[i], c = ring[(i + 1) % m];
      const double area = cross2(p2[a], p2[b], p2[c]);
      if (area <= 0) continue;  // reflex or collinear corner
      bool blocked = false;
      for (int j = 0; j < m && !blocked; ++j) {
        const int q = ring[j];
        if (q == a || q == b || q == c) continue;
        if (p2[q] == p2[a] || p2[q] == p2[b] || p2[q] == p2[c]) continue;
        blocked = in_triangle(p2[q], p2[a], p2[b], p2[c]);
      }
      if (blocked) continue;
      const double longest = std::max({(p2[a] - p2[b]).squaredNorm(), (p2[b] - p2[c]).squaredNorm(), (p2[c] - p2[a]).squaredNorm()});
      const double quality = area / longest;
      if (quality > best_quality) {
        best_quality = quality;
        best = i;
        if (m > 64) break;  // large polygons: the first ear, to keep the cost quadratic
      }
    }
    if (best < 0) return fan();  // self-intersecting or degenerate outline: nothing better to do
    const int m2 = static_cast<int>(ring.size());
    out.push_back({ring[(best + m2 - 1) % m2], ring[best], ring[(best + 1) % m2]});
    ring.erase(ring.begin() + best);
  }
  if (ring.size() == 3) out.push_back({ring[0], ring[1], ring[2]});
  return out;
}

}  // namespace mm
