#include "core/patches/report.h"

namespace mm {

namespace {

nlohmann::ordered_json vertex_json(const RegionMesh& region, VertexHandle v) {
  const int index = file_index(region.mesh(), v);
  if (index >= 0) return index;
  const auto& p = region.mesh().point(v);
  return nlohmann::ordered_json::array({p[0], p[1], p[2]});
}

const char* kind_name(SideKind k) {
  switch (k) {
    case SideKind::kLoopArc: return "loop-arc";
    case SideKind::kLineSegment: return "line-segment";
    case SideKind::kInterLink: return "link";
  }
  return "link";
}

}  // namespace

nlohmann::ordered_json layout_json(const CompatibleLayouts& l) {
  nlohmann::ordered_json j;
  j["status"] = "compatible";
  nlohmann::ordered_json patches = nlohmann::ordered_json::array();
  for (const auto& p : l.source.patches) {
    nlohmann::ordered_json corners = nlohmann::ordered_json::array();
    for (int n : p.corners)
      corners.push_back({vertex_json(l.source.region, l.source.nodes[n]), vertex_json(l.target.region, l.target.nodes[n])});
    nlohmann::ordered_json darts = nlohmann::ordered_json::array();
    for (int d : p.darts) darts.push_back({{"side", dart_side(d)}, {"reversed", dart_reversed(d)}});
    patches.push_back({{"corners", corners}, {"boundary", darts}});
  }
  j["patches"] = patches;
  nlohmann::ordered_json sides = nlohmann::ordered_json::array();
  for (size_t s = 0; s < l.source.sides.size(); ++s) {
    nlohmann::ordered_json src = nlohmann::ordered_json::array(), tgt = nlohmann::ordered_json::array();
    for (auto v : l.source.sides[s].path) src.push_back(vertex_json(l.source.region, v));
    for (auto v : l.target.sides[s].path) tgt.push_back(vertex_json(l.target.region, v));
    sides.push_back({{"kind", kind_name(l.source.sides[s].kind)},
                     {"from", l.source.sides[s].from},
                     {"to", l.source.sides[s].to},
                     {"source", src},
                     {"target", tgt}});
  }
  j["sides"] = sides;
  j["links"] = {{"first_tree", l.first_tree_links},
                {"second_tree", l.second_tree_links},
                {"splitting", l.splitting_links},
                {"user", l.hinted_links}};
  // The user's layout links that could not be honoured (a later edit made them stale), with why.
  if (!l.skipped_links.empty()) {
    auto skipped = nlohmann::ordered_json::array();
    for (const auto& s : l.skipped_links) skipped.push_back(s.reason);
    j["skipped_layout_links"] = skipped;
  }
  j["refinement_vertices"] = {{"source", l.source.region.added_vertices()}, {"target", l.target.region.added_vertices()}};
  return j;
}

}  // namespace mm
