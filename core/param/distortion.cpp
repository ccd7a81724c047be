#include "core/param/distortion.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/error.h"
#include "core/param/meta_mesh.h"

namespace mm {

namespace {

// Per triangle: the inverse of its rest edge matrix (surface scaled to the map's area, in the
// triangle's own plane) and its rest area; area 0 for a degenerate surface triangle, which then
// carries no energy (it is still kept counter-clockwise).
struct Rest {
  std::vector<Eigen::Matrix2d> inverse;
  std::vector<double> area;
};

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

double map_area(const std::vector<std::array<int, 3>>& triangles, const Eigen::MatrixX2d& uv) {
  double total = 0;
  for (const auto& t : triangles) {
    const Eigen::Vector2d a = uv.row(t[0]), b = uv.row(t[1]), c = uv.row(t[2]);
    total += 0.5 * cross2(b - a, c - a);
  }
  return total;
}

Rest rest_shapes(const std::vector<std::array<int, 3>>& triangles, const std::vector<Eigen::Vector3d>& surface,
                 double target_area) {
  Rest rest;
  rest.inverse.resize(triangles.size(), Eigen::Matrix2d::Zero());
  rest.area.resize(triangles.size(), 0.0);
  double surface_area = 0;
  for (const auto& t : triangles)
    surface_area += 0.5 * (surface[t[1]] - surface[t[0]]).cross(surface[t[2]] - surface[t[0]]).norm();
  if (!(surface_area > 0) || !(target_area > 0)) return rest;
  const double scale = std::sqrt(target_area / surface_area);
  const double floor = 1e-14 * target_area;
  for (size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    const Eigen::Vector3d e1 = (surface[t[1]] - surface[t[0]]) * scale, e2 = (surface[t[2]] - surface[t[0]]) * scale;
    const double l1 = e1.norm();
    if (!(l1 > 0)) continue;
    const Eigen::Vector3d x = e1 / l1;
    const double px = e2.dot(x), py = (e2 - px * x).norm();
    const double area = 0.5 * l1 * py;
    if (!(area > floor)) continue;
    Eigen::Matrix2d d;
    d << l1, px, 0, py;
    rest.inverse[i] = d.inverse();
    rest.area[i] = area;
  }
  return rest;
}

Eigen::Matrix2d jacobian(const std::array<int, 3>& t, const Eigen::MatrixX2d& uv, const Eigen::Matrix2d& inverse) {
  Eigen::Matrix2d ds;
  ds.col(0) = (uv.row(t[1]) - uv.row(t[0])).transpose();
  ds.col(1) = (uv.row(t[2]) - uv.row(t[0])).transpose();
  return ds * inverse;
}

double energy(const std::vector<std::array<int, 3>>& triangles, const Rest& rest, const Eigen::MatrixX2d& uv,
              const std::vector<Eigen::Matrix2d>* left = nullptr) {
  double e = 0, area = 0;
  for (size_t i = 0; i < triangles.size(); ++i) {
    const auto& t = triangles[i];
    const Eigen::Vector2d a = uv.row(t[0]), b = uv.row(t[1]), c = uv.row(t[2]);
    if (!(cross2(b - a, c - a) > 0)) return std::numeric_limits<double>::infinity();
    if (rest.area[i] == 0) continue;
    const Eigen::Matrix2d j = left ? Eigen::Matrix2d((*left)[i] * jacobian(t, uv, rest.inverse[i]))
                                   : jacobian(t, uv, rest.inverse[i]);
    const double det = j.determinant();
    if (!(det > 0)) return std::numeric_limits<double>::infinity();
    const double f2 = j.squaredNorm();
    e += rest.area[i] * (f2 + f2 / (det * det));
    area += rest.area[i];
  }
  return area > 0 ? e / area : 0;
}

// The largest step along `d` before some triangle's signed area, a quadratic in the step, reaches
// zero (Smith and Schaefer 2015); infinity if none does.
double max_step(const std::vector<std::array<int, 3>>& triangles, const Eigen::MatrixX2d& uv, const Eigen::MatrixX2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : triangles) {
    const Eigen::Vector2d p1 = uv.row(t[1]) - uv.row(t[0]), p2 = uv.row(t[2]) - uv.row(t[0]);
    const Eigen::Vector2d d1 = d.row(t[1]) - d.row(t[0]), d2 = d.row(t[2]) - d.row(t[0]);
    const double a = cross2(d1, d2), b = cross2(p1, d2) + cross2(d1, p2), c = cross2(p1, p2);
    // Smallest positive root of a s^2 + b s + c (c > 0).
    double root = std::numeric_limits<double>::infinity();
    if (std::abs(a) <= 1e-300) {
      if (b < 0) root = -c / b;
    } else {
      const double disc = b * b - 4 * a * c;
      if (disc >= 0) {
        const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
        for (const double r : {q / a, q != 0 ? c / q : std::numeric_limits<double>::infinity()})
          if (r > 0) root = std::min(root, r);
      }
    }
    best = std::min(best, root);
  }
  return best;
}

}  // namespace

