#include "core/project/commands.h"

#include <algorithm>
#include <cmath>
#include <set>

#include "core/base/error.h"
#include "core/interp/stage.h"
#include "core/local/correspondence.h"
#include "core/local/layout_input.h"

namespace mm {

std::string describe(const Constraint& c) {
  auto group = [](const std::vector<std::string>& names) {
    std::string s = "{";
    for (size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
    return s + "}";
  };
  return "<" + group(c.source) + ", " + group(c.target) + ">";
}

std::string EditDecompositionCommand::name() const {
  std::string d = describe(edit_);
  if (!d.empty()) d[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(d[0])));
  return d + " (" + side_name(side_) + ")";
}

void EditDecompositionCommand::apply(Document& doc) {
  MeshModel& model = doc.mutable_model(side_);
  Project& project = doc.mutable_project();
  Decomposition before = model.decomposition;
  std::map<ComponentId, std::string> names_before;
  for (const auto& c : before.components()) names_before[c.id] = c.name;

  report_ = apply_edit(model, edit_);  // throws with the model unchanged

  const auto& after = model.decomposition;
  auto name_after = [&](ComponentId id) { return after.find(id)->name; };
  constraints_before_ = project.constraints;
  colours_before_ = project.mesh(side_).colours;
  removed_.clear();
  notes_.clear();
  auto& colours = project.mesh(side_).colours;
  std::vector<Constraint> constraints;
  for (auto c : project.constraints) {
    auto& group = side_ == Side::kSource ? c.source : c.target;
    if (const auto* rename = std::get_if<RenameEdit>(&edit_)) {
      std::replace(group.begin(), group.end(), rename->component, rename->name);
    } else if (report_.removed.size() == 1 && !report_.added.empty()) {
      // A split: the component is replaced by its parts in its leaf (4.1.4.2).
      const std::string old = names_before[report_.removed.front()];
      auto it = std::find(group.begin(), group.end(), old);
      if (it != group.end()) {
        group.erase(it);
        for (ComponentId id : report_.added) group.push_back(name_after(id));
      }
    } else if (report_.removed.size() == 2 && report_.added.size() == 1) {
      // A merge: Algorithm 4.2 removes exactly the constraints that separate the two components.
      const std::string a = names_before[report_.removed[0]], b = names_before[report_.removed[1]];
      const bool has_a = std::count(group.begin(), group.end(), a) > 0;
      const bool has_b = std::count(group.begin(), group.end(), b) > 0;
      if (has_a != has_b) {
        const std::string reason = cat("it separated `", a, "` and `", b, "`, which were merged into `",
                                       name_after(report_.added[0]), "`");
        notes_.push_back(cat("Removed constraint ", describe(c), ": ", reason));
        removed_.emplace_back(c, reason);
        continue;
      }
      if (has_a) {
        std::erase_if(group, [&](const std::string& n) { return n == a || n == b; });
        group.push_back(name_after(report_.added[0]));
      }
    }
    constraints.push_back(std::move(c));
  }
  // Colours are keyed by name: follow renames and merges.
  if (const auto* rename = std::get_if<RenameEdit>(&edit_)) {
    if (auto it = colours.find(rename->component); it != colours.end()) {
      const Colour colour = it->second;
      colours.erase(it);
      colours[rename->name] = colour;
    }
  } else if (report_.removed.size() == 2 && report_.added.size() == 1) {
    std::optional<Colour> keep;
    for (ComponentId id : report_.removed) {
      auto it = colours.find(names_before[id]);
      if (it == colours.end()) continue;
      if (!keep) keep = it->second;
      colours.erase(it);
    }
    if (keep) colours[name_after(report_.added[0])] = *keep;
  }
  project.constraints = std::move(constraints);
  project.mesh(side_).decomposition.push_back(edit_);
  before_ = std::move(before);
  follow_in_sections(doc, names_before);
}

void EditDecompositionCommand::follow_in_sections(Document& doc, const std::map<ComponentId, std::string>& names_before) {
  Project& project = doc.mutable_project();
  skeleton_before_ = project.skeleton;
  keyframes_before_ = project.keyframes;
  interpolation_before_ = project.interpolation;
  const int s = side_index(side_);
  const auto* rename = std::get_if<RenameEdit>(&edit_);
  auto renamed = [&](std::vector<std::string>& names) {
    if (!rename) return;
    std::replace(names.begin(), names.end(), rename->component, rename->name);
    std::sort(names.begin(), names.end());
  };
  // Sections this build cannot read are left as they are (they are reported when interpreted).
  try {
    auto spec = skeleton_spec_from_json(project.skeleton, "project");
    auto& bones = spec.bones[s];
    if (rename) {
      if (auto it = bones.find(rename->component); it != bones.end()) {
        Bone b = it->second;
        bones.erase(it);
        bones[rename->name] = b;
      }
    }
    for (ComponentId id : report_.removed) {
      const auto it = names_before.find(id);
      if (it != names_before.end() && bones.erase(it->second))
        notes_.push_back(cat("The bone drawn for `", it->second, "` was dropped with the component; `",
                             describe(edit_), "` made new components with automatic bones"));
    }
    if (spec.anchor) renamed(s == 0 ? spec.anchor->source : spec.anchor->target);
    project.skeleton = skeleton_spec_to_json(spec);
  } catch (const Error&) {
  }
  if (!rename) return;
  try {
    auto keys = keyframe_spec_from_json(project.keyframes, "project");
    for (auto& k : keys.bones) renamed(s == 0 ? k.bone.source : k.bone.target);
    project.keyframes = keyframe_spec_to_json(keys);
  } catch (const Error&) {
  }
  try {
    auto settings = interpolation_settings_from_json(project.interpolation, "project");
    for (auto& cw : settings.component_time_warps) renamed(s == 0 ? cw.bone.source : cw.bone.target);
    project.interpolation = interpolation_settings_to_json(settings);
  } catch (const Error&) {
  }
}

void EditDecompositionCommand::revert(Document& doc) {
  MM_ASSERT(before_.has_value(), "revert without apply");
  doc.mutable_model(side_).decomposition = std::move(*before_);
  before_.reset();
  Project& project = doc.mutable_project();
  project.constraints = constraints_before_;
  project.mesh(side_).colours = colours_before_;
  project.mesh(side_).decomposition.pop_back();
  project.skeleton = skeleton_before_;
  project.keyframes = keyframes_before_;
  project.interpolation = interpolation_before_;
}

namespace {
void check_group(const Document& doc, Side side, const std::vector<std::string>& names) {
  if (names.empty()) throw Error(cat("a constraint needs at least one ", side_name(side), " component"));
  std::set<std::string> seen;
  for (const auto& n : names) {
    doc.model(side).decomposition.require(n);
    if (!seen.insert(n).second) throw Error(cat("`", n, "` is listed twice in the ", side_name(side), " group"));
  }
}
}  // namespace

std::string AddConstraintCommand::name() const { return "Pair " + describe(constraint_); }

void AddConstraintCommand::apply(Document& doc) {
  check_group(doc, Side::kSource, constraint_.source);
  check_group(doc, Side::kTarget, constraint_.target);
  doc.mutable_project().constraints.push_back(constraint_);
}

void AddConstraintCommand::revert(Document& doc) { doc.mutable_project().constraints.pop_back(); }

std::string RemoveConstraintCommand::name() const { return cat("Undo constraint ", index_ + 1); }

void RemoveConstraintCommand::apply(Document& doc) {
  auto& list = doc.mutable_project().constraints;
  if (index_ >= list.size())
    throw Error(cat("there is no constraint ", index_ + 1, "; the project has ", list.size(), " constraints"));
  removed_ = list[index_];
  list.erase(list.begin() + static_cast<long>(index_));
}

void RemoveConstraintCommand::revert(Document& doc) {
  auto& list = doc.mutable_project().constraints;
  list.insert(list.begin() + static_cast<long>(index_), removed_);
}

std::string SetColourCommand::name() const { return cat("Colour `", component_, "`"); }

void SetColourCommand::apply(Document& doc) {
  doc.model(side_).decomposition.require(component_);
  if (colour_)
    for (float c : *colour_)
      if (!(c >= 0 && c <= 1)) throw Error("colour channels must be between 0 and 1");
  auto& colours = doc.mutable_project().mesh(side_).colours;
  auto it = colours.find(component_);
  previous_ = it == colours.end() ? std::nullopt : std::optional<Colour>(it->second);
  if (colour_)
    colours[component_] = *colour_;
  else
    colours.erase(component_);
}

void SetColourCommand::revert(Document& doc) {
  auto& colours = doc.mutable_project().mesh(side_).colours;
  if (previous_)
    colours[component_] = *previous_;
  else
    colours.erase(component_);
}

std::string AddFeaturePairCommand::name() const { return "Pair features"; }

void AddFeaturePairCommand::apply(Document& doc) {
  for (Side side : {Side::kSource, Side::kTarget})
    if (auto problem = feature_shape_problem(side == Side::kSource ? pair_.source : pair_.target))
      throw Error(cat("the ", side_name(side), " feature: ", *problem));
  Project probe = doc.project();
  probe.features.push_back(pair_);
  check_references(probe, doc.model(Side::kSource), doc.model(Side::kTarget), "feature pair");
  // Thesis 4.2.1: features lie within corresponding components, lines and loops can be built, a
  // boundary pairs with a boundary (or, for a component without counterpart, a line or vertex).
  local::check_feature_pair(doc, pair_);
  doc.mutable_project().features.push_back(pair_);
}

void AddFeaturePairCommand::revert(Document& doc) { doc.mutable_project().features.pop_back(); }

std::string RemoveFeaturePairCommand::name() const { return cat("Remove feature pair ", index_ + 1); }

void RemoveFeaturePairCommand::apply(Document& doc) {
  auto& list = doc.mutable_project().features;
  if (index_ >= list.size())
    throw Error(cat("there is no feature pair ", index_ + 1, "; the project has ", list.size()));
  removed_ = list[index_];
  list.erase(list.begin() + static_cast<long>(index_));
}

void RemoveFeaturePairCommand::revert(Document& doc) {
  auto& list = doc.mutable_project().features;
  list.insert(list.begin() + static_cast<long>(index_), removed_);
}

std::string AddLayoutLinkCommand::name() const { return "Add layout link"; }

void AddLayoutLinkCommand::apply(Document& doc) {
  local::check_layout_link(doc, link_);  // throws with the reason; the project is unchanged
  doc.mutable_project().layout_links.push_back(link_);
}

void AddLayoutLinkCommand::revert(Document& doc) { doc.mutable_project().layout_links.pop_back(); }

std::string RemoveLayoutLinkCommand::name() const { return cat("Remove layout link ", index_ + 1); }

void RemoveLayoutLinkCommand::apply(Document& doc) {
  auto& list = doc.mutable_project().layout_links;
  if (index_ >= list.size())
    throw Error(cat("there is no layout link ", index_ + 1, "; the project has ", list.size()));
  removed_ = list[index_];
  list.erase(list.begin() + static_cast<long>(index_));
}

void RemoveLayoutLinkCommand::revert(Document& doc) {
  auto& list = doc.mutable_project().layout_links;
  list.insert(list.begin() + static_cast<long>(index_), removed_);
}

// ---- Skeletons, keyframes, interpolation settings.

namespace {

std::string file_of(const Document& doc) { return doc.file().empty() ? std::string("project") : doc.file().filename().string(); }

void check_bone_ref(const Document& doc, const BoneRef& ref) {
  if (ref.source.empty() && ref.target.empty()) throw Error("a meta-bone names at least one source or target component");
  for (Side side : {Side::kSource, Side::kTarget})
    for (const auto& name : side == Side::kSource ? ref.source : ref.target) doc.model(side).decomposition.require(name);
}

std::string frame_text(double f) { return cat("f = ", f); }

}  // namespace

std::string EditBoneCommand::name() const {
  std::string d = describe(edit_);
  if (!d.empty()) d[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(d[0])));
  return cat(d, " of `", component_, "` (", side_name(side_), ")");
}

