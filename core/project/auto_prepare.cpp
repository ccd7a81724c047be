// Auto-prepare (issue 18): automatic parts, pairs and features; see auto_prepare.h.
#include "core/project/auto_prepare.h"

#include <algorithm>
#include <functional>
#include <limits>
#include <map>

#include "core/base/error.h"
#include "core/local/correspondence.h"

namespace mm {

namespace {

// The side's decomposition as its file gives it, before any edit.
Decomposition initial_decomposition(const MeshModel& model) {
  return Decomposition(model.loaded.mesh, model.loaded.face_group, model.loaded.group_names);
}

// The side's mesh as its file has it (the points MeshModel::file_points keeps, exactly), in its initial
// single component: the parts are found there, so that they do not depend on where the target is
// placed (the skeleton is not exactly invariant under a turn, numerically).
Decomposition unplaced_decomposition(const MeshModel& model) {
  if (model.file_points.empty()) return initial_decomposition(model);  // the mesh is where its file has it
  auto mesh = std::make_shared<TriMesh>(*model.loaded.mesh);
  for (auto v : mesh->vertices()) mesh->set_point(v, to_om(model.file_points[v.idx()]));
  return Decomposition(mesh, model.loaded.face_group, model.loaded.group_names);
}

// The parts' points and directions where the placement puts them (for pairing in the morph's space).
void place(AutoParts& parts, const Placement& p) {
  for (auto& part : parts.parts) {
    part.attach = p.apply(part.attach);
    part.centroid = p.apply(part.centroid);
    part.direction = p.apply_direction(part.direction);
    part.length *= p.scale;
    part.radius *= p.scale;
  }
  parts.down = p.apply_direction(parts.down);
  parts.front = p.apply_direction(parts.front);
}

// The cuts (found in the file's coordinates, which a project's cut edits are in; apply_edit places
// them), then the body renamed "body".
std::vector<DecompositionEdit> edits_of(const AutoParts& parts) {
  std::vector<DecompositionEdit> out;
  for (const auto& cut : parts.cuts) {
    CutEdit e;
    e.component = cut.component;
    e.point = cut.plane.point;
    e.normal = cut.plane.normal;
    e.seed = cut.seed;
    e.above = cut.above;
    e.below = cut.below;
    out.push_back(e);
  }
  const std::string& body = parts.parts.front().name;
  const bool body_free = std::none_of(parts.parts.begin(), parts.parts.end(), [](const AutoPart& a) { return a.name == "body"; });
  if (!parts.cuts.empty() && body != "body" && body_free) out.push_back(RenameEdit{body, "body"});
  return out;
}

// The best assignment between `a` and `b` (indices into the sides' parts) by `cost`: every pairing of
// min(|a|, |b|) of them is tried (the caller keeps both at seven or fewer).
std::vector<std::pair<int, int>> best_assignment(const std::vector<int>& a, const std::vector<int>& b,
                                                 const std::function<double(int, int)>& cost) {
  const bool swap = a.size() > b.size();
  const std::vector<int>& small = swap ? b : a;
  const std::vector<int>& large = swap ? a : b;
  std::vector<std::pair<int, int>> best, current;
  double best_cost = std::numeric_limits<double>::infinity();
  std::vector<char> used(large.size(), 0);
  std::function<void(size_t, double)> search = [&](size_t k, double sum) {
    if (sum >= best_cost) return;
    if (k == small.size()) {
      best_cost = sum;
      best = current;
      return;
    }
    for (size_t j = 0; j < large.size(); ++j) {
      if (used[j]) continue;
      used[j] = 1;
      const int s = swap ? large[j] : small[k], t = swap ? small[k] : large[j];
      current.push_back({s, t});
      search(k + 1, sum + cost(s, t));
      current.pop_back();
      used[j] = 0;
    }
  };
  search(0, 0);
  return best;
}

}  // namespace

AutoPrepared auto_prepare(const Document& doc) {
  AutoPrepared out;
  bool both = true;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const MeshModel& model = doc.model(side);
    const Decomposition unplaced = unplaced_decomposition(model);
    auto& parts = out.parts[side_index(side)];
    if (unplaced.components().size() != 1) {
      out.notes.push_back(cat("the ", side_name(side), " mesh has ", unplaced.components().size(),
                              " OBJ groups, which are kept as its parts (automatic parts start from one piece)"));
      both = false;
      std::vector<DecompositionEdit> keep = doc.project().mesh(side).decomposition;
      out.edits[side_index(side)] = std::move(keep);
      continue;
    }
    parts = auto_parts(unplaced, unplaced.components().front().id);
    for (const auto& n : parts.notes) out.notes.push_back(cat("the ", side_name(side), " mesh: ", n));
    out.edits[side_index(side)] = edits_of(parts);
    place(parts, model.placement);
    // Names after the rename the edits end with.
    if (!out.edits[side_index(side)].empty() &&
        std::holds_alternative<RenameEdit>(out.edits[side_index(side)].back())) {
      const std::string old = parts.parts.front().name;
      for (auto& p : parts.parts) {
        if (p.name == old) p.name = "body";
        if (p.parent == old) p.parent = "body";
      }
    }
    if (parts.parts.size() == 1) both = false;
  }
  if (!both) {
    out.notes.push_back("nothing was paired automatically: that needs automatic parts on both meshes");
    return out;
  }