double symmetric_dirichlet(const std::vector<std::array<int, 3>>& triangles, const std::vector<Eigen::Vector3d>& surface,
                           const Eigen::MatrixX2d& uv) {
  return energy(triangles, rest_shapes(triangles, surface, map_area(triangles, uv)), uv);
}

std::vector<double> vertex_stretch(const std::vector<std::array<int, 3>>& triangles,
                                   const std::vector<Eigen::Vector3d>& surface, const Eigen::MatrixX2d& uv) {
  const Rest rest = rest_shapes(triangles, surface, map_area(triangles, uv));
  std::vector<double> sum(uv.rows(), 0.0), area(uv.rows(), 0.0);
  for (size_t i = 0; i < triangles.size(); ++i) {
    if (rest.area[i] == 0) continue;
    const auto& t = triangles[i];
    const Eigen::Matrix2d j = jacobian(t, uv, rest.inverse[i]);
    const double det = j.determinant();
    // |J^-1|^2 / 2 for the plane-to-surface map J^-1.
    // A triangle that rounding folded counts as crowded as the grid allows.
    const double s2 = det > 0 ? std::min(j.squaredNorm() / (2 * det * det), 1e30) : 1e30;
    for (const int v : t) {
      sum[v] += rest.area[i] * s2;
      area[v] += rest.area[i];
    }
  }
  std::vector<double> stretch(uv.rows(), 1.0);
  double total = 0, count = 0;
  for (Eigen::Index v = 0; v < uv.rows(); ++v)
    if (area[v] > 0) {
      stretch[v] = std::sqrt(sum[v] / area[v]);
      total += std::log(stretch[v]);
      ++count;
    }
  // Divided by the geometric mean, so that the figures stay near 1 and factors of them do not overflow.
  const double mean = count > 0 ? std::exp(total / count) : 1.0;
  for (Eigen::Index v = 0; v < uv.rows(); ++v)
    stretch[v] = area[v] > 0 && std::isfinite(mean) && mean > 0 ? stretch[v] / mean : 1.0;
  return stretch;
}