void EditBoneCommand::apply(Document& doc) {
  const Bone edited = apply_bone_edit(current_bone(doc, side_, component_), edit_);  // throws
  auto spec = skeleton_spec(doc.project(), file_of(doc));
  spec.bones[side_index(side_)][component_] = edited;
  before_ = doc.project().skeleton;
  doc.mutable_project().skeleton = skeleton_spec_to_json(spec);
}

void EditBoneCommand::revert(Document& doc) { doc.mutable_project().skeleton = before_; }

std::string ResetBoneCommand::name() const { return cat("Reset the bone of `", component_, "` (", side_name(side_), ")"); }

void ResetBoneCommand::apply(Document& doc) {
  doc.model(side_).decomposition.require(component_);
  auto spec = skeleton_spec(doc.project(), file_of(doc));
  if (spec.bones[side_index(side_)].erase(component_) == 0)
    throw Error(cat("the bone of `", component_, "` is already the automatic one"));
  before_ = doc.project().skeleton;
  doc.mutable_project().skeleton = skeleton_spec_to_json(spec);
}

void ResetBoneCommand::revert(Document& doc) { doc.mutable_project().skeleton = before_; }

std::string SetSkeletonTraversalCommand::name() const {
  return anchor_ ? cat("Anchor the skeleton at ", describe(*anchor_)) : std::string("Anchor the skeleton automatically");
}

