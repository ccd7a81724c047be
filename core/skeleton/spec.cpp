#include "core/skeleton/spec.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/base/error.h"
#include "core/project/json_reader.h"
#include "core/project/project.h"

namespace mm {

using nlohmann::json;

namespace {

json vec3(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
json quat(const Eigen::Quaterniond& q) { return json::array({q.w(), q.x(), q.y(), q.z()}); }

Eigen::Quaterniond read_quaternion(const JsonReader& r) {
  const Eigen::Quaterniond q = r.quaternion();
  if (!(q.norm() > 1e-12)) r.fail("a rotation quaternion must not be zero");
  return q.normalized();
}

double read_frame(const JsonReader& r) {
  const double f = r.number();
  if (!(f > 0 && f < 1))
    r.fail(cat("a keyframe's frame lies strictly between 0 and 1 (frames 0 and 1 are the source and target); found ", f));
  return f;
}

std::vector<std::string> sorted_names(const JsonReader& r) {
  auto names = r.string_list();
  std::sort(names.begin(), names.end());
  if (std::adjacent_find(names.begin(), names.end()) != names.end()) r.fail("a component is listed twice");
  for (const auto& n : names)
    if (n.empty()) r.fail("a component name must not be empty");
  return names;
}

BoneRef read_bone_ref(const JsonReader& r) {
  r.keys({"source", "target"});
  BoneRef ref;
  if (auto s = r.optional("source")) ref.source = sorted_names(*s);
  if (auto t = r.optional("target")) ref.target = sorted_names(*t);
  if (ref.source.empty() && ref.target.empty()) r.fail("a meta-bone names at least one source or target component");
  return ref;
}

json bone_ref_json(const BoneRef& ref) { return {{"source", ref.source}, {"target", ref.target}}; }

Bone read_bone(const JsonReader& r) {
  r.expect_array();
  Bone b;
  for (size_t i = 0; i < r.size(); ++i) b.points.push_back(r.index(i).vector3());
  if (b.points.size() < 2) r.fail("a bone needs at least two skeletal vertices [[x, y, z], [x, y, z], ...]");
  return b;
}

Side read_side(const JsonReader& r) {
  const std::string s = r.string();
  if (s == "source") return Side::kSource;
  if (s == "target") return Side::kTarget;
  r.fail(cat("unknown side `", s, "`; use \"source\" or \"target\""));
}

}  // namespace

std::string describe(const BoneRef& ref) {
  auto group = [](const std::vector<std::string>& names) {
    if (names.empty()) return std::string("-");
    std::string s;
    for (size_t i = 0; i < names.size(); ++i) s += (i ? "+" : "") + names[i];
    return s;
  };
  return group(ref.source) + "|" + group(ref.target);
}

bool operator==(const SegmentKey& a, const SegmentKey& b) {
  return a.rotation.coeffs() == b.rotation.coeffs() && a.length == b.length;
}
bool operator==(const BoneKeyframe& a, const BoneKeyframe& b) {
  auto same_rotation = [](const auto& x, const auto& y) {
    return x.has_value() == y.has_value() && (!x || x->coeffs() == y->coeffs());
  };
  return a.frame == b.frame && a.bone == b.bone && a.translation == b.translation && same_rotation(a.rotation, b.rotation) &&
         a.segments == b.segments;
}
bool operator==(const VertexKeyframe& a, const VertexKeyframe& b) {
  return a.frame == b.frame && a.side == b.side && a.vertex == b.vertex && a.position == b.position;
}
bool operator==(const KeyframeSpec& a, const KeyframeSpec& b) { return a.bones == b.bones && a.vertices == b.vertices; }

SkeletonSpec skeleton_spec_from_json(const json& section, const std::string& file) {
  SkeletonSpec spec;
  if (section.is_null()) return spec;
  JsonReader r(section, file, "skeleton");
  r.keys({"bones", "anchor", "traversal"});
  if (auto bones = r.optional("bones")) {
    bones->keys({"source", "target"});
    for (Side side : {Side::kSource, Side::kTarget}) {
      auto list = bones->optional(side_name(side));
      if (!list) continue;
      list->expect_object();
      for (const auto& [name, value] : list->value().items()) {
        if (name.empty()) list->fail("a component name must not be empty");
        spec.bones[side_index(side)][name] = read_bone(list->at(name.c_str()));
      }
    }
  }
  if (auto anchor = r.optional("anchor")) spec.anchor = read_bone_ref(*anchor);
  if (auto order = r.optional("traversal")) {
    const std::string s = order->string();
    if (s == "breadth-first") {
      spec.traversal = TraversalOrder::kBreadthFirst;
    } else if (s == "depth-first") {
      spec.traversal = TraversalOrder::kDepthFirst;
    } else {
      order->fail(cat("unknown traversal `", s, "`; use \"breadth-first\" or \"depth-first\""));
    }
  }
  return spec;
}

json skeleton_spec_to_json(const SkeletonSpec& spec) {
  if (spec == SkeletonSpec{}) return nullptr;
  json j = json::object();
  json bones = json::object();
  for (Side side : {Side::kSource, Side::kTarget}) {
    json list = json::object();
    for (const auto& [name, bone] : spec.bones[side_index(side)]) {
      json points = json::array();
      for (const auto& p : bone.points) points.push_back(vec3(p));
      list[name] = points;
    }
    bones[side_name(side)] = list;
  }
  j["bones"] = bones;
  if (spec.anchor) j["anchor"] = bone_ref_json(*spec.anchor);
  j["traversal"] = spec.traversal == TraversalOrder::kBreadthFirst ? "breadth-first" : "depth-first";
  return j;
}

KeyframeSpec keyframe_spec_from_json(const json& section, const std::string& file) {
  KeyframeSpec spec;
  if (section.is_null()) return spec;
  JsonReader r(section, file, "keyframes");
  r.keys({"bones", "vertices"});
  if (auto bones = r.optional("bones")) {
    bones->expect_array();
    for (size_t i = 0; i < bones->size(); ++i) {
      auto k = bones->index(i);
      k.keys({"frame", "bone", "translation", "rotation", "segments"});
      BoneKeyframe key;
      key.frame = read_frame(k.at("frame"));
      key.bone = read_bone_ref(k.at("bone"));
      if (auto t = k.optional("translation")) key.translation = t->vector3();
      if (auto q = k.optional("rotation")) key.rotation = read_quaternion(*q);
      if (auto s = k.optional("segments")) {
        s->expect_array();
        std::vector<SegmentKey> segments;
        for (size_t j = 0; j < s->size(); ++j) {
          auto seg = s->index(j);
          seg.keys({"rotation", "length"});
          SegmentKey sk{read_quaternion(seg.at("rotation")), seg.at("length").number()};
          if (sk.length < 0) seg.at("length").fail("a segment length is not negative");
          segments.push_back(sk);
        }
        if (segments.empty()) s->fail("`segments` lists every segment of the bone");
        key.segments = std::move(segments);
      }
      if (!key.translation && !key.rotation && !key.segments)
        k.fail("a bone keyframe sets at least one of `translation`, `rotation` and `segments`");
      if (find_bone_keyframe(spec, key.bone, key.frame))
        k.fail(cat("a second keyframe of meta-bone ", describe(key.bone), " at frame ", key.frame));
      spec.bones.push_back(std::move(key));
    }
  }
  if (auto vertices = r.optional("vertices")) {
    vertices->expect_array();
    for (size_t i = 0; i < vertices->size(); ++i) {
      auto k = vertices->index(i);
      k.keys({"frame", "side", "vertex", "position"});
      VertexKeyframe key;
      key.frame = read_frame(k.at("frame"));
      key.side = read_side(k.at("side"));
      key.vertex = k.at("vertex").integer();
      if (key.vertex < 0) k.at("vertex").fail("vertex indices are 0-based and not negative");
      key.position = k.at("position").vector3();
      if (find_vertex_keyframe(spec, key.side, key.vertex, key.frame))
        k.fail(cat("a second keyframe of ", side_name(key.side), " vertex ", key.vertex, " at frame ", key.frame));
      spec.vertices.push_back(key);
    }
  }
  return spec;
}

json keyframe_spec_to_json(const KeyframeSpec& spec) {
  if (spec.empty()) return nullptr;
  json bones = json::array();
  for (const auto& k : spec.bones) {
    json j = {{"frame", k.frame}, {"bone", bone_ref_json(k.bone)}};
    if (k.translation) j["translation"] = vec3(*k.translation);
    if (k.rotation) j["rotation"] = quat(*k.rotation);
    if (k.segments) {
      json segments = json::array();
      for (const auto& s : *k.segments) segments.push_back({{"rotation", quat(s.rotation)}, {"length", s.length}});
      j["segments"] = segments;
    }
    bones.push_back(j);
  }
  json vertices = json::array();
  for (const auto& k : spec.vertices)
    vertices.push_back({{"frame", k.frame}, {"side", side_name(k.side)}, {"vertex", k.vertex}, {"position", vec3(k.position)}});
  return {{"bones", bones}, {"vertices", vertices}};
}

SkeletonSpec skeleton_spec(const Project& project, const std::string& file) {
  return skeleton_spec_from_json(project.skeleton, file);
}

KeyframeSpec keyframe_spec(const Project& project, const std::string& file) {
  return keyframe_spec_from_json(project.keyframes, file);
}

std::optional<size_t> find_bone_keyframe(const KeyframeSpec& spec, const BoneRef& bone, double frame) {
  for (size_t i = 0; i < spec.bones.size(); ++i)
    if (spec.bones[i].bone == bone && spec.bones[i].frame == frame) return i;
  return std::nullopt;
}

std::optional<size_t> find_vertex_keyframe(const KeyframeSpec& spec, Side side, int vertex, double frame) {
  for (size_t i = 0; i < spec.vertices.size(); ++i)
    if (spec.vertices[i].side == side && spec.vertices[i].vertex == vertex && spec.vertices[i].frame == frame) return i;
  return std::nullopt;
}

}  // namespace mm
