#include "core/interp/evaluator.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "core/base/error.h"

namespace mm {

namespace {

using Params = DoubleBindingParameters;

// A binding record: ratio at frames 0 and 1, local coordinates at frames 0 and 1 (8 doubles), for the
// primary and, with double binding, the secondary segment.
void write_record(double* r, const BindingParameters& a, const BindingParameters& b) {
  r[0] = a.ratio;
  r[1] = b.ratio;
  r[2] = a.local.x();
  r[3] = a.local.y();
  r[4] = a.local.z();
  r[5] = b.local.x();
  r[6] = b.local.y();
  r[7] = b.local.z();
}

MM_VERTEX_INLINE BindingParameters read_record(const double* r, double f) {
  const double g = 1.0 - f;
  return {g * r[0] + f * r[1], Eigen::Vector3d(g * r[2] + f * r[5], g * r[3] + f * r[6], g * r[4] + f * r[7])};
}

// Binds a vertex at both end frames (a bone without length at one end takes the other end's ratio).
std::pair<Params, Params> bind_ends(const BoneRows& b0, const BoneRows& b1, const Eigen::Vector3d& x0, const Eigen::Vector3d& x1,
                                    BindingKind kind) {
  const BoneRows bones[2] = {b0, b1};
  const Eigen::Vector3d x[2] = {x0, x1};
  const auto keys = bind_keys(bones, x, kind);
  return {keys[0].after, keys[1].before};
}

MM_VERTEX_INLINE Eigen::Vector3d place(const BoneRows& bone, const double* r, double f, BindingKind kind) {
  if (kind == BindingKind::kSingle) return place_single(bone, read_record(r, f));
  if (kind == BindingKind::kSmooth) return place_smooth(bone, read_record(r, f));
  return place_double(bone, Params{read_record(r, f), read_record(r + 8, f)});
}

inline Eigen::Vector3d place(const BoneRows& bone, const Params& p, BindingKind kind, bool earlier = false) {
  if (kind == BindingKind::kSmooth) return place_smooth(bone, p.primary);
  return kind == BindingKind::kDouble ? place_double(bone, p, earlier) : place_single(bone, p.primary, nullptr, earlier);
}

// The parameters of a keyed vertex at frame f, and whether placement must take the segment ending at
// a joint (exactly at a key, where the parameters were bound toward the next key).
Params keyed_params(const std::vector<double>& times, const std::vector<KeyBinding>& keys, double f, bool& earlier) {
  const auto [i, u] = locate_interval(times, f);
  earlier = false;
  if (u == 0.0) {
    earlier = keys[i + 1].before.primary.ratio < keys[i].after.primary.ratio - 1e-12;
    return keys[i].after;
  }
  if (u == 1.0) {
    earlier = keys[i].after.primary.ratio < keys[i + 1].before.primary.ratio - 1e-12;
    return keys[i + 1].before;
  }
  return lerp(keys[i].after, keys[i + 1].before, u);
}

}  // namespace

struct FrameEvaluator::KeyedVertex {
  int vertex = -1;
  std::vector<double> times;               // 0, keyframe frames..., 1
  std::vector<Eigen::Vector3d> positions;  // the positions at `times` (the linear method's keys)
  // Gradient method: at `times`, the key's position less the unkeyed solve's (0 at the ends).
  std::vector<Eigen::Vector3d> offsets;
  // Skeleton method: binding parameters at `times`, for the interval before and after each key.
  std::vector<KeyBinding> home_keys, partner_keys;
};

FrameEvaluator::FrameEvaluator(const MetaMesh& mesh, const SkeletonMorph& morph, const InterpolationSettings& settings,
                               const KeyframeSpec& keyframes, int threads)
    : settings_(settings), morph_(morph) {
  const size_t n = mesh.n_vertices();
  if (mesh.source_position.size() != n || mesh.target_position.size() != n)
    throw Error(cat("the meta-mesh has ", n, " vertices but ", mesh.source_position.size(), " source and ",
                    mesh.target_position.size(), " target positions"));
  if (mesh.face_component.size() != mesh.n_faces())
    throw Error(cat("the meta-mesh has ", mesh.n_faces(), " faces but ", mesh.face_component.size(), " face components"));
  const int bones = static_cast<int>(morph_.bone_count());
  for (size_t f = 0; f < mesh.face_component.size(); ++f)
    if (mesh.face_component[f] < 0 || mesh.face_component[f] >= bones)
      throw Error(cat("meta-mesh face ", f, " belongs to meta-component ", mesh.face_component[f], ", but the meta-skeleton has ",
                      bones, " meta-bones (are they from the same correspondence?)"));
  check_time_warp(settings_.time_warp);
  pool_ = std::make_unique<WorkerPool>(std::max(1, threads));
  source_ = mesh.source_position;
  target_ = mesh.target_position;
  bone_warp_.assign(bones, TimeWarp{});
  for (const auto& cw : settings_.component_time_warps) {
    check_time_warp(cw.warp);
    if (auto b = morph_.skeleton().find(cw.bone)) {
      bone_warp_[*b] = cw.warp;
      component_warps_ = component_warps_ || !cw.warp.identity();
    } else {
      warnings_.push_back(cat("the time warp of meta-bone ", describe(cw.bone), " is ignored: the correspondence has no such meta-bone"));
    }
  }
  const bool skeleton = settings_.method == InterpolationMethod::kSkeleton;
  std::vector<char> null_component(bones, 0);
  for (int b = 0; b < bones; ++b) null_component[b] = morph_.skeleton().bones[b].null[0] || morph_.skeleton().bones[b].null[1];
  blend_ = blend_weights(mesh, skeleton ? settings_.blend : BlendMode::kNone, settings_.blend_hops, settings_.blend_distance,
                         null_component);
  home_bone_ = blend_.home;
  for (size_t v = 0; v < n; ++v)
    if (home_bone_[v] < 0) throw Error(cat("meta-mesh vertex ", v, " belongs to no triangle"));
  partition_.resize(bones);
  for (int b = 0; b < bones; ++b) partition_[b] = morph_.skeleton().bones[b].ratios;
  frames_.assign(bones, 0.0);
  if (skeleton && settings_.fit_twist) fit_twist(mesh);
  if (skeleton) precompute_skeleton(mesh, keyframes);
  split_work();
  if (settings_.method == InterpolationMethod::kGradient) {
    gradient_ = std::make_unique<GradientMorph>(mesh);
    // A component that turns as a whole by more than kLargeTurnDegrees (issue 17): its rotation is
    // interpolated the shorter way, which near 180 degrees may not be the way the map means.
    for (size_t c = 0; c < gradient_->components() && c < morph_.skeleton().bones.size(); ++c)
      if (const double degrees = gradient_->component_turn_degrees(c); degrees > kLargeTurnDegrees)
        warnings_.push_back(cat("meta-component ", describe(morph_.skeleton().bones[c].ref), " turns as a whole by ",
                                std::lround(degrees), " degrees between the source and the target (more than ",
                                kLargeTurnDegrees, "): the gradient method turns it the shorter way, which may "
                                "fold it; check that the two meshes face the same way (Align to the source in the "
                                "object view's Target placement, or metamorph-cli align), or pair features that "
                                "fix the turn"));
    // Bone keyframes turn the mesh through the keyed pose against the unkeyed one (evaluate); what
    // they move only the skeleton method follows. Vertex keyframes: precompute_keyed.
    plain_ = std::make_unique<SkeletonMorph>(morph_.with_keyframes({}));
    SkeletonPose keyed, plain;
    for (const auto& k : keyframes.bones) {
      const auto b = morph_.skeleton().find(k.bone);
      if (!b || !k.translation) continue;
      morph_.pose(k.frame, keyed);
      plain_->pose(k.frame, plain);
      const auto& p = keyed.bones[*b].points;
      const auto& q = plain.bones[*b].points;
      const double scale = std::max(1e-12, plain.bones[*b].length());
      if (!p.empty() && !q.empty() && (p[0] - q[0]).norm() > 1e-6 * scale)
        warnings_.push_back(cat("the keyframe of meta-bone ", describe(k.bone), " at frame ", k.frame,
                                " moves it: the gradient method turns the mesh with keyed meta-bones but does not move "
                                "it with them (use the skeleton method, or a turn instead of a move)"));
    }
  }
  precompute_keyed(mesh, keyframes);
  for (const auto& w : morph_.warnings()) warnings_.push_back(w);
}

FrameEvaluator::~FrameEvaluator() = default;
FrameEvaluator::FrameEvaluator(FrameEvaluator&&) noexcept = default;
FrameEvaluator& FrameEvaluator::operator=(FrameEvaluator&&) noexcept = default;

void FrameEvaluator::set_pose_rows() {
  const size_t bones = pose_.bones.size();
  size_t total = 0;
  for (const auto& b : pose_.bones) total += b.frames.size();
  rows_.resize(total);
  bones_.resize(bones);
  size_t offset = 0;
  for (size_t b = 0; b < bones; ++b) {
    bones_[b] = bone_rows(pose_.bones[b], partition_[b], rows_.data() + offset);
    offset += pose_.bones[b].frames.size();
  }
}

void FrameEvaluator::split_work() {
  // A blended vertex is placed twice (on its home and its partner meta-bone), and blended vertices
  // gather near component boundaries, so equal vertex counts per thread would leave one thread
  // waiting: each part gets an equal share of placements.
  const size_t n = n_vertices(), parts = static_cast<size_t>(pool_->size());
  const size_t total = n + partner_vertex_.size();
  split_.assign(parts + 1, n);
  split_[0] = 0;
  size_t cost = 0, k = 0, part = 1;
  for (size_t v = 0; v < n && part < parts; ++v) {
    while (part < parts && cost >= total * part / parts) split_[part++] = v;
    ++cost;
    if (k < partner_vertex_.size() && static_cast<size_t>(partner_vertex_[k]) == v) ++cost, ++k;
  }
}

void FrameEvaluator::fit_twist(const MetaMesh& mesh) {
  const size_t n = n_vertices(), bones = morph_.bone_count();
  SkeletonPose pose0, pose1;
  morph_.pose(0.0, pose0);
  morph_.pose(1.0, pose1);
  std::vector<std::vector<SegmentRow>> store0(bones), store1(bones);
  std::vector<BoneRows> bones0, bones1;
  for (size_t b = 0; b < bones; ++b) {
    bones0.push_back(bone_rows(pose0.bones[b], partition_[b], store0[b]));
    bones1.push_back(bone_rows(pose1.bones[b], partition_[b], store1[b]));
  }
  // Per bone: sums of a . c and a x c over its vertices, a and c the local coordinates across the bone
  // (Y, Z) at frames 0 and 1; the least-squares rotation taking the a's onto the c's has the angle
  // atan2(sum a x c, sum a . c).
  std::vector<double> dot(bones, 0.0), cross(bones, 0.0);
  for (size_t v = 0; v < n; ++v) {
    const int b = home_bone_[v];
    if (!(bones0[b].length > 0) || !(bones1[b].length > 0)) continue;
    const auto [p0, p1] = bind_ends(bones0[b], bones1[b], source_[v], target_[v], BindingKind::kSingle);
    const Eigen::Vector2d a = p0.primary.local.tail<2>(), c = p1.primary.local.tail<2>();
    dot[b] += a.dot(c);
    cross[b] += a.x() * c.y() - a.y() * c.x();
  }
  std::vector<double> rolls(bones, 0.0);
  bool any = false;
  for (size_t b = 0; b < bones; ++b) {
    if (std::hypot(dot[b], cross[b]) <= 0) continue;
    rolls[b] = std::atan2(cross[b], dot[b]);
    any = any || rolls[b] != 0;
  }
  if (any) morph_ = morph_.with_end_rolls(std::move(rolls));
}

void FrameEvaluator::precompute_skeleton(const MetaMesh& mesh, const KeyframeSpec& keyframes) {
  const size_t n = n_vertices();
  const bool twice = settings_.binding == BindingKind::kDouble;
  stride_ = twice ? 16 : 8;
  SkeletonPose pose0, pose1;
  morph_.pose(0.0, pose0);
  morph_.pose(1.0, pose1);
  std::vector<SegmentRow> rows0, rows1;
  std::vector<std::vector<SegmentRow>> store0(pose0.bones.size()), store1(pose1.bones.size());
  std::vector<BoneRows> bones0, bones1;
  for (size_t b = 0; b < pose0.bones.size(); ++b) {
    bones0.push_back(bone_rows(pose0.bones[b], partition_[b], store0[b]));
    bones1.push_back(bone_rows(pose1.bones[b], partition_[b], store1[b]));
  }
  home_.assign(n * stride_, 0.0);
  for (size_t v = 0; v < n; ++v)
    if (blend_.partner[v] >= 0) partner_vertex_.push_back(static_cast<int>(v));
  const size_t pstride = 2 + stride_;
  partner_bone_.resize(partner_vertex_.size());
  partner_.assign(partner_vertex_.size() * pstride, 0.0);
  const int parts = pool_->size();
  pool_->run([&](int part) {
    const size_t begin = n * part / parts, end = n * (part + 1) / parts;
    for (size_t v = begin; v < end; ++v) {
      const int b = home_bone_[v];
      const auto [p0, p1] = bind_ends(bones0[b], bones1[b], source_[v], target_[v], settings_.binding);
      double* r = &home_[v * stride_];
      write_record(r, p0.primary, p1.primary);
      if (twice) write_record(r + 8, p0.secondary, p1.secondary);
    }
    const size_t pb = partner_vertex_.size() * part / parts, pe = partner_vertex_.size() * (part + 1) / parts;
    for (size_t k = pb; k < pe; ++k) {
      const int v = partner_vertex_[k];
      const int b = blend_.partner[v];
      partner_bone_[k] = b;
      double* r = &partner_[k * pstride];
      r[0] = blend_.u0[v];
      r[1] = blend_.u1[v];
      const auto [p0, p1] = bind_ends(bones0[b], bones1[b], source_[v], target_[v], settings_.binding);
      write_record(r + 2, p0.primary, p1.primary);
      if (twice) write_record(r + 10, p0.secondary, p1.secondary);
    }
  });
}

void FrameEvaluator::precompute_keyed(const MetaMesh& mesh, const KeyframeSpec& keyframes) {
  if (keyframes.vertices.empty()) return;
  const size_t n = n_vertices();
  std::map<int, std::vector<const VertexKeyframe*>> by_vertex;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const auto& ids = side == Side::kSource ? mesh.source_vertex : mesh.target_vertex;
    std::map<int, int> meta;
    for (const auto& k : keyframes.vertices) {
      if (k.side != side) continue;
      if (meta.empty())
        for (size_t v = 0; v < ids.size() && v < n; ++v)
          if (ids[v] >= 0) meta.emplace(ids[v], static_cast<int>(v));
      auto it = meta.find(k.vertex);
      if (it == meta.end()) {
        warnings_.push_back(cat("the keyframe of ", side_name(side), " vertex ", k.vertex, " at frame ", k.frame,
                                " is ignored: no meta-mesh vertex coincides with that vertex"));
        continue;
      }
      auto& list = by_vertex[it->second];
      if (std::any_of(list.begin(), list.end(), [&](const VertexKeyframe* o) { return o->frame == k.frame; })) {
        warnings_.push_back(cat("the keyframe of ", side_name(side), " vertex ", k.vertex, " at frame ", k.frame,
                                " is ignored: its meta-vertex already has a keyframe at that frame"));
        continue;
      }
      list.push_back(&k);
    }
  }
  const bool skeleton = settings_.method == InterpolationMethod::kSkeleton;
  std::map<double, std::vector<Eigen::Vector3d>> solved;  // the gradient method's unkeyed frames at key frames
  for (auto& [v, list] : by_vertex) {
    std::sort(list.begin(), list.end(), [](const VertexKeyframe* a, const VertexKeyframe* b) { return a->frame < b->frame; });
    KeyedVertex kv;
    kv.vertex = v;
    kv.times.push_back(0.0);
    kv.positions.push_back(source_[v]);
    for (const auto* k : list) {
      kv.times.push_back(k->frame);
      kv.positions.push_back(k->position);
    }
    kv.times.push_back(1.0);
    kv.positions.push_back(target_[v]);
    if (gradient_) {
      // The keyed vertex alone moves, like a vertex keyframe of the other methods: by the offset of
      // its key from the unkeyed solve at the key's frame, blended linearly between keys.
      for (size_t i = 0; i < kv.times.size(); ++i) {
        if (i == 0 || i + 1 == kv.times.size()) {
          kv.offsets.push_back(Eigen::Vector3d::Zero());
          continue;
        }
        auto it = solved.find(kv.times[i]);
        if (it == solved.end()) {
          it = solved.emplace(kv.times[i], std::vector<Eigen::Vector3d>(n)).first;
          gradient_->evaluate(kv.times[i], it->second);
        }
        kv.offsets.push_back(kv.positions[i] - it->second[v]);
      }
    } else if (skeleton) {
      // 5.5: the edited positions converted into binding parameters with the skeleton at their
      // frames, together with the end frames' bindings (recomputed toward the neighbouring keys).
      const size_t keys = kv.times.size();
      std::vector<std::vector<std::vector<SegmentRow>>> store(keys, std::vector<std::vector<SegmentRow>>(morph_.bone_count()));
      std::vector<std::vector<BoneRows>> rows(keys, std::vector<BoneRows>(morph_.bone_count()));
      std::vector<SkeletonPose> poses(keys);
      for (size_t i = 0; i < keys; ++i) {
        morph_.pose(kv.times[i], poses[i]);
        for (size_t b = 0; b < morph_.bone_count(); ++b) rows[i][b] = bone_rows(poses[i].bones[b], partition_[b], store[i][b]);
      }
      auto bind = [&](int bone) {
        std::vector<BoneRows> bones;
        for (size_t i = 0; i < keys; ++i) bones.push_back(rows[i][bone]);
        return bind_keys(bones, kv.positions, settings_.binding);
      };
      kv.home_keys = bind(home_bone_[v]);
      if (blend_.partner[v] >= 0) kv.partner_keys = bind(blend_.partner[v]);
    }
    keyed_.push_back(std::move(kv));
  }
}

