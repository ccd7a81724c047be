#include "core/local/layout_input.h"

#include <algorithm>
#include <set>

#include "core/base/error.h"

namespace mm::local {

namespace {
const char* type_name(FeatureType t) {
  return t == FeatureType::kVertex ? "vertex" : t == FeatureType::kLine ? "line" : "loop";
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
                      type_name(fp.source.type), " with a ", type_name(fp.target.type),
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
                   : cat(origin_name(fp.origin), " ", type_name(fp.source.type), " pair (", rule_name(fp.rule), ")");
    in.pairs.push_back(std::move(lp));
  }
  return in;
}

}  // namespace mm::local
