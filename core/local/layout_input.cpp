#include "core/local/layout_input.h"

#include <algorithm>
#include <set>

#include "core/base/error.h"
#include "core/project/pipeline.h"

namespace mm::local {

namespace {
// The sorted names of a pair's own components on one side (without the null components merged back).
std::vector<std::string> own_names(const Document& doc, const PairFeatures& pair, Side side) {
  const auto& dec = doc.model(side).decomposition;
  const auto& merged = side == Side::kSource ? pair.merged_source : pair.merged_target;
  std::vector<std::string> names;
  for (ComponentId id : pair.components(side))
    if (std::find(merged.begin(), merged.end(), id) == merged.end())
      if (const Component* c = dec.find(id)) names.push_back(c->name);
  std::sort(names.begin(), names.end());
  return names;
}

bool link_belongs_to(const Document& doc, const PairFeatures& pair, const LayoutLinkSpec& link) {
  auto s = link.source, t = link.target;
  std::sort(s.begin(), s.end());
  std::sort(t.begin(), t.end());
  return s == own_names(doc, pair, Side::kSource) && t == own_names(doc, pair, Side::kTarget);
}

LayoutLinkHint link_hint(const Document& doc, const LayoutLinkSpec& link, int index) {
  auto vertex = [&](Side side, int file_index) {
    try {
      return doc.model(side).vertex(file_index);
    } catch (const Error&) {
      return VertexHandle();
    }
  };
  LayoutLinkHint hint;
  hint.from = vertex(Side::kSource, link.from);
  hint.to = vertex(Side::kSource, link.to);
  for (int v : link.source_via) hint.source_via.push_back(vertex(Side::kSource, v));
  for (int v : link.target_via) hint.target_via.push_back(vertex(Side::kTarget, v));
  hint.label = cat("layout link ", index + 1);
  hint.tag = index;
  return hint;
}

std::string names_text(const std::vector<std::string>& names) {
  if (names.empty()) return "(none)";
  std::string text;
  for (const auto& n : names) text += (text.empty() ? "" : ", ") + n;
  return text;
}
}  // namespace

LayoutInput to_layout_input(const Document& doc, const PairFeatures& pair) {
  LayoutInput in;
  in.name = pair.name;
  in.source_mesh = &doc.model(Side::kSource).decomposition.mesh();
  in.target_mesh = &doc.model(Side::kTarget).decomposition.mesh();
  for (int k = 0; k < 2; ++k) {
    const Side side = static_cast<Side>(k);
    const auto& dec = doc.model(side).decomposition;
    const auto& comps = pair.components(side);
    const std::set<ComponentId> wanted(comps.begin(), comps.end());
    auto& faces = k == 0 ? in.source_faces : in.target_faces;
    for (size_t f = 0; f < dec.face_labels().size(); ++f)
      if (wanted.count(dec.face_labels()[f])) faces.push_back(dec.mesh().face_handle(static_cast<int>(f)));
  }
  for (const auto& pot : pair.potential)
    if (pot.blocks_layout)
      throw Error(cat(pair.name, ": ", pot.note, "; patch partitioning needs every boundary paired"));
  for (const auto& fp : pair.pairs) {
    if (fp.mixed())
      throw Error(cat(pair.name, ": ",
                      fp.user_index >= 0 ? cat("feature pair ", fp.user_index + 1) : std::string("a pair"), " pairs a ",
                      feature_type_name(fp.source.type), " with a ", feature_type_name(fp.target.type),
                      " (Fig 4.22); the meta-mesh stage opens the line or vertex into a slit loop before patch "
                      "partitioning (docs/local.md), which is not available yet"));
    LayoutFeaturePair lp;
    lp.source = {fp.source.type, fp.source.path};
    lp.target = {fp.target.type, fp.target.path};
    if (fp.source.type == FeatureType::kLoop) {
      // Both loop paths start at the two vertices of one vertex pair on them. build_compatible_layouts
      // splits the loops at their feature vertices by position along each path and needs the first
      // feature vertex of both paths to be the same node (see the report of issue 4).
      for (const auto& vp : pair.pairs) {
        if (vp.source.type == FeatureType::kLoop || vp.mixed()) continue;
        auto s = std::find(lp.source.vertices.begin(), lp.source.vertices.end(), vp.source.path.front());
        auto t = std::find(lp.target.vertices.begin(), lp.target.vertices.end(), vp.target.path.front());
        if (s == lp.source.vertices.end() || t == lp.target.vertices.end()) {
          s = std::find(lp.source.vertices.begin(), lp.source.vertices.end(), vp.source.path.back());
          t = std::find(lp.target.vertices.begin(), lp.target.vertices.end(), vp.target.path.back());
        }
        if (s == lp.source.vertices.end() || t == lp.target.vertices.end()) continue;
        std::rotate(lp.source.vertices.begin(), s, lp.source.vertices.end());
        std::rotate(lp.target.vertices.begin(), t, lp.target.vertices.end());
        break;
      }
    }
    lp.label = fp.user_index >= 0 && fp.origin == Origin::kUser
                   ? cat("feature pair ", fp.user_index + 1)
                   : cat(origin_name(fp.origin), " ", feature_type_name(fp.source.type), " pair (", rule_name(fp.rule), ")");
    in.pairs.push_back(std::move(lp));
  }
  // The user's layout adjustments of this pair (Project::layout_links), matched by the components of
  // its G_st node; a vertex that no longer exists becomes an invalid handle, which the layout reports.
  const auto& links = doc.project().layout_links;
  for (size_t i = 0; i < links.size(); ++i)
    if (link_belongs_to(doc, pair, links[i])) in.links.push_back(link_hint(doc, links[i], static_cast<int>(i)));
  return in;
}

void check_layout_link(const Document& doc, const LayoutLinkSpec& link) {
  const size_t index = doc.project().layout_links.size();
  const std::string who = cat("layout link ", index + 1);
  if (link.source.empty() || link.target.empty())
    throw Error(cat(who, ": name the source and the target components of the component pair it belongs to"));
  // Vertices that do not exist are refused with the valid range (MeshModel::vertex).
  try {
    doc.model(Side::kSource).vertex(link.from);
    doc.model(Side::kSource).vertex(link.to);
    for (int v : link.source_via) doc.model(Side::kSource).vertex(v);
    for (int v : link.target_via) doc.model(Side::kTarget).vertex(v);
  } catch (const Error& e) {
    throw Error(cat(who, ": ", e.what()));
  }
  const auto global = compute_global(doc);
  const auto stage = compute_local(doc, global);
  for (const auto& pair : stage.pairs) {
    if (!link_belongs_to(doc, pair, link)) continue;
    LayoutInput in = to_layout_input(doc, pair);  // with the links the project has
    LayoutLinkHint hint = link_hint(doc, link, static_cast<int>(index));
    hint.required = true;
    in.links.push_back(std::move(hint));
    try {
      const auto layouts = build_compatible_layouts(in);
      // An earlier link that can no longer be honoured says so in skipped_links; this one was required.
      (void)layouts;
    } catch (const Error& e) {
      throw Error(cat(who, ": ", e.what()));
    }
    return;
  }
  throw Error(cat(who, ": no component pair of the correspondence has exactly the source components {",
                  names_text(link.source), "} and the target components {", names_text(link.target),
                  "}; a layout link belongs to one pair of corresponding components"));
}

}  // namespace mm::local