double FrameEvaluator::frame(double t) const { return settings_.time_warp(std::clamp(t, 0.0, 1.0)); }

void FrameEvaluator::bone_frames(double t, std::vector<double>& out) const {
  const double f = frame(t);
  out.resize(bone_warp_.size());
  for (size_t b = 0; b < bone_warp_.size(); ++b) out[b] = bone_warp_[b].identity() ? f : bone_warp_[b](f);
}

void FrameEvaluator::skeleton_pose(double t, SkeletonPose& out) const {
  std::vector<double> frames;
  bone_frames(t, frames);
  morph_.pose(frames, out);
}

void FrameEvaluator::evaluate(double t, std::span<Eigen::Vector3d> out, const SkeletonMorph* posed_by) {
  const SkeletonMorph& morph = posed_by ? *posed_by : morph_;
  if (morph.bone_count() != morph_.bone_count())
    throw Error(cat("evaluate: a morph of ", morph.bone_count(), " meta-bones for ", morph_.bone_count()));
  const size_t n = n_vertices();
  if (out.size() != n) throw Error(cat("evaluate: the output holds ", out.size(), " positions for ", n, " vertices"));
  bone_frames(t, frames_);
  const bool all0 = std::all_of(frames_.begin(), frames_.end(), [](double f) { return f == 0.0; });
  const bool all1 = std::all_of(frames_.begin(), frames_.end(), [](double f) { return f == 1.0; });
  if (t <= 0 || t >= 1 || all0 || all1) {
    const bool start = t <= 0 || (all0 && t < 1);
    std::copy(start ? source_.begin() : target_.begin(), start ? source_.end() : target_.end(), out.begin());
    morph.pose(start ? 0.0 : 1.0, pose_);
    return;
  }
  morph.pose(frames_, pose_);
  if (gradient_) {
    // Each meta-component turned further by its bone's keyed pose against the unkeyed one at the
    // same frame (children measured from their parents, so a keyed joint turns what hangs from it).
    const bool keyed = posed_by || !morph_.keyframes().bones.empty();
    std::vector<Eigen::Matrix3d> turns;
    if (keyed) {
      plain_->pose(frames_, plain_pose_);
      turns.assign(pose_.bones.size(), Eigen::Matrix3d::Identity());
      for (size_t b = 0; b < turns.size(); ++b)
        if (pose_.bones[b].has_direction() && plain_pose_.bones[b].has_direction())
          turns[b] = pose_.bones[b].frames[0] * plain_pose_.bones[b].frames[0].transpose();
    }
    const auto frames = component_warps_ ? std::span<const double>(frames_) : std::span<const double>();
    gradient_->evaluate(frame(t), out, frames, turns);
    if (keyed) place_keyed(frame(t), frames, turns, out);
    for (const auto& kv : keyed_) {
      const auto [i, u] = locate_interval(kv.times, frames_[home_bone_[kv.vertex]]);
      out[kv.vertex] += (1.0 - u) * kv.offsets[i] + u * kv.offsets[i + 1];
    }
    return;
  }
  set_pose_rows();
  pool_->run([&](int part) { evaluate_range(split_[part], split_[part + 1], out); });
  if (keyed_.empty()) return;
  const bool skeleton = settings_.method == InterpolationMethod::kSkeleton;
  for (const auto& kv : keyed_) {
    const int v = kv.vertex;
    const double fh = frames_[home_bone_[v]];
    const auto [i, u] = locate_interval(kv.times, fh);
    if (!skeleton) {
      out[v] = (1.0 - u) * kv.positions[i] + u * kv.positions[i + 1];
      continue;
    }
    bool earlier = false;
    const Params home = keyed_params(kv.times, kv.home_keys, fh, earlier);
    Eigen::Vector3d x = place(bones_[home_bone_[v]], home, settings_.binding, earlier);
    if (!kv.partner_keys.empty()) {
      const int pb = blend_.partner[v];
      const Params partner = keyed_params(kv.times, kv.partner_keys, frames_[pb], earlier);
      const Eigen::Vector3d xp = place(bones_[pb], partner, settings_.binding, earlier);
      const double wb = blend_.weight(v, fh);
      x = wb * x + (1.0 - wb) * xp;
    }
    out[v] = x;
  }
}

