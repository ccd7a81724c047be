// The best similarity between corresponding point sets (Kabsch with weights): the rotation R, the
// uniform scale s and the centroids cp, cq with q ~ cq + s R (p - cp). Used by the gradient method
// (each component's rotation as a whole, issue 17) and by orient_bones_by_map (a component pair's
// map as a whole).
#pragma once

#include <Eigen/Core>
#include <vector>

namespace mm {

struct Similarity {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  double scale = 1;
  Eigen::Vector3d source_centroid = Eigen::Vector3d::Zero(), target_centroid = Eigen::Vector3d::Zero();
  // False when the points span no plane at either end (fewer than 3, a null component collapsed to
  // its attachment): the rotation is then the identity.
  bool spans_plane = false;
};

// `weights` empty: every point weighs 1.
Similarity best_similarity(const std::vector<Eigen::Vector3d>& p, const std::vector<Eigen::Vector3d>& q,
                           const std::vector<double>& weights = {});

}  // namespace mm
