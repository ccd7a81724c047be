// Automatic alignment by principal axes and symmetric ICP (issue 18, item 1); see align.h.
#include "core/align/align.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <limits>
#include <random>

#include "core/base/error.h"
#include "core/base/two_threads.h"
#include "core/interp/fit.h"

namespace mm {
namespace {

using Points = std::vector<Eigen::Vector3d>;

// `n` points on the surface, by area: the k-th in the face where the cumulative area reaches
// (k + u) / n of the total, at a uniformly random point of it. Fixed seed: the same points every run.
Points sample_surface(const TriMesh& mesh, int n) {
  std::vector<double> cumulative;
  cumulative.reserve(mesh.n_faces());
  double total = 0;
  for (auto f : mesh.faces()) {
    total += face_area(mesh, f);
    cumulative.push_back(total);
  }
  if (!(total > 0)) throw Error("the source mesh has no area to align");
  std::mt19937_64 random(0x5eed);
  auto uniform = [&] { return static_cast<double>(random() >> 11) * 0x1.0p-53; };
  Points out;
  out.reserve(n);
  for (int k = 0; k < n; ++k) {
    const double at = (k + uniform()) / n * total;
    const auto face = std::min<size_t>(std::upper_bound(cumulative.begin(), cumulative.end(), at) - cumulative.begin(),
                                       cumulative.size() - 1);
    std::array<Eigen::Vector3d, 3> corner;
    int i = 0;
    for (auto v : mesh.fv_range(mesh.face_handle(static_cast<int>(face)))) corner[i++] = to_eigen(mesh.point(v));
    const double r1 = std::sqrt(uniform()), r2 = uniform();
    out.push_back((1 - r1) * corner[0] + r1 * (1 - r2) * corner[1] + r1 * r2 * corner[2]);
  }
  return out;
}

// A k-d tree over a fixed point set, for nearest-point queries.
class NearestPoints {
 public:
  explicit NearestPoints(const Points& points) : points_(points), order_(points.size()) {
    std::iota(order_.begin(), order_.end(), 0);
    build(0, static_cast<int>(order_.size()), 0);
  }
  // The index of the point nearest to `q`.
  int nearest(const Eigen::Vector3d& q) const {
    int best = -1;
    double best_d2 = std::numeric_limits<double>::infinity();
    search(0, static_cast<int>(order_.size()), 0, q, best, best_d2);
    return best;
  }

 private:
  void build(int lo, int hi, int axis) {
    if (hi - lo <= 1) return;
    const int mid = (lo + hi) / 2;
    std::nth_element(order_.begin() + lo, order_.begin() + mid, order_.begin() + hi,
                     [&](int a, int b) { return points_[a][axis] < points_[b][axis]; });
    build(lo, mid, (axis + 1) % 3);
    build(mid + 1, hi, (axis + 1) % 3);
  }
  void search(int lo, int hi, int axis, const Eigen::Vector3d& q, int& best, double& best_d2) const {
    if (hi <= lo) return;
    const int mid = (lo + hi) / 2;
    const Eigen::Vector3d& p = points_[order_[mid]];
    const double d2 = (p - q).squaredNorm();
    if (d2 < best_d2) {
      best_d2 = d2;
      best = order_[mid];
    }
    const double off = q[axis] - p[axis];
    const int next = (axis + 1) % 3;
    if (off < 0) {
      search(lo, mid, next, q, best, best_d2);
      if (off * off < best_d2) search(mid + 1, hi, next, q, best, best_d2);
    } else {
      search(mid + 1, hi, next, q, best, best_d2);
      if (off * off < best_d2) search(lo, mid, next, q, best, best_d2);
    }
  }

  const Points& points_;
  std::vector<int> order_;
};

Placement inverse(const Placement& p) {
  Placement out;
  out.rotation = p.rotation.normalized().conjugate();
  out.scale = 1 / p.scale;
  out.translation = -(out.rotation * p.translation) / p.scale;
  return out;
}

struct Surfaces {
  Points source, target;  // target samples in the target's file coordinates
  NearestPoints source_tree, target_tree;
  double diagonal = 1;
  Surfaces(Points s, Points t) : source(std::move(s)), target(std::move(t)), source_tree(source), target_tree(target) {}

