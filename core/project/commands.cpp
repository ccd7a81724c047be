#include "core/project/commands.h"

#include <algorithm>
#include <set>

#include "core/base/error.h"
#include "core/local/correspondence.h"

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
}

void EditDecompositionCommand::revert(Document& doc) {
  MM_ASSERT(before_.has_value(), "revert without apply");
  doc.mutable_model(side_).decomposition = std::move(*before_);
  before_.reset();
  Project& project = doc.mutable_project();
  project.constraints = constraints_before_;
  project.mesh(side_).colours = colours_before_;
  project.mesh(side_).decomposition.pop_back();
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

}  // namespace mm
