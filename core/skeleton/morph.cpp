#include "core/skeleton/morph.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/base/error.h"

namespace mm {

namespace {

const Eigen::Vector3d kX = Eigen::Vector3d::UnitX();
const Eigen::Vector3d kZ = Eigen::Vector3d::UnitZ();

// The first segment direction of a bone with length, if any.
std::optional<Eigen::Vector3d> first_direction(const Bone& bone, double eps) {
  for (size_t j = 0; j < bone.segments(); ++j) {
    const Eigen::Vector3d d = bone.points[j + 1] - bone.points[j];
    if (d.norm() > eps) return d.normalized();
  }
  return std::nullopt;
}

// The anchor's first frame at both ends (see the header): the minimum rotation from the world X axis
// at frame 0, that frame turned by the minimum rotation between the two first segments at frame 1.
std::array<Eigen::Quaterniond, 2> anchor_frames(const MetaSkeleton& ms, double eps) {
  const auto& mb = ms.bones[ms.traversal.anchor];
  std::array<std::optional<Eigen::Vector3d>, 2> x = {first_direction(mb.bones[0], eps), first_direction(mb.bones[1], eps)};
  if (!x[0] && !x[1]) return {Eigen::Quaterniond::Identity(), Eigen::Quaterniond::Identity()};
  if (!x[0]) x[0] = x[1];
  if (!x[1]) x[1] = x[0];
  const Eigen::Quaterniond f0 = minimum_rotation(kX, *x[0], kZ);
  return {f0, (minimum_rotation(*x[0], *x[1], f0 * kZ) * f0).normalized()};
}

}  // namespace

std::array<SkeletonParameters, 2> parameterize(const MetaSkeleton& ms, std::span<const double> end_rolls) {
  const size_t n = ms.bones.size();
  MM_ASSERT(end_rolls.empty() || end_rolls.size() == n, end_rolls.size(), " rolls for ", n, " bones");
  std::array<SkeletonParameters, 2> params;
  if (n == 0) return params;
  params[0].resize(n);
  params[1].resize(n);
  // The scale below which a segment has no direction.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& mb : ms.bones)
    for (const auto& bone : mb.bones)
      for (const auto& p : bone.points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
  const double eps = 1e-10 * std::max((hi - lo).norm(), 1e-300);
  // The reconstructed last frame and point of each bone at each end, so that every parameter is
  // measured from what the traversal will rebuild (no drift along long chains).
  std::array<std::vector<Eigen::Quaterniond>, 2> last_frame;
  std::array<std::vector<Eigen::Vector3d>, 2> last_point;
  for (int e = 0; e < 2; ++e) {
    last_frame[e].assign(n, Eigen::Quaterniond::Identity());
    last_point[e].assign(n, Eigen::Vector3d::Zero());
  }
  const auto anchor = anchor_frames(ms, eps);
  for (int b : ms.traversal.order) {
    const MetaBone& mb = ms.bones[b];
    const size_t m = mb.segments();
    MM_ASSERT(m >= 1, "meta-bone ", b, " has no segment");
    std::array<Eigen::Quaterniond, 2> frame;
    std::array<Eigen::Vector3d, 2> point;
    for (int e = 0; e < 2; ++e) {
      auto& p = params[e][b];
      p.segment_rotations.assign(m, Eigen::Quaterniond::Identity());
      p.lengths.assign(m, 0.0);
    }
    if (b == ms.traversal.anchor) {
      for (int e = 0; e < 2; ++e) {
        params[e][b].translation = mb.bones[e].points.front();
        params[e][b].rotation = anchor[e];
        frame[e] = anchor[e];
        point[e] = mb.bones[e].points.front();
      }
    } else {
      const int r = ms.traversal.reference[b];
      std::array<std::optional<Eigen::Quaterniond>, 2> q;
      for (int e = 0; e < 2; ++e) {
        const Eigen::Matrix3d rr = last_frame[e][r].toRotationMatrix();
        params[e][b].translation = rr.transpose() * (mb.bones[e].points.front() - last_point[e][r]);
        point[e] = last_point[e][r] + rr * params[e][b].translation;
        const Eigen::Vector3d d = mb.bones[e].points[1] - mb.bones[e].points[0];
        if (d.norm() > eps) q[e] = minimum_rotation(kX, rr.transpose() * d.normalized(), kZ);
      }
      for (int e = 0; e < 2; ++e) {
        const Eigen::Quaterniond rot = q[e] ? *q[e] : q[1 - e] ? *q[1 - e] : Eigen::Quaterniond::Identity();
        params[e][b].rotation = rot;
        frame[e] = (last_frame[e][r] * rot).normalized();
      }
    }
    for (size_t j = 0; j < m; ++j) {
      std::array<std::optional<Eigen::Quaterniond>, 2> q;
      std::array<double, 2> len{};
      for (int e = 0; e < 2; ++e) {
        const Eigen::Vector3d d = mb.bones[e].points[j + 1] - mb.bones[e].points[j];
        len[e] = d.norm();
        if (j > 0 && len[e] > eps)
          q[e] = minimum_rotation(kX, frame[e].toRotationMatrix().transpose() * d.normalized(), kZ);
      }
      for (int e = 0; e < 2; ++e) {
        if (j > 0) {
          const Eigen::Quaterniond rot = q[e] ? *q[e] : q[1 - e] ? *q[1 - e] : Eigen::Quaterniond::Identity();
          params[e][b].segment_rotations[j] = rot;
          frame[e] = (frame[e] * rot).normalized();
        }
        params[e][b].lengths[j] = len[e];
        point[e] += len[e] * (frame[e] * kX);
      }
    }
    for (int e = 0; e < 2; ++e) {
      last_frame[e][b] = frame[e];
      last_point[e][b] = point[e];
    }
  }
  if (end_rolls.empty() || std::all_of(end_rolls.begin(), end_rolls.end(), [](double r) { return r == 0.0; })) return params;
  // Rolls at frame 1: every segment frame of bone b turned about its own X axis by end_rolls[b]
  // (absolute: a bone's roll does not depend on its reference's), then the parameters measured anew
  // between the turned frames. Skeletal vertices do not move.
  SkeletonPose pose;
  build_pose(ms.traversal, params[1], pose);
  std::vector<std::vector<Eigen::Quaterniond>> frames(n);
  for (size_t b = 0; b < n; ++b) {
    const auto& bp = params[1][b];
    const Eigen::Quaterniond turn(Eigen::AngleAxisd(end_rolls[b], kX));
    frames[b].resize(bp.lengths.size());
    for (size_t j = 0; j < bp.lengths.size(); ++j) frames[b][j] = (Eigen::Quaterniond(pose.bones[b].frames[j]) * turn).normalized();
  }
  for (int b : ms.traversal.order) {
    auto& bp = params[1][b];
    if (b == ms.traversal.anchor) {
      bp.rotation = frames[b][0];
    } else {
      const int r = ms.traversal.reference[b];
      const Eigen::Quaterniond ref = frames[r].back();
      bp.rotation = (ref.conjugate() * frames[b][0]).normalized();
      bp.translation = ref.toRotationMatrix().transpose() * (pose.bones[b].points.front() - pose.bones[r].points.back());
    }
    for (size_t j = 1; j < bp.lengths.size(); ++j) bp.segment_rotations[j] = (frames[b][j - 1].conjugate() * frames[b][j]).normalized();
  }
  return params;
}

void build_pose(const Traversal& traversal, const SkeletonParameters& params, SkeletonPose& out) {
  const size_t n = params.size();
  if (out.bones.size() != n) out.bones.resize(n);
  for (int b : traversal.order) {
    const BoneParameters& p = params[b];
    BonePose& pose = out.bones[b];
    const size_t m = p.lengths.size();
    pose.points.resize(m + 1);
    pose.frames.resize(m);
    pose.cumulative.resize(m + 1);
    Eigen::Quaterniond frame;
    if (b == traversal.anchor) {
      pose.points[0] = p.translation;
      frame = p.rotation;
    } else {
      const int r = traversal.reference[b];
      const BonePose& ref = out.bones[r];
      pose.points[0] = ref.points.back() + ref.frames.back() * p.translation;
      frame = (ref.last_rotation * p.rotation).normalized();
    }
    pose.cumulative[0] = 0;
    for (size_t j = 0; j < m; ++j) {
      if (j > 0) frame = (frame * p.segment_rotations[j]).normalized();
      pose.frames[j] = frame.toRotationMatrix();
      pose.points[j + 1] = pose.points[j] + p.lengths[j] * pose.frames[j].col(0);
      pose.cumulative[j + 1] = pose.cumulative[j] + p.lengths[j];
    }
    pose.last_rotation = frame;
  }
}

SkeletonMorph SkeletonMorph::with_end_rolls(std::vector<double> end_rolls) const {
  return SkeletonMorph(skeleton_, keyframes_, options_, std::move(end_rolls));
}

SkeletonMorph SkeletonMorph::with_keyframes(const KeyframeSpec& keyframes) const {
  return SkeletonMorph(skeleton_, keyframes, options_, end_rolls_);
}

SkeletonMorph::SkeletonMorph(MetaSkeleton skeleton, const KeyframeSpec& keyframes, SkeletonMorphOptions options,
                             std::vector<double> end_rolls)
    : skeleton_(std::move(skeleton)), keyframes_(keyframes), options_(options), end_rolls_(std::move(end_rolls)),
      warnings_(skeleton_.warnings) {
  const auto ends = parameterize(skeleton_, end_rolls_);
  const size_t n = skeleton_.bones.size();
  std::vector<std::vector<const BoneKeyframe*>> keys(n);
  for (const auto& k : keyframes.bones) {
    auto b = skeleton_.find(k.bone);
    if (!b) {
      warnings_.push_back(cat("the keyframe of meta-bone ", describe(k.bone), " at frame ", k.frame,
                              " is ignored: the correspondence has no such meta-bone"));
      continue;
    }
    if (k.segments && k.segments->size() != skeleton_.bones[*b].segments())
      warnings_.push_back(cat("the segments of the keyframe of meta-bone ", describe(k.bone), " at frame ", k.frame,
                              " are ignored: it lists ", k.segments->size(), " segments, the meta-bone has ",
                              skeleton_.bones[*b].segments()));
    keys[*b].push_back(&k);
  }
  tracks_.resize(n);
  for (size_t b = 0; b < n; ++b) {
    auto& list = keys[b];
    std::sort(list.begin(), list.end(), [](const BoneKeyframe* x, const BoneKeyframe* y) { return x->frame < y->frame; });
    const size_t m = skeleton_.bones[b].segments();
    const BoneParameters& p0 = ends[0][b];
    const BoneParameters& p1 = ends[1][b];
    Track& track = tracks_[b];
    {
      std::vector<double> t{0.0};
      std::vector<Eigen::Vector3d> v{p0.translation};
      for (const auto* k : list)
        if (k->translation) {
          t.push_back(k->frame);
          v.push_back(*k->translation);
        }
      t.push_back(1.0);
      v.push_back(p1.translation);
      track.translation = VectorCurve(std::move(t), std::move(v), options.translation);
    }
    {
      std::vector<double> t{0.0};
      std::vector<Eigen::Quaterniond> v{p0.rotation};
      for (const auto* k : list)
        if (k->rotation) {
          t.push_back(k->frame);
          v.push_back(*k->rotation);
        }
      t.push_back(1.0);
      v.push_back(p1.rotation);
      track.rotation = RotationCurve(std::move(t), std::move(v), options.rotation);
    }
    track.segment_rotations.resize(m);
    track.lengths.resize(m);
    for (size_t j = 0; j < m; ++j) {
      std::vector<double> t{0.0};
      std::vector<Eigen::Quaterniond> rot{p0.segment_rotations[j]};
      std::vector<double> len{p0.lengths[j]};
      for (const auto* k : list)
        if (k->segments && k->segments->size() == m) {
          t.push_back(k->frame);
          rot.push_back(j == 0 ? Eigen::Quaterniond::Identity() : (*k->segments)[j].rotation);
          len.push_back((*k->segments)[j].length);
        }
      t.push_back(1.0);
      rot.push_back(p1.segment_rotations[j]);
      len.push_back(p1.lengths[j]);
      track.lengths[j] = ScalarCurve(t, std::move(len), options.translation);
      track.segment_rotations[j] = RotationCurve(std::move(t), std::move(rot), options.rotation);
    }
  }
  // A meta-bone whose first segment turns by more than kLargeTurnDegrees in the world between the
  // ends (issue 17): the interpolation takes the shorter way round, which for a turn near 180
  // degrees may not be the way the correspondence means, and a body bone swinging through its own
  // mesh flattens it. Bones of zero length at an end (null-bones) have no direction there.
  SkeletonPose start, end;
  build_pose(skeleton_.traversal, ends[0], start);
  build_pose(skeleton_.traversal, ends[1], end);
  for (size_t b = 0; b < n; ++b) {
    const BonePose &a = start.bones[b], &z = end.bones[b];
    if (a.frames.empty() || !a.has_direction() || !z.has_direction()) continue;
    const double degrees =
        Eigen::AngleAxisd(Eigen::Matrix3d(z.frames[0] * a.frames[0].transpose())).angle() * 180.0 / M_PI;
    if (degrees > kLargeTurnDegrees)
      warnings_.push_back(cat("meta-bone ", describe(skeleton_.bones[b].ref), " turns by ", std::lround(degrees),
                              " degrees between the source and the target (more than ", kLargeTurnDegrees,
                              "): the morph turns it the shorter way, which may swing it through the body; check "
                              "that the two meshes face the same way (Align to the source in the object view's "
                              "Target placement, or metamorph-cli align), pair features that fix the turn, or add a "
                              "keyframe of that bone halfway"));
  }
}

void SkeletonMorph::evaluate_bone(int b, double f, BoneParameters& out) const {
  const Track& track = tracks_[b];
  const size_t m = track.lengths.size();
  out.translation = track.translation(f);
  out.rotation = track.rotation(f);
  out.segment_rotations.resize(m);
  out.lengths.resize(m);
  for (size_t j = 0; j < m; ++j) {
    out.segment_rotations[j] = j == 0 ? Eigen::Quaterniond::Identity() : track.segment_rotations[j](f);
    out.lengths[j] = std::max(0.0, track.lengths[j](f));
  }
}

SkeletonParameters SkeletonMorph::parameters(double f) const {
  SkeletonParameters out(tracks_.size());
  for (size_t b = 0; b < tracks_.size(); ++b) evaluate_bone(static_cast<int>(b), f, out[b]);
  return out;
}

void SkeletonMorph::parameters(std::span<const double> frames, SkeletonParameters& out) const {
  MM_ASSERT(frames.size() == tracks_.size(), "one frame per bone: ", frames.size(), " for ", tracks_.size());
  out.resize(tracks_.size());
  for (size_t b = 0; b < tracks_.size(); ++b) evaluate_bone(static_cast<int>(b), frames[b], out[b]);
}

void SkeletonMorph::pose(double f, SkeletonPose& out) const { build_pose(skeleton_.traversal, parameters(f), out); }

void SkeletonMorph::pose(std::span<const double> frames, SkeletonPose& out) const {
  thread_local SkeletonParameters params;
  parameters(frames, params);
  build_pose(skeleton_.traversal, params, out);
}

BoneKeyframe SkeletonMorph::rotate_key(int bone, double f, const Eigen::Quaterniond& rotation) const {
  MM_ASSERT(bone >= 0 && static_cast<size_t>(bone) < tracks_.size(), "no meta-bone ", bone);
  if (!(f > 0 && f < 1)) throw Error(cat("a keyframe lies strictly between frames 0 and 1; found ", f));
  const auto params = parameters(f);
  BoneKeyframe key;
  key.frame = f;
  key.bone = skeleton_.bones[bone].ref;
  if (bone == skeleton_.traversal.anchor) {
    key.rotation = (rotation.normalized() * params[bone].rotation).normalized();
  } else {
    SkeletonPose pose;
    build_pose(skeleton_.traversal, params, pose);
    const Eigen::Quaterniond ref = pose.bones[skeleton_.traversal.reference[bone]].last_rotation;
    key.rotation = (ref.conjugate() * rotation.normalized() * ref * params[bone].rotation).normalized();
  }
  return key;
}

BoneKeyframe SkeletonMorph::move_key(int bone, double f, const Eigen::Vector3d& offset) const {
  MM_ASSERT(bone >= 0 && static_cast<size_t>(bone) < tracks_.size(), "no meta-bone ", bone);
  if (!(f > 0 && f < 1)) throw Error(cat("a keyframe lies strictly between frames 0 and 1; found ", f));
  const auto params = parameters(f);
  BoneKeyframe key;
  key.frame = f;
  key.bone = skeleton_.bones[bone].ref;
  if (bone == skeleton_.traversal.anchor) {
    key.translation = params[bone].translation + offset;
  } else {
    SkeletonPose pose;
    build_pose(skeleton_.traversal, params, pose);
    const Eigen::Matrix3d& ref = pose.bones[skeleton_.traversal.reference[bone]].frames.back();
    key.translation = params[bone].translation + ref.transpose() * offset;
  }
  return key;
}

BoneKeyframe SkeletonMorph::pose_key(int bone, double f) const {
  MM_ASSERT(bone >= 0 && static_cast<size_t>(bone) < tracks_.size(), "no meta-bone ", bone);
  if (!(f > 0 && f < 1)) throw Error(cat("a keyframe lies strictly between frames 0 and 1; found ", f));
  BoneParameters p;
  evaluate_bone(bone, f, p);
  BoneKeyframe key;
  key.frame = f;
  key.bone = skeleton_.bones[bone].ref;
  key.translation = p.translation;
  key.rotation = p.rotation;
  std::vector<SegmentKey> segments;
  for (size_t j = 0; j < p.lengths.size(); ++j) segments.push_back({p.segment_rotations[j], p.lengths[j]});
  key.segments = std::move(segments);
  return key;
}

}  // namespace mm