ReferenceMap::ReferenceMap(const std::vector<std::array<int, 3>>& triangles, const std::vector<Eigen::Vector3d>& surface,
                           const Eigen::MatrixX2d& uv)
    : triangles_(triangles), uv_(uv) {
  const Rest rest = rest_shapes(triangles, surface, map_area(triangles, uv));
  inverse_.resize(triangles.size(), Eigen::Matrix2d::Identity());
  valid_.resize(triangles.size(), 0);
  for (size_t i = 0; i < triangles.size(); ++i) {
    if (rest.area[i] == 0) continue;
    const Eigen::Matrix2d j = jacobian(triangles[i], uv, rest.inverse[i]);
    if (!(j.determinant() > 0)) continue;
    inverse_[i] = j.inverse();
    valid_[i] = inverse_[i].allFinite();
  }
  cells_ = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(triangles.size()))), 1, 1024);
  grid_.resize(static_cast<size_t>(cells_) * cells_);
  auto cell = [&](double x) { return std::clamp(static_cast<int>((x + 1) * 0.5 * cells_), 0, cells_ - 1); };
  for (size_t i = 0; i < triangles.size(); ++i) {
    if (!valid_[i]) continue;
    Eigen::Vector2d lo = uv.row(triangles[i][0]), hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(uv.row(triangles[i][k]).transpose());
      hi = hi.cwiseMax(uv.row(triangles[i][k]).transpose());
    }
    for (int y = cell(lo.y()); y <= cell(hi.y()); ++y)
      for (int x = cell(lo.x()); x <= cell(hi.x()); ++x) grid_[static_cast<size_t>(y) * cells_ + x].push_back(static_cast<int>(i));
  }
}

bool ReferenceMap::inverse_jacobian(const Eigen::Vector2d& point, Eigen::Matrix2d& inverse) const {
  auto cell = [&](double x) { return std::clamp(static_cast<int>((x + 1) * 0.5 * cells_), 0, cells_ - 1); };
  const auto& candidates = grid_[static_cast<size_t>(cell(point.y())) * cells_ + cell(point.x())];
  int best = -1;
  double best_margin = -std::numeric_limits<double>::infinity();
  for (const int i : candidates) {
    const Eigen::Vector2d a = uv_.row(triangles_[i][0]), b = uv_.row(triangles_[i][1]), c = uv_.row(triangles_[i][2]);
    const double area = cross2(b - a, c - a);
    // The smallest barycentric coordinate: >= 0 inside; the largest one wins near edges and outside.
    const double margin =
        std::min({cross2(b - point, c - point), cross2(c - point, a - point), cross2(a - point, b - point)}) / area;
    if (margin > best_margin) {
      best_margin = margin;
      best = i;
    }
    if (margin >= 0) break;
  }
  if (best < 0) return false;
  inverse = inverse_[best];
  return true;
}

