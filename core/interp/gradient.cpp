#include "core/interp/gradient.h"

#include <Eigen/SVD>
#include <Eigen/SparseCholesky>

#include <algorithm>
#include <cmath>
#include <queue>
#include <thread>

#include "core/base/error.h"
#include "core/interp/fit.h"
#include "core/mesh/mesh.h"

namespace mm {

// The factorisation P A P^T = L D L^T of Eigen's SimplicialLDLT, kept as plain arrays so that a
// frame solves for x, y and z in one pass over L (the solve is bound by reading L, and three
// separate back-substitutions read it three times).
struct GradientMorph::Solver {
  std::vector<int> permutation, inverse;  // Eigen's permutationP() and permutationPinv() indices
  std::vector<int> column_start, row;     // L strictly below its unit diagonal, by column
  std::vector<double> value;
  std::vector<double> inverse_d;  // 1 / D

  // x = A^-1 b, for the three coordinates at once; `work` is scratch of b's size.
  void solve(const std::vector<Eigen::Vector3d>& b, std::vector<Eigen::Vector3d>& work,
             std::vector<Eigen::Vector3d>& x) const {
    const size_t m = b.size();
    for (size_t i = 0; i < m; ++i) work[permutation[i]] = b[i];
    for (size_t j = 0; j < m; ++j) {  // L y = P b
      const Eigen::Vector3d yj = work[j];
      for (int k = column_start[j]; k < column_start[j + 1]; ++k) work[row[k]] -= value[k] * yj;
    }
    for (size_t j = 0; j < m; ++j) work[j] *= inverse_d[j];
    for (size_t j = m; j-- > 0;) {  // L^T z = D^-1 y
      Eigen::Vector3d acc = work[j];
      for (int k = column_start[j]; k < column_start[j + 1]; ++k) acc -= value[k] * work[row[k]];
      work[j] = acc;
    }
    for (size_t i = 0; i < m; ++i) x[inverse[i]] = work[i];
  }
};

namespace {

// The triangle's frame: its two edges from corner 0 and its normal scaled to the square root of
// twice its area (so that the map of the normal scales like the map of the edges).
Eigen::Matrix3d triangle_frame(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c,
                               double& doubled_area) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, n = e1.cross(e2);
  doubled_area = n.norm();
  Eigen::Matrix3d m;
  m.col(0) = e1;
  m.col(1) = e2;
  m.col(2) = doubled_area > 0 ? Eigen::Vector3d(n / std::sqrt(doubled_area)) : Eigen::Vector3d::Zero();
  return m;
}

}  // namespace

// A rotation by angle θ about axis a is also one by θ - 2π about a: the same end, reached the other
// way round. Interpolating each triangle's relative rotation the shorter way breaks a mesh wherever
// neighbours turn by nearly 180 degrees and fall on different sides. Faces are settled from the
// calmest out (a priority queue on the angle, growing through edge neighbours of the same
// meta-component), each taking the branch closer to the mean of its settled neighbours. Only turns
// over 90 degrees are candidates for the other branch: near a full turn the shorter way is a small
// rotation whose axis need not be the neighbours' (a twist of 360 degrees plus a small tilt is a
// small tilt), so there the longer way would be a full turn about a stray axis.
void GradientMorph::cohere_turns(const TriMesh& mesh, const std::vector<double>& angle) {
  const size_t nf = faces_.size();
  // Per face, its edge neighbours (-1 across a boundary); faces_ is in the mesh's face order.
  std::vector<std::array<int, 3>> neighbours(nf, {-1, -1, -1});
  for (auto fh : mesh.faces()) {
    int k = 0;
    for (auto h : mesh.fh_range(fh)) neighbours[fh.idx()][k++] = mesh.opposite_face_handle(h).idx();
  }
  std::vector<char> settled(nf, 0);
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> queue;
  std::vector<int> order(nf);
  for (size_t f = 0; f < nf; ++f) order[f] = static_cast<int>(f);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return angle[a] < angle[b]; });
  auto same = [&](int f, int g) { return g >= 0 && !linear_[g] && face_component_[g] == face_component_[f]; };
  for (int seed : order) {
    if (settled[seed] || linear_[seed]) continue;
    settled[seed] = 1;
    for (int g : neighbours[seed])
      if (same(seed, g) && !settled[g]) queue.push({angle[g], g});
    while (!queue.empty()) {
      const int f = queue.top().second;
      queue.pop();
      if (settled[f]) continue;
      settled[f] = 1;
      Eigen::Vector3d near = Eigen::Vector3d::Zero();
      int count = 0;
      for (int g : neighbours[f])
        if (same(f, g) && settled[g]) near += relative_[g], ++count;
      const Eigen::Vector3d w = relative_[f];
      const double theta = w.norm();
      if (count > 0 && theta > M_PI / 2) {
        near /= count;
        const Eigen::Vector3d other = (theta - 2 * M_PI) / theta * w;
        if ((other - near).squaredNorm() < (w - near).squaredNorm()) relative_[f] = other;
      }
      for (int g : neighbours[f])
        if (same(f, g) && !settled[g]) queue.push({angle[g], g});
    }
  }
}

