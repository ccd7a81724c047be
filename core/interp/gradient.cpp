#include "core/interp/gradient.h"

#include <Eigen/SVD>
#include <Eigen/SparseCholesky>

#include <cmath>
#include <thread>

#include "core/base/error.h"
#include "core/mesh/mesh.h"

namespace mm {

struct GradientMorph::Solver {
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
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

// Best rotation taking the centred points p onto q (Kabsch); identity when the points span no
// plane at either end (a null component collapsed to its attachment).
Eigen::Matrix3d best_rotation(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q) {
  if (p.size() < 3) return Eigen::Matrix3d::Identity();
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), cq = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < p.size(); ++i) cp += p[i], cq += q[i];
  cp /= static_cast<double>(p.size());
  cq /= static_cast<double>(q.size());
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  double sp = 0, sq = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    h += (p[i] - cp) * (q[i] - cq).transpose();
    sp += (p[i] - cp).squaredNorm();
    sq += (q[i] - cq).squaredNorm();
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  if (!(sp > 0 && sq > 0) || s(1) < 1e-9 * std::sqrt(sp * sq)) return Eigen::Matrix3d::Identity();
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  d(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
  return svd.matrixV() * d * svd.matrixU().transpose();
}

}  // namespace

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
  for (int c = 0; c < components; ++c) component_rotation_[c] = Eigen::Quaterniond(best_rotation(ps[c], qs[c])).normalized();

  relative_.resize(faces_.size());
  stretch_.resize(faces_.size());
  linear_.assign(faces_.size(), 0);
  weight_.resize(faces_.size());
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(faces_.size() * 12);
  auto add = [&](int i, int j, double w) {  // w (e_i - e_j)(e_i - e_j)^T, vertex 0 held (left out)
    if (i > 0) entries.emplace_back(i - 1, i - 1, w);
    if (j > 0) entries.emplace_back(j - 1, j - 1, w);
    if (i > 0 && j > 0) {
      entries.emplace_back(i - 1, j - 1, -w);
      entries.emplace_back(j - 1, i - 1, -w);
    }
  };
  for (size_t fi = 0; fi < faces_.size(); ++fi) {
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
    const Eigen::Matrix3d a = mt * ms.inverse();
    Eigen::JacobiSVD<Eigen::Matrix3d> svd(a, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d u = svd.matrixU();
    if ((u * svd.matrixV().transpose()).determinant() < 0) u.col(2) = -u.col(2);  // a proper rotation
    const Eigen::Matrix3d r = u * svd.matrixV().transpose();
    stretch_[fi] = r.transpose() * a;  // symmetric up to rounding
    relative_[fi] = Eigen::Quaterniond(component_rotation_[face_component_[fi]].toRotationMatrix().transpose() * r).normalized();
  }
  Eigen::SparseMatrix<double> l(static_cast<Eigen::Index>(n_ - 1), static_cast<Eigen::Index>(n_ - 1));
  l.setFromTriplets(entries.begin(), entries.end());
  solver_->ldlt.compute(l);
  if (solver_->ldlt.info() != Eigen::Success)
    throw Error("gradient interpolation: the meta-mesh's system cannot be factorised (is the meta-mesh in several pieces?)");
}

GradientMorph::~GradientMorph() = default;
GradientMorph::GradientMorph(GradientMorph&&) noexcept = default;
GradientMorph& GradientMorph::operator=(GradientMorph&&) noexcept = default;

void GradientMorph::evaluate(double t, std::span<Eigen::Vector3d> out) const {
  if (out.size() != n_) throw Error(cat("gradient interpolation: ", out.size(), " positions for ", n_, " vertices"));
  const Eigen::Quaterniond identity = Eigen::Quaterniond::Identity();
  std::vector<Eigen::Matrix3d> turn(component_rotation_.size());
  for (size_t c = 0; c < turn.size(); ++c) turn[c] = identity.slerp(t, component_rotation_[c]).toRotationMatrix();
  Eigen::MatrixXd b = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n_ - 1), 3);
  const Eigen::Matrix3d id = Eigen::Matrix3d::Identity();
  for (size_t fi = 0; fi < faces_.size(); ++fi) {
    const auto& f = faces_[fi];
    Eigen::Matrix3d a;
    if (!linear_[fi])
      a = turn[face_component_[fi]] * identity.slerp(t, relative_[fi]).toRotationMatrix() * ((1.0 - t) * id + t * stretch_[fi]);
    for (int k = 0; k < 3; ++k) {
      const int i = f[k], j = f[(k + 1) % 3];
      const Eigen::Vector3d d = linear_[fi] ? Eigen::Vector3d((1.0 - t) * (source_[j] - source_[i]) + t * (target_[j] - target_[i]))
                                            : Eigen::Vector3d(a * (source_[j] - source_[i]));
      const double w = weight_[fi][k];
      if (j > 0) b.row(j - 1) += w * d.transpose();
      if (i > 0) b.row(i - 1) -= w * d.transpose();
    }
  }
  // One back-substitution per coordinate, z on a second thread.
  Eigen::VectorXd z;
  std::thread second([&] { z = solver_->ldlt.solve(b.col(2)); });
  const Eigen::VectorXd x = solver_->ldlt.solve(b.col(0)), y = solver_->ldlt.solve(b.col(1));
  second.join();
  out[0] = Eigen::Vector3d::Zero();
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (size_t v = 1; v < n_; ++v) {
    out[v] = Eigen::Vector3d(x(v - 1), y(v - 1), z(v - 1));
    centroid += out[v];
  }
  centroid /= static_cast<double>(n_);
  const Eigen::Vector3d shift = (1.0 - t) * source_centroid_ + t * target_centroid_ - centroid;
  for (auto& p : out) p += shift;
}

}  // namespace mm