DistortionResult minimise_distortion(const std::vector<std::array<int, 3>>& triangles,
                                     const std::vector<Eigen::Vector3d>& surface, int fixed_count, Eigen::MatrixX2d& uv,
                                     const DistortionOptions& options, const ReferenceMap* reference) {
  MM_ASSERT(static_cast<Eigen::Index>(surface.size()) == uv.rows(), "one surface position per map vertex");
  DistortionResult result;
  const int n_free = static_cast<int>(uv.rows()) - fixed_count;
  const Rest rest = rest_shapes(triangles, surface, map_area(triangles, uv));
  // Per triangle, the reference map's inverse Jacobian where the triangle's centroid lies (identity
  // without a reference), refreshed every iteration.
  std::vector<Eigen::Matrix2d> left(triangles.size(), Eigen::Matrix2d::Identity());
  auto refresh = [&]() {
    if (!reference) return;
    for (size_t i = 0; i < triangles.size(); ++i) {
      const auto& t = triangles[i];
      reference->inverse_jacobian((uv.row(t[0]) + uv.row(t[1]) + uv.row(t[2])).transpose() / 3.0, left[i]);
    }
  };
  refresh();
  result.initial_energy = result.final_energy = energy(triangles, rest, uv, &left);
  result.injective = std::isfinite(result.initial_energy);
  if (!result.injective || n_free <= 0) return result;

  // Variable of free vertex v, coordinate c: c * n_free + (v - fixed_count).
  auto var = [&](int v, int c) { return v < fixed_count ? -1 : c * n_free + (v - fixed_count); };
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  bool analysed = false;
  double e = result.initial_energy;
  for (int it = 0; it < options.max_iterations; ++it) {
    if (it > 0 && reference) {
      refresh();
      e = energy(triangles, rest, uv, &left);
    }
    // Local step: per triangle the closest rotation R and the weights W (SLIM, symmetric Dirichlet:
    // w_i^2 = f'(s_i) / (2 (s_i - 1)) = (s_i + 1)(s_i^2 + 1) / s_i^3 for f(s) = s^2 + s^-2).
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(triangles.size() * 36 + 2 * n_free);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(2 * n_free);
    double diagonal = 0;
    for (size_t i = 0; i < triangles.size(); ++i) {
      const auto& t = triangles[i];
      const double area = rest.area[i];
      Eigen::Matrix<double, 6, 6> k = Eigen::Matrix<double, 6, 6>::Zero();
      Eigen::Matrix<double, 6, 1> f = Eigen::Matrix<double, 6, 1>::Zero();
      if (area > 0) {
        const Eigen::Matrix2d j = left[i] * jacobian(t, uv, rest.inverse[i]);
        const Eigen::JacobiSVD<Eigen::Matrix2d> svd(j, Eigen::ComputeFullU | Eigen::ComputeFullV);
        const Eigen::Matrix2d u = svd.matrixU(), r = u * svd.matrixV().transpose();
        Eigen::Vector2d w;
        for (int s = 0; s < 2; ++s) {
          const double sigma = std::max(svd.singularValues()(s), 1e-8);
          w(s) = std::sqrt(std::min((sigma + 1) * (sigma * sigma + 1) / (sigma * sigma * sigma), 1e16));
        }
        const Eigen::Matrix2d wm = u * w.asDiagonal() * u.transpose(), wr = wm * r, wl = wm * left[i];
        // Gradients of the three barycentric functions in the rest frame.
        std::array<Eigen::Vector2d, 3> g;
        g[1] = rest.inverse[i].row(0).transpose();
        g[2] = rest.inverse[i].row(1).transpose();
        g[0] = -(g[1] + g[2]);
        // (W M J)_ab = sum over corner q, coordinate c of (W M)_ac g_q(b) uv(q, c).
        for (int a = 0; a < 2; ++a)
          for (int b = 0; b < 2; ++b) {
            Eigen::Matrix<double, 6, 1> coeff;
            for (int q = 0; q < 3; ++q)
              for (int c = 0; c < 2; ++c) coeff(q * 2 + c) = wl(a, c) * g[q](b);
            k += area * coeff * coeff.transpose();
            f += area * coeff * wr(a, b);
          }
      }
      for (int x = 0; x < 6; ++x) {
        const int gx = var(t[x / 2], x % 2);
        if (gx < 0) continue;
        rhs(gx) += f(x);
        for (int y = 0; y < 6; ++y) {
          const int gy = var(t[y / 2], y % 2);
          if (gy < 0)
            rhs(gx) -= k(x, y) * uv(t[y / 2], y % 2);
          else
            triplets.emplace_back(gx, gy, k(x, y));
        }
        diagonal += k(x, x);
      }
    }
    // A tiny proximal term keeps the system definite where a vertex only touches degenerate triangles.
    const double lambda = 1e-10 * std::max(diagonal / (2 * n_free), 1e-30);
    for (int v = fixed_count; v < uv.rows(); ++v)
      for (int c = 0; c < 2; ++c) {
        triplets.emplace_back(var(v, c), var(v, c), lambda);
        rhs(var(v, c)) += lambda * uv(v, c);
      }
    Eigen::SparseMatrix<double> a(2 * n_free, 2 * n_free);
    a.setFromTriplets(triplets.begin(), triplets.end());
    if (!analysed) {
      solver.analyzePattern(a);
      analysed = true;
    }
    solver.factorize(a);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd x = solver.solve(rhs);
    if (!x.allFinite()) break;
    Eigen::MatrixX2d d = Eigen::MatrixX2d::Zero(uv.rows(), 2);
    for (int v = fixed_count; v < uv.rows(); ++v)
      for (int c = 0; c < 2; ++c) d(v, c) = x(var(v, c)) - uv(v, c);

    // Flip-free backtracking line search on the true energy.
    double step = std::min(1.0, 0.9 * max_step(triangles, uv, d));
    bool moved = false;
    for (int tries = 0; tries < 40 && step > 0; ++tries, step *= 0.5) {
      const Eigen::MatrixX2d trial = uv + step * d;
      const double e_trial = energy(triangles, rest, trial, &left);
      if (e_trial < e) {
        uv = trial;
        const double gain = (e - e_trial) / e;
        e = e_trial;
        moved = gain >= options.relative_tolerance;
        break;
      }
    }
    result.iterations = it + 1;
    if (!moved) break;
  }
  result.final_energy = e;
  return result;
}