  const auto& s = out.parts[0].parts;
  const auto& t = out.parts[1].parts;
  const double size = bounding_box_diagonal(*doc.model(Side::kSource).loaded.mesh);
  const Eigen::Vector3d sc = s.front().centroid, tc = t.front().centroid;
  auto cost = [&](int i, int j) { return ((s[i].attach - sc) - (t[j].attach - tc)).norm() / size; };
  std::vector<std::pair<int, int>> pairs{{0, 0}};
  // A neck on one side only: it goes with its head, {neck, head} <-> {head}, so that the body's
  // boundary with it meets the other body's boundary with the head.
  auto only = [](const std::vector<AutoPart>& list, PartKind kind) {
    int found = -1, count = 0;
    for (size_t i = 1; i < list.size(); ++i)
      if (list[i].kind == kind) found = static_cast<int>(i), ++count;
    return count == 1 ? found : -1;
  };
  auto count = [](const std::vector<AutoPart>& list, PartKind kind) {
    return std::count_if(list.begin(), list.end(), [&](const AutoPart& p) { return p.kind == kind; });
  };
  int source_neck = -1, target_neck = -1;  // paired with the head
  if (only(s, PartKind::kHead) >= 0 && only(t, PartKind::kHead) >= 0) {
    if (count(s, PartKind::kNeck) == 1 && count(t, PartKind::kNeck) == 0) source_neck = only(s, PartKind::kNeck);
    if (count(t, PartKind::kNeck) == 1 && count(s, PartKind::kNeck) == 0) target_neck = only(t, PartKind::kNeck);
  }
  for (PartKind kind : {PartKind::kHead, PartKind::kNeck, PartKind::kTail, PartKind::kLeg, PartKind::kHorn,
                        PartKind::kEar, PartKind::kLimb}) {
    std::vector<int> a, b;
    for (size_t i = 1; i < s.size(); ++i)
      if (s[i].kind == kind) a.push_back(static_cast<int>(i));
    for (size_t j = 1; j < t.size(); ++j)
      if (t[j].kind == kind) b.push_back(static_cast<int>(j));
    if (a.empty() || b.empty()) continue;
    if (a.size() > 7 || b.size() > 7) {
      out.notes.push_back(cat("the ", a.size(), " and ", b.size(), " parts of kind ", part_kind_name(kind),
                              " were not paired: too many to match"));
      continue;
    }
    for (const auto& pr : best_assignment(a, b, cost)) pairs.push_back(pr);
  }
  for (const auto& [i, j] : pairs) {
    std::vector<std::string> a{s[i].name}, b{t[j].name};
    if (s[i].kind == PartKind::kHead && source_neck >= 0) a.push_back(s[source_neck].name);
    if (t[j].kind == PartKind::kHead && target_neck >= 0) b.push_back(t[target_neck].name);
    out.constraints.push_back({a, b});
    out.pair_kinds.push_back({s[i].kind, cat(s[i].name, " <-> ", t[j].name)});
    if (i == 0 || !s[i].tip.is_valid() || !t[j].tip.is_valid()) continue;
    FeaturePairSpec f;
    f.source.type = f.target.type = FeatureType::kVertex;
    f.source.vertices = {file_index(*doc.model(Side::kSource).loaded.mesh, s[i].tip)};
    f.target.vertices = {file_index(*doc.model(Side::kTarget).loaded.mesh, t[j].tip)};
    out.features.push_back(f);
    out.feature_parts.push_back(cat(s[i].name, " <-> ", t[j].name));
  }
  // A part without a counterpart of its kind joins the group of the part it was cut from (an ear
  // with its head, a tail with the body): the global stage then grows it out of there (a null
  // component, thesis 4.1) instead of pairing it with a leftover part of another kind.
  for (Side side : {Side::kSource, Side::kTarget}) {
    const auto& list = side == Side::kSource ? s : t;
    const int neck = side == Side::kSource ? source_neck : target_neck;
    std::vector<std::string> folded;
    for (size_t i = 1; i < list.size(); ++i) {
      const bool paired = static_cast<int>(i) == neck || std::any_of(pairs.begin(), pairs.end(), [&](const std::pair<int, int>& pr) {
        return static_cast<size_t>(side == Side::kSource ? pr.first : pr.second) == i;
      });
      if (paired) continue;
      std::string up = list[i].parent;
      for (int guard = 0; !up.empty() && guard < static_cast<int>(list.size()); ++guard) {
        auto holds = [&](const Constraint& c) {
          const auto& g = side == Side::kSource ? c.source : c.target;
          return std::find(g.begin(), g.end(), up) != g.end();
        };
        if (auto c = std::find_if(out.constraints.begin(), out.constraints.end(), holds); c != out.constraints.end()) {
          (side == Side::kSource ? c->source : c->target).push_back(list[i].name);
          folded.push_back(cat(list[i].name, " with ", up));
          break;
        }
        const auto parent = std::find_if(list.begin(), list.end(), [&](const AutoPart& p) { return p.name == up; });
        up = parent == list.end() ? std::string() : parent->parent;
      }
    }
    if (!folded.empty()) {
      std::string which;
      for (const auto& f : folded) which += (which.empty() ? "" : ", ") + f;
      out.notes.push_back(cat(folded.size(), " part(s) of the ", side_name(side),
                              " mesh have no counterpart of their kind and go with the part they were cut from (", which,
                              "), out of which they grow in the morph"));
    }
  }
  return out;
}

