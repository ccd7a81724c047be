#include "core/local/report.h"

#include "core/base/error.h"

namespace mm::local {

namespace {

using Json = nlohmann::ordered_json;

Json indices(const TriMesh& m, const std::vector<VertexHandle>& path) {
  Json list = Json::array();
  for (auto v : path) list.push_back(file_index(m, v));
  return list;
}

Json names(const Document& doc, Side side, const std::vector<ComponentId>& ids) {
  Json list = Json::array();
  for (auto id : ids) {
    if (id < 0) {
      list.push_back("(open boundary)");
      continue;
    }
    const auto* c = doc.model(side).decomposition.find(id);
    list.push_back(c ? c->name : std::to_string(id));
  }
  return list;
}

// The feature vertices on a loop of one side: the vertices of the pair's vertex pairs that lie on it.
std::vector<VertexHandle> feature_vertices(const PairFeatures& pair, const Feature& loop, bool source) {
  std::vector<VertexHandle> out;
  for (auto v : loop.path)
    for (const auto& fp : pair.pairs) {
      if (fp.mixed() || fp.source.type == FeatureType::kLoop) continue;
      const Feature& f = source ? fp.source : fp.target;
      if (f.path.front() == v || f.path.back() == v) {
        out.push_back(v);
        break;
      }
    }
  return out;
}

Json feature_json(const TriMesh& m, const Feature& f, const std::vector<VertexHandle>& loop_vertices) {
  Json j;
  j["type"] = feature_type_name(f.type);
  if (!f.picks.empty())
    j["vertices"] = indices(m, f.picks);
  else if (f.type == FeatureType::kLine)
    j["vertices"] = indices(m, {f.path.front(), f.path.back()});
  else if (f.type == FeatureType::kLoop)
    j["vertices"] = indices(m, loop_vertices);
  else
    j["vertices"] = indices(m, f.path);
  if (f.type != FeatureType::kVertex) j["path"] = indices(m, f.path);
  return j;
}

Json counts(int user, int implied, int assumed) {
  return {{"user", user}, {"implied", implied}, {"assumed", assumed}};
}

}  // namespace

nlohmann::ordered_json local_json(const Document& doc, const LocalStage& stage) {
  const TriMesh& ms = doc.model(Side::kSource).decomposition.mesh();
  const TriMesh& mt = doc.model(Side::kTarget).decomposition.mesh();
  Json pairs = Json::array();
  for (const auto& pair : stage.pairs) {
    Json features = Json::array();
    for (const auto& fp : pair.pairs) {
      Json f;
      f["origin"] = origin_name(fp.origin);
      f["rule"] = rule_name(fp.rule);
      f["reason"] = fp.reason;
      f["user_pair"] = fp.user_index >= 0 ? Json(fp.user_index + 1) : Json(nullptr);
      f["type"] = fp.mixed() ? cat(feature_type_name(fp.source.type), "-", feature_type_name(fp.target.type))
                             : std::string(feature_type_name(fp.source.type));
      f["source"] = feature_json(ms, fp.source, feature_vertices(pair, fp.source, true));
      f["target"] = feature_json(mt, fp.target, feature_vertices(pair, fp.target, false));
      features.push_back(std::move(f));
    }
    Json potential = Json::array();
    for (const auto& pot : pair.potential)
      potential.push_back({{"mesh", side_name(pot.side)},
                           {"across", names(doc, pot.side, pot.across)},
                           {"loop", indices(pot.side == Side::kSource ? ms : mt, pot.loop)},
                           {"note", pot.note},
                           {"blocks_layout", pot.blocks_layout}});
    Json p;
    p["pair"] = pair.name;
    p["source"] = names(doc, Side::kSource, pair.source_components);
    p["target"] = names(doc, Side::kTarget, pair.target_components);
    p["merged_source"] = names(doc, Side::kSource, pair.merged_source);
    p["merged_target"] = names(doc, Side::kTarget, pair.merged_target);
    p["features"] = std::move(features);
    p["potential"] = std::move(potential);
    p["counts"] = counts(pair.count(Origin::kUser), pair.count(Origin::kImplied), pair.count(Origin::kAssumed));
    pairs.push_back(std::move(p));
  }
  Json nulls = Json::array();
  for (const auto& nf : stage.nulls) {
    const TriMesh& m = nf.side == Side::kSource ? ms : mt;
    const TriMesh& other = nf.side == Side::kSource ? mt : ms;
    Json boundaries = Json::array();
    for (const auto& b : nf.boundaries) {
      Json j;
      j["adjacent"] = b.adjacent >= 0 ? names(doc, nf.side, {b.adjacent})[0] : Json(nullptr);
      j["pair"] = b.pair >= 0 ? Json(stage.pairs[b.pair].name) : Json(nullptr);
      j["loop"] = indices(m, b.loop);
      j["counterpart"] = b.counterpart ? feature_json(other, *b.counterpart, {}) : Json(nullptr);
      j["reason"] = b.reason;
      boundaries.push_back(std::move(j));
    }
    nulls.push_back({{"mesh", side_name(nf.side)},
                     {"components", names(doc, nf.side, nf.components)},
                     {"status", nf.merged_into >= 0 ? "merged back into " + stage.pairs[nf.merged_into].name
                                                    : std::string("constructed")},
                     {"boundaries", std::move(boundaries)}});
  }
  Json inactive = Json::array();
  for (const auto& i : stage.inactive) inactive.push_back({{"user_pair", i.user_index + 1}, {"reason", i.reason}});
  Json out;
  out["pairs"] = std::move(pairs);
  out["null"] = std::move(nulls);
  out["inactive"] = std::move(inactive);
  out["counts"] = counts(stage.count(Origin::kUser), stage.count(Origin::kImplied), stage.count(Origin::kAssumed));
  return out;
}

}  // namespace mm::local