MapDistortion map_distortion(const MetaMesh& meta, const std::vector<char>& judged, const std::vector<char>& left_out) {
  MapDistortion out;
  std::vector<int> faces;
  for (size_t f = 0; f < meta.face_component.size(); ++f) {
    const int c = meta.face_component[f];
    if (f < left_out.size() && left_out[f]) continue;
    if (c >= 0 && c < static_cast<int>(judged.size()) && judged[c]) faces.push_back(static_cast<int>(f));
  }
  if (faces.empty()) return out;
  std::vector<std::array<int, 3>> tri;
  tri.reserve(faces.size());
  for (const int f : faces) {
    std::array<int, 3> t;
    int k = 0;
    for (auto v : meta.mesh.fv_range(meta.mesh.face_handle(f))) t[k++] = v.idx();
    tri.push_back(t);
  }
  // In its own frame: the triangle's edge matrix [b - a, c - a] and its area (as peer_metric.py).
  auto frame = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c, double scale,
                  Eigen::Matrix2d& m) {
    const Eigen::Vector3d e1 = (b - a) * scale, e2 = (c - a) * scale;
    const double l1 = e1.norm();
    const Eigen::Vector3d n = e1.cross(e2);
    const double area = 0.5 * n.norm();
    if (!(l1 > 0) || !(area > 0)) return 0.0;
    const Eigen::Vector3d x = e1 / l1, y = (n / n.norm()).cross(x);
    m << l1, e2.dot(x), 0, e2.dot(y);
    return area;
  };
  double area_s = 0, area_t = 0;
  Eigen::Matrix2d scratch;
  for (const auto& t : tri) {
    area_s += frame(meta.source_position[t[0]], meta.source_position[t[1]], meta.source_position[t[2]], 1, scratch);
    area_t += frame(meta.target_position[t[0]], meta.target_position[t[1]], meta.target_position[t[2]], 1, scratch);
  }
  if (!(area_s > 0) || !(area_t > 0)) return out;
  const double scale_s = 1 / std::sqrt(area_s), scale_t = 1 / std::sqrt(area_t);
  std::vector<double> d;
  d.reserve(tri.size());
  double sum = 0;
  for (const auto& t : tri) {
    Eigen::Matrix2d ms, mt;
    const double as =
        frame(meta.source_position[t[0]], meta.source_position[t[1]], meta.source_position[t[2]], scale_s, ms);
    const double at =
        frame(meta.target_position[t[0]], meta.target_position[t[1]], meta.target_position[t[2]], scale_t, mt);
    if (!(as >= kNearDegenerateShare) || !(at >= kNearDegenerateShare)) {
      ++out.near_degenerate;
      continue;
    }
    const Eigen::Vector2d s = Eigen::JacobiSVD<Eigen::Matrix2d>(mt * ms.inverse()).singularValues();
    const double x = std::max(s(0), 1 / s(1));
    d.push_back(x);
    sum += x;
  }
  out.faces = static_cast<int>(d.size());
  if (d.empty()) return out;
  out.mean = sum / static_cast<double>(d.size());
  out.max = *std::max_element(d.begin(), d.end());
  const size_t k = std::min(d.size() - 1, static_cast<size_t>(std::ceil(0.95 * static_cast<double>(d.size())) - 1));
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(k), d.end());
  out.p95 = d[k];
  return out;
}

}  // namespace mm