  // Step 5 for the target placed by `p`.
  double distance(const Placement& p) const {
    const Placement back = inverse(p);
    double sum = 0;
    for (const auto& b : target) {
      const Eigen::Vector3d q = p.apply(b);
      sum += (source[source_tree.nearest(q)] - q).norm();
    }
    for (const auto& a : source) sum += (target[target_tree.nearest(back.apply(a))] - back.apply(a)).norm() * p.scale;
    return sum / static_cast<double>(source.size() + target.size()) / diagonal;
  }

  // Step 4 from `start`; the scale stays.
  Placement refine(Placement p, int iterations) const {
    double last = std::numeric_limits<double>::infinity();
    std::vector<double> gap;
    Points from, to;
    for (int it = 0; it < iterations; ++it) {
      from.clear();
      to.clear();
      gap.clear();
      const Placement back = inverse(p);
      for (const auto& b : target) {
        const Eigen::Vector3d q = p.apply(b);
        const auto& a = source[source_tree.nearest(q)];
        from.push_back(b);
        to.push_back(a);
        gap.push_back((a - q).norm());
      }
      for (const auto& a : source) {
        const auto& b = target[target_tree.nearest(back.apply(a))];
        from.push_back(b);
        to.push_back(a);
        gap.push_back((p.apply(b) - a).norm());
      }
      std::vector<double> sorted = gap;
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      const double keep = 3 * sorted[sorted.size() / 2];
      std::vector<double> weight(gap.size());
      double mean = 0;
      for (size_t i = 0; i < gap.size(); ++i) {
        weight[i] = gap[i] <= keep ? 1.0 : 0.0;
        mean += gap[i];
      }
      mean /= static_cast<double>(gap.size());
      // The best rotation of the scaled target samples onto their matches, then the translation.
      for (auto& b : from) b *= p.scale;
      const Similarity fit = best_similarity(from, to, weight);
      if (!fit.spans_plane) break;
      p.rotation = Eigen::Quaterniond(fit.rotation).normalized();
      p.translation = fit.target_centroid - fit.rotation * fit.source_centroid;
      if (std::abs(last - mean) <= 1e-7 * diagonal) break;
      last = mean;
    }
    return p;
  }
};

void centroid_and_axes(const Points& points, Eigen::Vector3d& centroid, Eigen::Matrix3d& axes) {
  centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(points.size());
  Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
  for (const auto& p : points) c += (p - centroid) * (p - centroid).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c);
  // Eigen sorts increasing: largest spread first as in ComponentStats.
  for (int k = 0; k < 3; ++k) axes.col(k) = eig.eigenvectors().col(2 - k);
}

double angle_degrees(const Eigen::Quaterniond& q) {
  return Eigen::AngleAxisd(q.normalized()).angle() * 180 / M_PI;
}

}  // namespace