void SetSkeletonTraversalCommand::apply(Document& doc) {
  if (anchor_) check_bone_ref(doc, *anchor_);
  auto spec = skeleton_spec(doc.project(), file_of(doc));
  spec.anchor = anchor_;
  spec.traversal = order_;
  before_ = doc.project().skeleton;
  doc.mutable_project().skeleton = skeleton_spec_to_json(spec);
}

void SetSkeletonTraversalCommand::revert(Document& doc) { doc.mutable_project().skeleton = before_; }

std::string SetBoneKeyframeCommand::name() const { return cat("Keyframe ", describe(key_.bone), " at ", frame_text(key_.frame)); }

void SetBoneKeyframeCommand::apply(Document& doc) {
  if (!(key_.frame > 0 && key_.frame < 1))
    throw Error(cat("a keyframe lies strictly between frames 0 and 1 (the source and the target); found ", key_.frame));
  if (!key_.translation && !key_.rotation && !key_.segments)
    throw Error("a bone keyframe sets at least one of translation, rotation and segments");
  if (key_.translation && !key_.translation->allFinite()) throw Error("a keyframe's translation must be finite");
  if (key_.rotation && !(key_.rotation->norm() > 1e-12 && key_.rotation->coeffs().allFinite()))
    throw Error("a keyframe's rotation must be a non-zero quaternion");
  if (key_.segments)
    for (const auto& seg : *key_.segments)
      if (!(seg.length >= 0) || !std::isfinite(seg.length)) throw Error("a keyframe's segment lengths are finite and not negative");
  BoneKeyframe key = key_;
  std::sort(key.bone.source.begin(), key.bone.source.end());
  std::sort(key.bone.target.begin(), key.bone.target.end());
  check_bone_ref(doc, key.bone);
  if (key.rotation) key.rotation->normalize();
  auto spec = keyframe_spec(doc.project(), file_of(doc));
  if (auto i = find_bone_keyframe(spec, key.bone, key.frame))
    spec.bones[*i] = key;
  else
    spec.bones.push_back(key);
  before_ = doc.project().keyframes;
  doc.mutable_project().keyframes = keyframe_spec_to_json(spec);
}

