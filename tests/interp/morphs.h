// Morphs between meshes of the same connectivity, for the interpolation tests and the benchmark: a
// straight tube into a bent one (Fig 5.9's fold-over at a bend), a mesh into a rotated copy of itself
// (Fig 5.11's orientation experiment).
#pragma once

#include <cmath>
#include <memory>

#include "core/interp/evaluator.h"
#include "core/skeleton/meta_skeleton.h"
#include "core/skeleton/morph.h"
#include "tests/skeleton/fixtures.h"

namespace mm::test {

// A default-constructed SkeletonSpec. (A `= {}` default argument of this type leaves std::map's
// constructor unemitted under clang 14 with -O2 and the sanitizers: an undefined reference at link.)
inline const SkeletonSpec& no_skeleton_spec() {
  static const SkeletonSpec spec;
  return spec;
}

struct SameConnectivityMorph {
  Decomposition source, target;
  global::CommonGraph graph;
  MetaMesh mesh;
  MetaSkeleton skeleton;

  SameConnectivityMorph(Decomposition s, Decomposition t, const SkeletonSpec& spec = no_skeleton_spec())
      : source(std::move(s)), target(std::move(t)), graph(pair_by_name(source, target)),
        mesh(same_connectivity_meta_mesh(source, target, graph)), skeleton(build_meta_skeleton(source, target, graph, spec)) {}

  SkeletonMorph morph(const KeyframeSpec& keys = {}, SkeletonMorphOptions options = {}) const {
    return SkeletonMorph(skeleton, keys, options);
  }
  FrameEvaluator evaluator(const InterpolationSettings& settings, const KeyframeSpec& keys = {}, int threads = 2) const {
    return FrameEvaluator(mesh, morph(keys, {settings.translation, settings.rotation}), settings, keys, threads);
  }
  int bone(const std::string& name) const { return *skeleton.find(BoneRef{{name}, {name}}); }
};

// A straight tube (radius r, length 3 along z, components bottom / middle / top split at z = -0.5,
// 0.5) into the same tube bent by `angle` about the x axis along an elbow [z0, z0 + arc]; with
// `slide` != 1 the top's vertices are also redistributed along its length (z -> 0.5 + u^slide), so
// that they slide along the bone during the morph (Fig 5.8).
inline SameConnectivityMorph bent_tube(double r, double angle, double z0 = 0.5, double arc = 1.0, double slide = 1.0,
                                       int stacks = 90, int segments = 24) {
  auto src = tube(stacks, segments, r, 3.0);
  auto tgt = same_labels(src, transformed(src.mesh(), [=](const Eigen::Vector3d& p) {
                           Eigen::Vector3d q = p;
                           if (slide != 1.0 && q.z() > 0.5) q.z() = 0.5 + std::pow(q.z() - 0.5, slide);
                           return bend(q, z0, arc, angle);
                         }));
  return SameConnectivityMorph(std::move(src), std::move(tgt));
}

// A decomposed mesh into a copy rotated by `degrees` about the vertical (y) axis through the origin.
inline SameConnectivityMorph rotated_copy(const Decomposition& d, double degrees) {
  const Eigen::Matrix3d r = Eigen::AngleAxisd(degrees * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  auto s = same_labels(d, std::make_shared<TriMesh>(d.mesh()));
  auto t = same_labels(d, transformed(d.mesh(), [&](const Eigen::Vector3d& p) { return Eigen::Vector3d(r * p); }));
  return SameConnectivityMorph(std::move(s), std::move(t));
}

}  // namespace mm::test
