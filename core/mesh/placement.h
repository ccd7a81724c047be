// Where a mesh is placed in the morph's space (issue 18, item 1): a similarity x -> s R x + t from the
// coordinates of its file. The project keeps it beside the mesh (never baked into the file); the
// target's placement is what the automatic alignment (core/align/align.h) computes. Decomposition
// edits that carry geometry (a cut's plane and seed) and nothing else stay in the file's coordinates,
// so that a change of placement never changes the components.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mm {

struct Placement {
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();  // unit (the project checks it)
  double scale = 1;                                              // > 0
  Eigen::Vector3d translation = Eigen::Vector3d::Zero();

  bool is_identity() const {
    return rotation.w() == 1 && rotation.vec().isZero(0) && scale == 1 && translation.isZero(0);
  }
  // s R, the linear part.
  Eigen::Matrix3d linear() const { return scale * rotation.normalized().toRotationMatrix(); }
  // File coordinates -> placed.
  Eigen::Vector3d apply(const Eigen::Vector3d& p) const { return linear() * p + translation; }
  // A direction (a plane's normal): rotated only.
  Eigen::Vector3d apply_direction(const Eigen::Vector3d& d) const { return rotation.normalized() * d; }
  // Placed coordinates -> file.
  Eigen::Vector3d unapply(const Eigen::Vector3d& p) const {
    return rotation.normalized().conjugate() * (p - translation) / scale;
  }
  Eigen::Vector3d unapply_direction(const Eigen::Vector3d& d) const { return rotation.normalized().conjugate() * d; }
  bool operator==(const Placement& o) const {
    return rotation.coeffs() == o.rotation.coeffs() && scale == o.scale && translation == o.translation;
  }
};

}  // namespace mm