void SetBoneKeyframeCommand::revert(Document& doc) { doc.mutable_project().keyframes = before_; }

std::string RemoveBoneKeyframeCommand::name() const { return cat("Remove the keyframe of ", describe(bone_), " at ", frame_text(frame_)); }

void RemoveBoneKeyframeCommand::apply(Document& doc) {
  auto spec = keyframe_spec(doc.project(), file_of(doc));
  BoneRef ref = bone_;
  std::sort(ref.source.begin(), ref.source.end());
  std::sort(ref.target.begin(), ref.target.end());
  auto i = find_bone_keyframe(spec, ref, frame_);
  if (!i) throw Error(cat("meta-bone ", describe(ref), " has no keyframe at ", frame_text(frame_)));
  spec.bones.erase(spec.bones.begin() + static_cast<long>(*i));
  before_ = doc.project().keyframes;
  doc.mutable_project().keyframes = keyframe_spec_to_json(spec);
}

void RemoveBoneKeyframeCommand::revert(Document& doc) { doc.mutable_project().keyframes = before_; }

std::string SetVertexKeyframeCommand::name() const {
  return cat("Keyframe ", side_name(key_.side), " vertex ", key_.vertex, " at ", frame_text(key_.frame));
}

void SetVertexKeyframeCommand::apply(Document& doc) {
  if (!(key_.frame > 0 && key_.frame < 1))
    throw Error(cat("a keyframe lies strictly between frames 0 and 1 (the source and the target); found ", key_.frame));
  if (!key_.position.allFinite()) throw Error("a vertex keyframe's position must be finite");
  doc.model(key_.side).vertex(key_.vertex);  // throws naming the valid range
  auto spec = keyframe_spec(doc.project(), file_of(doc));
  if (auto i = find_vertex_keyframe(spec, key_.side, key_.vertex, key_.frame))
    spec.vertices[*i] = key_;
  else
    spec.vertices.push_back(key_);
  before_ = doc.project().keyframes;
  doc.mutable_project().keyframes = keyframe_spec_to_json(spec);
}