GradientMorph::GradientMorph(const MetaMesh& mesh) : n_(mesh.n_vertices()), solver_(std::make_unique<Solver>()) {
  if (mesh.source_position.size() != n_ || mesh.target_position.size() != n_ || mesh.face_component.size() != mesh.n_faces())
    throw Error(cat("gradient interpolation: the meta-mesh's ", n_, " vertices and ", mesh.n_faces(),
                    " faces do not match its position and component arrays"));
  if (n_ < 3) throw Error("gradient interpolation: the meta-mesh has fewer than 3 vertices");
  source_ = mesh.source_position;
  target_ = mesh.target_position;
  faces_ = triangle_indices(mesh.mesh);
  face_component_ = mesh.face_component;
  source_centroid_ = target_centroid_ = Eigen::Vector3d::Zero();
  for (size_t v = 0; v < n_; ++v) source_centroid_ += source_[v], target_centroid_ += target_[v];
  source_centroid_ /= static_cast<double>(n_);
  target_centroid_ /= static_cast<double>(n_);

  // Edge scale for the weights and the degeneracy test.
  double total = 0;
  for (const auto& f : faces_)
    for (int k = 0; k < 3; ++k) total += (source_[f[(k + 1) % 3]] - source_[f[k]]).norm() + (target_[f[(k + 1) % 3]] - target_[f[k]]).norm();
  const double mean_edge = faces_.empty() ? 1.0 : total / (6.0 * static_cast<double>(faces_.size()));
  const double min_length = 1e-3 * mean_edge;
  const double min_doubled_area = 1e-8 * mean_edge * mean_edge;

  // C_c per meta-component, from the component's vertices.
  int components = 0;
  for (int c : face_component_) components = std::max(components, c + 1);
  std::vector<std::vector<Eigen::Vector3d>> ps(components), qs(components);
  {
    std::vector<int> seen(n_, -1);
    for (size_t fi = 0; fi < faces_.size(); ++fi)
      for (int v : faces_[fi]) {
        const int c = face_component_[fi];
        if (seen[v] == c) continue;
        seen[v] = c;
        ps[c].push_back(source_[v]);
        qs[c].push_back(target_[v]);
      }
  }
  component_rotation_.resize(components);
  for (int c = 0; c < components; ++c) component_rotation_[c] = Eigen::Quaterniond(best_similarity(ps[c], qs[c]).rotation).normalized();

  const size_t nf = faces_.size();
  relative_.assign(nf, Eigen::Vector3d::Zero());
  stretch_.resize(nf);
  linear_.assign(nf, 0);
  weight_.resize(nf);
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(nf * 12);
  auto add = [&](int i, int j, double w) {  // w (e_i - e_j)(e_i - e_j)^T, vertex 0 held (left out)
    if (i > 0) entries.emplace_back(i - 1, i - 1, w);
    if (j > 0) entries.emplace_back(j - 1, j - 1, w);
    if (i > 0 && j > 0) {
      entries.emplace_back(i - 1, j - 1, -w);
      entries.emplace_back(j - 1, i - 1, -w);
    }
  };
  std::vector<double> angle(nf, 0);  // of the relative rotations, for cohere_turns
  for (size_t fi = 0; fi < nf; ++fi) {
    const auto& f = faces_[fi];
    double as = 0, at = 0;
    const Eigen::Matrix3d ms = triangle_frame(source_[f[0]], source_[f[1]], source_[f[2]], as);
    const Eigen::Matrix3d mt = triangle_frame(target_[f[0]], target_[f[1]], target_[f[2]], at);
    for (int k = 0; k < 3; ++k) {
      const int i = f[k], j = f[(k + 1) % 3];
      const double l = std::max(min_length, 0.5 * ((source_[j] - source_[i]).norm() + (target_[j] - target_[i]).norm()));
      weight_[fi][k] = 1.0 / (l * l);
      add(i, j, weight_[fi][k]);
    }
    if (as < min_doubled_area || at < min_doubled_area) {
      linear_[fi] = 1;
      ++linear_triangles_;
      continue;
    }
    // Polar decomposition A_f = R_f S_f, and the relative rotation C_c^T R_f as a rotation vector
    // (cohere_turns then picks its branch).
    const Eigen::Matrix3d a = mt * ms.inverse();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d u = svd.matrixU();
    if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) = -u.col(2);  // a proper rotation
    const Eigen::Matrix3d r = u * svd.matrixV().transpose();
    stretch_[fi] = r.transpose() * a;  // symmetric up to rounding
    const Eigen::AngleAxisd aa(component_rotation_[face_component_[fi]].toRotationMatrix().transpose() * r);
    relative_[fi] = aa.angle() * aa.axis();
    angle[fi] = aa.angle();
  }
  cohere_turns(mesh.mesh, angle);
  Eigen::SparseMatrix<double> l(static_cast<Eigen::Index>(n_ - 1), static_cast<Eigen::Index>(n_ - 1));
  l.setFromTriplets(entries.begin(), entries.end());
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(l);
  if (ldlt.info() != Eigen::Success)
    throw Error("gradient interpolation: the meta-mesh's system cannot be factorised (is the meta-mesh in several pieces?)");
  Solver& solver = *solver_;
  const Eigen::Index m = l.rows();
  const auto& p = ldlt.permutationP().indices();
  const auto& q = ldlt.permutationPinv().indices();
  solver.permutation.assign(p.data(), p.data() + m);
  solver.inverse.assign(q.data(), q.data() + m);
  const auto l_view = ldlt.matrixL();
  const Eigen::SparseMatrix<double>& lower = l_view.nestedExpression();
  solver.row.reserve(static_cast<size_t>(lower.nonZeros()));
  solver.value.reserve(static_cast<size_t>(lower.nonZeros()));
  solver.column_start.reserve(static_cast<size_t>(m) + 1);
  solver.column_start.assign(1, 0);
  const int* outer = lower.outerIndexPtr();
  const int* inner = lower.innerIndexPtr();
  const int* count = lower.innerNonZeroPtr();  // null when compressed
  const double* values = lower.valuePtr();
  for (Eigen::Index j = 0; j < m; ++j) {
    const int end = count ? outer[j] + count[j] : outer[j + 1];
    for (int k = outer[j]; k < end; ++k)
      if (inner[k] > j) {  // the unit diagonal is implied
        solver.row.push_back(inner[k]);
        solver.value.push_back(values[k]);
      }
    solver.column_start.push_back(static_cast<int>(solver.row.size()));
  }
  solver.inverse_d.resize(m);
  for (Eigen::Index j = 0; j < m; ++j) solver.inverse_d[j] = 1.0 / ldlt.vectorD()(j);
}