// The solve fixes a frame only up to a translation, which evaluate() takes from the blend of the end
// centroids; keyed bones turn about their joints, not about that centroid. Each meta-component c
// should sit where its bone's keyed pose carries it: its unkeyed centroid z_c (one more solve,
// without the turns) turned by D_c (`turns`, from evaluate) about the bone's first point and moved with it,
// p_keyed + D_c (z_c - p_plain). The frame moves by the vertex-weighted mean of those offsets, so a
// key that turns the whole morph about its anchor turns every vertex about the anchor exactly.
void FrameEvaluator::place_keyed(double f, std::span<const double> frames, std::span<const Eigen::Matrix3d> turns,
                                 std::span<Eigen::Vector3d> out) {
  const size_t n = n_vertices(), bones = pose_.bones.size();
  unkeyed_.resize(n);
  gradient_->evaluate(f, unkeyed_, frames);
  std::vector<Eigen::Vector3d> keyed_sum(bones, Eigen::Vector3d::Zero()), plain_sum(bones, Eigen::Vector3d::Zero());
  std::vector<double> count(bones, 0);
  for (size_t v = 0; v < n; ++v) {
    const int b = home_bone_[v];
    keyed_sum[b] += out[v];
    plain_sum[b] += unkeyed_[v];
    count[b] += 1;
  }
  Eigen::Vector3d shift = Eigen::Vector3d::Zero();
  for (size_t b = 0; b < bones; ++b) {
    if (count[b] == 0 || pose_.bones[b].points.empty() || plain_pose_.bones[b].points.empty()) continue;
    const Eigen::Vector3d z = plain_sum[b] / count[b], y = keyed_sum[b] / count[b];
    const Eigen::Vector3d placed = pose_.bones[b].points[0] + turns[b] * (z - plain_pose_.bones[b].points[0]);
    shift += count[b] * (placed - y);
  }
  shift /= static_cast<double>(n);
  for (auto& p : out) p += shift;
}