void AutoPrepareCommand::apply(Document& doc) {
  if (!prepared_) prepared_ = auto_prepare(doc);
  notes_ = prepared_->notes;
  project_before_ = doc.project();
  source_before_ = doc.model(Side::kSource);
  target_before_ = doc.model(Side::kTarget);
  auto restore = [&] {
    doc.mutable_project() = *project_before_;
    doc.mutable_model(Side::kSource) = *source_before_;
    doc.mutable_model(Side::kTarget) = *target_before_;
  };
  try {
    Project& project = doc.mutable_project();
    for (Side side : {Side::kSource, Side::kTarget}) {
      const auto& edits = prepared_->edits[side_index(side)];
      MeshModel model = doc.model(side);
      model.decomposition = initial_decomposition(model);
      for (size_t i = 0; i < edits.size(); ++i) {
        try {
          apply_edit(model, edits[i]);
        } catch (const Error& e) {
          throw Error(cat("automatic ", side_name(side), " edit ", i + 1, " (", describe(edits[i]), ") fails: ", e.what()));
        }
      }
      doc.mutable_model(side) = std::move(model);
      project.mesh(side).decomposition = edits;
      // Colours of components that no longer exist go.
      auto& colours = project.mesh(side).colours;
      for (auto it = colours.begin(); it != colours.end();)
        it = doc.model(side).decomposition.find(it->first) ? std::next(it) : colours.erase(it);
    }
    if (!project.layout_links.empty())
      notes_.push_back(cat(project.layout_links.size(), " layout link(s) named the old components and were removed (undo brings them back)"));
    if (!project.skeleton.is_null() || !project.keyframes.is_null())
      notes_.push_back("the user bones and keyframes named the old components and were removed (undo brings them back)");
    project.layout_links.clear();
    project.skeleton = nullptr;
    project.keyframes = nullptr;
    project.constraints = prepared_->constraints;
    project.features.clear();
    check_references(project, doc.model(Side::kSource), doc.model(Side::kTarget), "auto-prepare");
    for (size_t k = 0; k < prepared_->features.size(); ++k) {
      try {
        local::check_feature_pair(doc, prepared_->features[k]);
        project.features.push_back(prepared_->features[k]);
      } catch (const Error& e) {
        notes_.push_back(cat("the tip pair of ", prepared_->feature_parts[k], " was left out: ", e.what()));
      }
    }
  } catch (...) {
    restore();
    throw;
  }
}

void AutoPrepareCommand::revert(Document& doc) {
  doc.mutable_project() = std::move(*project_before_);
  doc.mutable_model(Side::kSource) = std::move(*source_before_);
  doc.mutable_model(Side::kTarget) = std::move(*target_before_);
  project_before_.reset();
  source_before_.reset();
  target_before_.reset();
}

}  // namespace mm