double GradientMorph::component_turn_degrees(size_t c) const {
  return Eigen::AngleAxisd(component_rotation_.at(c)).angle() * 180.0 / M_PI;
}

GradientMorph::~GradientMorph() = default;
GradientMorph::GradientMorph(GradientMorph&&) noexcept = default;
GradientMorph& GradientMorph::operator=(GradientMorph&&) noexcept = default;

void GradientMorph::evaluate(double t, std::span<Eigen::Vector3d> out, std::span<const double> component_frames,
                             std::span<const Eigen::Matrix3d> component_turns) const {
  if (out.size() != n_) throw Error(cat("gradient interpolation: ", out.size(), " positions for ", n_, " vertices"));
  const size_t components = component_rotation_.size();
  if ((!component_frames.empty() && component_frames.size() < components) ||
      (!component_turns.empty() && component_turns.size() < components))
    throw Error(cat("gradient interpolation: ", component_frames.size(), " frames and ", component_turns.size(),
                    " turns for ", components, " meta-components"));
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  std::vector<double> at(components, t);  // each component's frame
  if (!component_frames.empty()) std::copy(component_frames.begin(), component_frames.begin() + components, at.begin());
  std::vector<Eigen::Matrix3d> turn(components);  // D_c C_c(t)
  for (size_t c = 0; c < components; ++c) {
    turn[c] = identity.slerp(at[c], component_rotation_[c]).toRotationMatrix();
    if (!component_turns.empty()) turn[c] = component_turns[c] * turn[c];
  }
  // The right-hand side, the faces split between two threads, each into its own sum.
  const size_t m = n_ - 1;
  std::vector<Eigen::Vector3d> b(m, Eigen::Vector3d::Zero()), other(m, Eigen::Vector3d::Zero());
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  auto gather = [&](size_t begin, size_t end, std::vector<Eigen::Vector3d>& sum) {
    for (size_t fi = begin; fi < end; ++fi) {
      const auto& f = faces_[fi];
      const double ft = at[face_component_[fi]];  // the face's component's frame
      Eigen::Matrix3d a;
      if (!linear_[fi]) {
        const double angle = relative_[fi].norm();
        const Eigen::Matrix3d own =
            angle > 0 ? Eigen::AngleAxisd(ft * angle, relative_[fi] / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
        a = turn[face_component_[fi]] * own * ((1.0 - ft) * id + ft * stretch_[fi]);
      }
      for (int k = 0; k < 3; ++k) {
        const int i = f[k], j = f[(k + 1) % 3];
        Eigen::Vector3d d;
        if (!linear_[fi])
          d = a * (source_[j] - source_[i]);
        else if (component_turns.empty())
          d = (1.0 - ft) * (source_[j] - source_[i]) + ft * (target_[j] - target_[i]);
        else
          d = component_turns[face_component_[fi]] * ((1.0 - ft) * (source_[j] - source_[i]) + ft * (target_[j] - target_[i]));
        const Eigen::Vector3d wd = weight_[fi][k] * d;
        if (j > 0) sum[j - 1] += wd;
        if (i > 0) sum[i - 1] -= wd;
      }
    }
  };
  const size_t half = faces_.size() / 2;
  std::thread second([&] { gather(half, faces_.size(), other); });
  gather(0, half, b);
  second.join();
  for (size_t i = 0; i < m; ++i) b[i] += other[i];
  // One pass of the factorisation for the three coordinates (`other` is its scratch).
  std::vector<Eigen::Vector3d> x(m);
  solver_->solve(b, other, x);
  out[0] = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t v = 1; v < n_; ++v) {
    out[v] = x[v - 1];
    centroid += out[v];
  }
  centroid /= static_cast<double>(n_);
  const Eigen::Vector3d shift = (1.0 - t) * source_centroid_ + t * target_centroid_ - centroid;
  for (auto& p : out) p += shift;
}

}  // namespace mm