Alignment align_meshes(const TriMesh& source, const TriMesh& target, const Placement& target_now,
                       const AlignOptions& options, const std::vector<Landmark>& landmarks) {
  MM_ASSERT(options.samples >= 3 && options.iterations >= 1, "at least 3 samples and 1 iteration");
  Points s = sample_surface(source, options.samples);
  Points t;
  try {
    t = sample_surface(target, options.samples);
  } catch (const Error&) {
    throw Error("the target mesh has no area to align");
  }
  const Placement back = inverse(target_now);
  for (auto& p : t) p = back.apply(p);
  const double diagonal = std::max(bounding_box_diagonal(source), 1e-300);
  // Every start is refined on a fifth of the samples; the best few again on all of them.
  const int few = std::max(3, options.samples / 5);
  auto every = [](const Points& points, int n) {
    Points out;
    for (int i = 0; i < n; ++i) out.push_back(points[static_cast<size_t>(i) * points.size() / n]);
    return out;
  };
  Surfaces coarse(every(s, few), every(t, few));
  Surfaces surfaces(std::move(s), std::move(t));
  coarse.diagonal = surfaces.diagonal = diagonal;
  const double scale =
      std::sqrt(total_area(source) / (total_area(target) / (target_now.scale * target_now.scale)));

  Eigen::Vector3d cs, ct;
  Eigen::Matrix3d es, et;
  centroid_and_axes(surfaces.source, cs, es);
  centroid_and_axes(surfaces.target, ct, et);
  std::vector<Eigen::Matrix3d> rotations{Eigen::Matrix3d::Identity()};
  std::array<int, 3> order{0, 1, 2};
  do {
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
      for (int k = 0; k < 3; ++k) m(order[k], k) = (signs >> k) & 1 ? -1.0 : 1.0;
      const Eigen::Matrix3d r = es * m * et.transpose();
      if (r.determinant() > 0) rotations.push_back(r);
    }
  } while (std::next_permutation(order.begin(), order.end()));

  Alignment out;
  out.distance_before = surfaces.distance(Placement{});
  out.distance_now = surfaces.distance(target_now);
  if (landmarks.size() >= 3) {
    Points from, to;
    for (const auto& l : landmarks) {
      from.push_back(scale * back.apply(l.target));
      to.push_back(l.source);
    }
    const Similarity fit = best_similarity(from, to);
    if (fit.spans_plane) {
      out.placement.rotation = Eigen::Quaterniond(fit.rotation).normalized();
      out.placement.scale = scale;
      out.placement.translation = fit.target_centroid - fit.rotation * fit.source_centroid;
      out.distance_after = surfaces.distance(out.placement);
      out.rotation_degrees = angle_degrees(out.placement.rotation);
      out.landmarks = static_cast<int>(landmarks.size());
      return out;
    }
  }
  // Every start on the coarse samples, half of them on a second thread (the trees are read-only);
  // the files' own orientation (the first start, on the second thread) then also on all samples,
  // whatever its rank.
  std::vector<std::pair<double, Placement>> refined(rotations.size());
  auto refine_start = [&](size_t i) {
    Placement start;
    start.rotation = Eigen::Quaterniond(rotations[i]).normalized();
    start.scale = scale;
    start.translation = cs - scale * (rotations[i] * ct);
    const Placement p = coarse.refine(start, options.iterations);
    refined[i] = {coarse.distance(p), p};
  };
  Placement files;
  double files_distance = 0;
  on_two_threads([&] { for (size_t i = 1; i < rotations.size(); i += 2) refine_start(i); },
                 [&] {
                   refine_start(0);
                   files = surfaces.refine(refined[0].second, options.iterations);
                   files_distance = surfaces.distance(files);
                   for (size_t i = 2; i < rotations.size(); i += 2) refine_start(i);
                 });
  out.starts = static_cast<int>(refined.size());
  // The best few (and every start within the tie of the best) on all samples.
  std::stable_sort(refined.begin(), refined.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  const double tie = 1 + options.tie;
  size_t keep = std::min<size_t>(refined.size(), 4);
  while (keep < refined.size() && refined[keep].first <= refined[0].first * tie) ++keep;
  refined.resize(keep);
  auto refine_fine = [&](size_t from) {
    for (size_t i = from; i < refined.size(); i += 2) {
      refined[i].second = surfaces.refine(refined[i].second, options.iterations);
      refined[i].first = surfaces.distance(refined[i].second);
    }
  };
  on_two_threads([&] { refine_fine(0); }, [&] { refine_fine(1); });
  double best = files_distance;
  for (const auto& [d, p] : refined) best = std::min(best, d);
  double best_angle = std::numeric_limits<double>::infinity();
  if (out.distance_before <= best * (1 + options.keep_files)) {
    // The files lie on each other already: nothing to move.
    best_angle = 0;
    out.placement = Placement{};
    out.distance_after = out.distance_before;
  } else if (files_distance <= best * (1 + options.keep_files)) {
    best_angle = angle_degrees(files.rotation);
    out.placement = files;
    out.distance_after = files_distance;
  } else {
    for (const auto& [d, p] : refined) {
      if (d > best * tie) continue;
      const double angle = angle_degrees(p.rotation);
      if (angle < best_angle) {
        best_angle = angle;
        out.placement = p;
        out.distance_after = d;
      }
    }
  }
  out.rotation_degrees = best_angle;
  return out;
}

}  // namespace mm