void FrameEvaluator::evaluate_range(size_t begin, size_t end, std::span<Eigen::Vector3d> out) const {
  if (settings_.method == InterpolationMethod::kLinear) {
    const double f0 = frames_.empty() ? 0.0 : frames_[0];
    for (size_t v = begin; v < end; ++v) {
      const double f = component_warps_ ? frames_[home_bone_[v]] : f0;
      out[v] = (1.0 - f) * source_[v] + f * target_[v];
    }
    return;
  }
  const BindingKind kind = settings_.binding;
  const int* bone = home_bone_.data();
  const double* rec = home_.data();
  const size_t stride = static_cast<size_t>(stride_);
  for (size_t v = begin; v < end; ++v) {
    const int b = bone[v];
    out[v] = place(bones_[b], rec + v * stride, frames_[b], kind);
  }
  const auto first = std::lower_bound(partner_vertex_.begin(), partner_vertex_.end(), static_cast<int>(begin));
  const size_t pstride = 2 + stride;
  for (size_t k = static_cast<size_t>(first - partner_vertex_.begin()); k < partner_vertex_.size(); ++k) {
    const int v = partner_vertex_[k];
    if (static_cast<size_t>(v) >= end) break;
    const double* r = &partner_[k * pstride];
    const int b = partner_bone_[k];
    const double fh = frames_[bone[v]];
    const double w = 0.5 + 0.5 * ((1.0 - fh) * r[0] + fh * r[1]);
    const Eigen::Vector3d xp = place(bones_[b], r + 2, frames_[b], kind);
    out[v] = w * out[v] + (1.0 - w) * xp;
  }
}

size_t FrameEvaluator::bytes_read_per_frame() const {
  const size_t n = n_vertices();
  if (settings_.method == InterpolationMethod::kLinear)
    return n * 2 * sizeof(Eigen::Vector3d) + (component_warps_ ? n * sizeof(int) : 0);
  return n * (stride_ * sizeof(double) + sizeof(int)) +
         partner_vertex_.size() * ((2 + stride_) * sizeof(double) + 2 * sizeof(int));
}

}  // namespace mm