void SetVertexKeyframeCommand::revert(Document& doc) { doc.mutable_project().keyframes = before_; }

std::string RemoveVertexKeyframeCommand::name() const {
  return cat("Remove the keyframe of ", side_name(side_), " vertex ", vertex_, " at ", frame_text(frame_));
}

void RemoveVertexKeyframeCommand::apply(Document& doc) {
  auto spec = keyframe_spec(doc.project(), file_of(doc));
  auto i = find_vertex_keyframe(spec, side_, vertex_, frame_);
  if (!i) throw Error(cat(side_name(side_), " vertex ", vertex_, " has no keyframe at ", frame_text(frame_)));
  spec.vertices.erase(spec.vertices.begin() + static_cast<long>(*i));
  before_ = doc.project().keyframes;
  doc.mutable_project().keyframes = keyframe_spec_to_json(spec);
}

void RemoveVertexKeyframeCommand::revert(Document& doc) { doc.mutable_project().keyframes = before_; }

std::string SetInterpolationSettingsCommand::name() const { return "Change the interpolation settings"; }

void SetInterpolationSettingsCommand::apply(Document& doc) {
  check_time_warp(settings_.time_warp);
  if (settings_.blend_hops < 1) throw Error("blend_hops is a number of edges, at least 1");
  if (!(settings_.blend_distance > 0)) throw Error("blend_distance must be positive");
  auto s = settings_;
  for (auto& cw : s.component_time_warps) {
    std::sort(cw.bone.source.begin(), cw.bone.source.end());
    std::sort(cw.bone.target.begin(), cw.bone.target.end());
    check_bone_ref(doc, cw.bone);
    check_time_warp(cw.warp);
  }
  for (size_t i = 0; i < s.component_time_warps.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (s.component_time_warps[i].bone == s.component_time_warps[j].bone)
        throw Error(cat("two time warps for meta-bone ", describe(s.component_time_warps[i].bone)));
  before_ = doc.project().interpolation;
  doc.mutable_project().interpolation = interpolation_settings_to_json(s);
}

void SetInterpolationSettingsCommand::revert(Document& doc) { doc.mutable_project().interpolation = before_; }

std::string SetMetaMeshSettingsCommand::name() const { return "Change the meta-mesh settings"; }

void SetMetaMeshSettingsCommand::apply(Document& doc) {
  if (auto problem = maps_problem(maps_)) throw Error(*problem);
  if (auto problem = meta_mesh_problem(mesh_)) throw Error(*problem);
  maps_before_ = doc.project().maps;
  mesh_before_ = doc.project().meta_mesh;
  doc.mutable_project().maps = maps_;
  doc.mutable_project().meta_mesh = mesh_;
}

void SetMetaMeshSettingsCommand::revert(Document& doc) {
  doc.mutable_project().maps = maps_before_;
  doc.mutable_project().meta_mesh = mesh_before_;
}

std::string SetPlacementCommand::name() const { return cat(what_, " the ", side_name(side_), " mesh"); }

void SetPlacementCommand::apply(Document& doc) {
  if (auto problem = placement_problem(placement_)) throw Error(cat("the ", side_name(side_), " mesh's placement: ", *problem));
  Project& project = doc.mutable_project();
  MeshSpec& spec = project.mesh(side_);
  MeshModel before = doc.model(side_);
  set_placement(doc.mutable_model(side_), placement_, spec.decomposition);
  spec.placement = placement_;
  before_ = std::move(before);
  skeleton_before_ = project.skeleton;
  // The bones drawn on this side move with the mesh (a section this build cannot read stays).
  try {
    auto skeleton = skeleton_spec_from_json(project.skeleton, "project");
    for (auto& [name, bone] : skeleton.bones[side_index(side_)])
      for (auto& p : bone.points) p = placement_.apply(before_->placement.unapply(p));
    if (!skeleton.bones[side_index(side_)].empty()) project.skeleton = skeleton_spec_to_json(skeleton);
  } catch (const Error&) {
  }
}

void SetPlacementCommand::revert(Document& doc) {
  Project& project = doc.mutable_project();
  project.mesh(side_).placement = before_->placement;
  doc.mutable_model(side_) = std::move(*before_);
  before_.reset();
  project.skeleton = skeleton_before_;
}

}  // namespace mm
