// Issue 21: what a morph does when the correspondence is doubtful, and what it tells the user.
//  - The global stage never pairs the last two components of a leaf whose neighbours contradict
//    the pair (the cut triceratops tail no longer pairs a teat with the tail's tip).
//  - A pair the local stage refuses becomes null components for the morph, with a warning.
//  - A morph of two plain meshes says its correspondence is a guess.
//  - Group names for OBJ and glTF are plain ASCII without spaces; JSON errors are plain words.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/mesh/shapes.h"
#include "core/param/distortion.h"
#include "core/param/fidelity.h"
#include "core/project/morph.h"
#include "tests/demo_projects.h"
#include "tests/exact_overlay.h"
#include "tests/support.h"

using namespace mm;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

std::string names(const Document& doc, Side side, const std::vector<ComponentId>& ids) {
  std::string s;
  for (auto id : ids) s += (s.empty() ? "" : "+") + doc.model(side).decomposition.find(id)->name;
  return s.empty() ? std::string("null") : s;
}

bool has_pair(const Document& doc, const global::CommonGraph& g, const std::string& s, const std::string& t) {
  for (const auto& n : g.nodes)
    if (names(doc, Side::kSource, n.source) == s && names(doc, Side::kTarget, n.target) == t) return true;
  return false;
}

}  // namespace

TEST(DegradedMorph, TheCutTailPairsNoTeatWithTheTailTipAndMorphs) {
  MM_REQUIRE_DEMO_MESHES();
  const Document doc = Document::from_project(test_demo::tail_cut_project(), test::asset(""), "tail-cut.mmproj");
  const GlobalStage global = compute_global(doc);
  EXPECT_TRUE(has_pair(doc, global.common, "tail", "tail-1"));
  for (const auto& n : global.common.nodes) {
    const std::string s = names(doc, Side::kSource, n.source), t = names(doc, Side::kTarget, n.target);
    EXPECT_FALSE(s.rfind("teat", 0) == 0 && t.rfind("tail", 0) == 0) << s << " <-> " << t;
  }
  EXPECT_TRUE(has_pair(doc, global.common, "null", "tail-2")) << "the tip has no counterpart";
  const MorphStage stage = compute_morph(doc);
  EXPECT_GT(stage.result.meta.n_vertices(), 0u);
  for (const auto& w : stage.warnings) EXPECT_THAT(w, Not(HasSubstr("refused"))) << w;
}

// The thesis's Step 8 pairing forced by the user (a constraint teat-back-right <-> tail-2): the
// tail pair is refused by the local stage (its boundary with tail-2 has no counterpart) and nulled.
// The null tail-1, between the body and the paired tail-2, cannot be glued in either (a limit of
// 4.2.6 as built): the error says so together with the refusal that led there and the fix.
TEST(DegradedMorph, ARefusedPairIsNulledAndNamedInTheError) {
  MM_REQUIRE_DEMO_MESHES();
  Project p = test_demo::tail_cut_project();
  p.constraints.push_back({{"teat-back-right"}, {"tail-2"}});
  const Document doc = Document::from_project(std::move(p), test::asset(""), "tail-forced.mmproj");
  try {
    (void)compute_morph(doc);
    FAIL() << "the forced tail pair morphed";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr("this happened after the pair tail \u2194 tail-1 was refused ("));
    EXPECT_THAT(what, HasSubstr("has no counterpart"));
    EXPECT_THAT(what, HasSubstr("pair that boundary with a feature in the component view"));
  }
}

// A global stage with a pair nulled (as compute_morph does for a refused pair) still builds a
// closed, manifold meta-mesh, the nulled components growing out of their attachments (4.2.6).
TEST(DegradedMorph, ANulledPairStillMorphs) {
  const Document doc = Document::open(test::asset("T-U.mmproj"));
  GlobalStage global = compute_global(doc);
  int left = -1;
  for (size_t n = 0; n < global.common.nodes.size(); ++n)
    if (names(doc, Side::kSource, global.common.nodes[n].source) == "left") left = static_cast<int>(n);
  ASSERT_GE(left, 0);
  global.common = global::with_pairs_nulled(global.tree, global.common, {left});
  const MorphStage stage = compute_morph(doc, std::move(global));
  const auto check = check_meta_mesh(stage.result.meta, doc.model(Side::kSource).decomposition.mesh(),
                                     doc.model(Side::kTarget).decomposition.mesh());
  EXPECT_TRUE(check.closed);
  EXPECT_TRUE(check.manifold);
  EXPECT_EQ(stage.result.pairs.size(), 1u);  // right <-> right
}

// with_pairs_nulled on T-U: nulling left <-> left makes the left of the T a null component that
// merges with central-T (adjacent nulls, Heuristic 2), the left of the U a null of its own.
TEST(DegradedMorph, NullingAPairMergesAdjacentNulls) {
  const Document doc = Document::open(test::asset("T-U.mmproj"));
  const GlobalStage global = compute_global(doc);
  int left = -1;
  for (size_t n = 0; n < global.common.nodes.size(); ++n)
    if (names(doc, Side::kSource, global.common.nodes[n].source) == "left") left = static_cast<int>(n);
  ASSERT_GE(left, 0);
  const auto g = global::with_pairs_nulled(global.tree, global.common, {left});
  ASSERT_EQ(g.nodes.size(), 3u);
  EXPECT_TRUE(has_pair(doc, g, "right", "right"));
  EXPECT_TRUE(has_pair(doc, g, "left+central", "null"));
  EXPECT_TRUE(has_pair(doc, g, "null", "left"));
  for (const auto& n : g.nodes)
    if (n.null()) EXPECT_EQ(n.rule, global::PairRule::kRefused);
  // Every connection appears once; each edge joins the nodes of its ends.
  EXPECT_EQ(g.edges.size(), 3u);
  for (const auto& e : g.edges) {
    EXPECT_GE(e.nodes[0], 0);
    EXPECT_GE(e.nodes[1], 0);
  }
}

TEST(DegradedMorph, TwoPlainMeshesWarnThatTheCorrespondenceIsAGuess) {
  const auto dir = test::scratch_dir("degraded-plain");
  std::ofstream(dir / "a.obj") << sphere_obj(12, 20);
  std::ofstream(dir / "b.obj") << cylinder_obj(12, 20);
  std::ofstream(dir / "plain.mmproj")
      << R"({"format": "metamorph-project", "version": 1, "source": {"mesh": "a.obj"}, "target": {"mesh": "b.obj"}})";
  const auto out = dir / "out";
  const auto r = test::run(test::cli() + " morph " + test::quoted(dir / "plain.mmproj") + " --frames 3 --out " + test::quoted(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(test::read_text(out / "report.json"));
  ASSERT_FALSE(report["warnings"].empty());
  EXPECT_THAT(report["warnings"][0].get<std::string>(), HasSubstr("this correspondence is a guess: no components are paired by you and 0 feature pairs"));
  EXPECT_THAT(r.err, HasSubstr("warning: this correspondence is a guess"));
}

// Two one-component meshes with three landmark pairs (like the peer benchmark's pairs): there are no
// components to pair, so the correspondence is the user's, not a guess.
TEST(DegradedMorph, OneComponentMeshesWithThreeLandmarksAreNotAGuess) {
  const auto dir = test::scratch_dir("degraded-landmarks");
  std::ofstream(dir / "a.obj") << sphere_obj(12, 20);
  std::ofstream(dir / "b.obj") << sphere_obj(14, 18, 2.0);
  Project p;
  p.source.mesh = "a.obj";
  p.target.mesh = "b.obj";
  for (const auto& [s, t] : std::vector<std::pair<int, int>>{{0, 0}, {100, 120}, {200, 200}}) {
    FeaturePairSpec f;
    f.source.vertices = {s};
    f.target.vertices = {t};
    p.features.push_back(f);
  }
  const auto stage = compute_morph(Document::from_project(p, dir, "landmarks"));
  for (const auto& w : stage.warnings) EXPECT_EQ(w.find("is a guess"), std::string::npos) << w;
  // Two of them are not enough.
  p.features.pop_back();
  const auto two = compute_morph(Document::from_project(p, dir, "landmarks"));
  ASSERT_FALSE(two.warnings.empty());
  EXPECT_THAT(two.warnings.front(), HasSubstr("this correspondence is a guess: no components are paired by you and 2 feature pairs"));
}

TEST(DegradedMorph, TheDemosMorphWithoutWarningsOfTheCorrespondence) {
  const auto stage = compute_morph(Document::open(test::asset("T-U.mmproj")));
  EXPECT_TRUE(stage.warnings.empty()) << stage.warnings.front();
}

// Issue 15, report.json `param`: the map's distortion figure leaves out null components, and also
// the small ones the local stage merged into a neighbour's pair (the cow's teats and horns, which
// have no counterpart and shrink to where they are attached at the triceratops: they alone gave
// faces of distortion 3000 and a figure of 26.8 on the demo). Each of the six has faces left out,
// every face left out lies on one of them at the source, and T-U, whose null component is a node of
// its own, leaves out nothing more.
// 2026-12-22, remeshed: 26.8 -> 11.8, 384 faces left out; exact overlay: 7.2, 1218 faces.
// On the thesis's harmonic maps: the default low-distortion maps spread the shrinking nulls, whose
// faces then no longer dominate the figure (7.86 with them, 7.79 without).
TEST(DegradedMorph, TheDistortionFigureLeavesOutMergedNullComponents) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = test::open_harmonic(test::asset("cow-triceratops.mmproj"));
  const MorphStage stage = compute_morph(doc);
  const auto& meta = stage.result.meta;
  const auto left_out = merged_null_faces(doc, stage);
  ASSERT_EQ(left_out.size(), meta.n_faces());
  const auto& d = doc.model(Side::kSource).decomposition;
  const TriMesh& mesh = d.mesh();
  int merged = 0;
  std::vector<Eigen::AlignedBox3d> boxes;
  for (const auto& n : stage.local.nulls) {
    if (n.merged_into < 0) continue;
    ASSERT_EQ(n.side, Side::kSource);
    ++merged;
    Eigen::AlignedBox3d box;
    for (auto c : n.components)
      for (auto f : d.faces_of(c))
        for (auto v : mesh.fv_range(f)) box.extend(Eigen::Vector3d(mesh.point(v)[0], mesh.point(v)[1], mesh.point(v)[2]));
    boxes.push_back(box);
  }
  EXPECT_EQ(merged, 6);  // four teats, two horns
  std::vector<int> per_null(boxes.size(), 0);
  int total = 0;
  for (auto f : meta.mesh.faces()) {
    if (!left_out[f.idx()]) continue;
    ++total;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (auto v : meta.mesh.fv_range(f)) centre += meta.source_position[v.idx()] / 3.0;
    bool inside = false;
    for (size_t k = 0; k < boxes.size(); ++k)
      if (boxes[k].exteriorDistance(centre) < 1e-3 * boxes[k].diagonal().norm()) inside = true, ++per_null[k];
    EXPECT_TRUE(inside) << "face " << f.idx() << " at " << centre.transpose() << " is on no merged null component";
  }
  for (size_t k = 0; k < per_null.size(); ++k) EXPECT_GT(per_null[k], 0) << "merged null " << k;
  std::vector<char> judged;
  for (const auto& n : stage.global.common.nodes) judged.push_back(!n.null());
  const auto with = map_distortion(meta, judged), without = map_distortion(meta, judged, left_out);
  EXPECT_EQ(without.faces + without.near_degenerate, with.faces + with.near_degenerate - total);
  EXPECT_LT(without.mean, 0.6 * with.mean);
  const auto check = check_meta_mesh(meta, mesh, doc.model(Side::kTarget).decomposition.mesh());
  const auto report = morph_report(doc, stage, check);
  EXPECT_EQ(report["param"]["merged_null_faces"].get<int>(), total);
  EXPECT_DOUBLE_EQ(report["param"]["distortion"].get<double>(), without.mean);

  const auto tu = Document::open(test::asset("T-U.mmproj"));
  const MorphStage tu_stage = compute_morph(tu);
  const auto tu_left_out = merged_null_faces(tu, tu_stage);
  EXPECT_EQ(std::count(tu_left_out.begin(), tu_left_out.end(), 1), 0);
}

TEST(GroupNames, PlainAsciiWithoutSpaces) {
  EXPECT_EQ(group_name("left \u2194 left"), "left__left");
  EXPECT_EQ(group_name("central \u2194 (none)"), "central__none");
  EXPECT_EQ(group_name("(none) \u2194 ear-left+ear-right"), "none__ear-left+ear-right");
  EXPECT_EQ(group_name("my part \u00e9 \u2194 x"), "my_part____x");  // one '_' per non-ASCII character
  const auto stage = compute_morph(Document::open(test::asset("T-U.mmproj")));
  ASSERT_EQ(stage.group_names.size(), stage.node_names.size());
  for (const auto& g : stage.group_names)
    for (unsigned char c : g) EXPECT_TRUE(c < 128 && !std::isspace(c)) << g;
}

// The frames' figures do not depend on the sampling: t = 0.5 measured among 3 frames or among 11
// gives the same flipped triangles and folds; with --method linear no binding is reported.
TEST(FrameFigures, MeasuredAgainstTheEndsNotThePreviousSample) {
  std::map<int, nlohmann::json> middle;
  for (int frames : {3, 11}) {
    const auto out = test::scratch_dir("frame-figures-" + std::to_string(frames));
    const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) + " --frames " +
                             std::to_string(frames) + " --out " + test::quoted(out));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto report = nlohmann::json::parse(test::read_text(out / "report.json"));
    middle[frames] = report["interpolation"]["frames"][frames / 2];
    EXPECT_DOUBLE_EQ(middle[frames]["t"].get<double>(), 0.5);
    const auto& first = report["interpolation"]["frames"][0];
    EXPECT_EQ(first["flipped_faces"], 0);
    EXPECT_EQ(first["folds"], 0);
    EXPECT_NEAR(first["volume_kept"].get<double>(), 1.0, 1e-9);
  }
  EXPECT_EQ(middle[3]["flipped_faces"], middle[11]["flipped_faces"]);
  EXPECT_EQ(middle[3]["folds"], middle[11]["folds"]);
  EXPECT_DOUBLE_EQ(middle[3]["volume_kept"].get<double>(), middle[11]["volume_kept"].get<double>());

  const auto out = test::scratch_dir("frame-figures-linear");
  const auto r = test::run(test::cli() + " morph " + test::quoted(test::asset("T-U.mmproj")) +
                           " --frames 3 --method linear --out " + test::quoted(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto report = nlohmann::json::parse(test::read_text(out / "report.json"));
  EXPECT_EQ(report["interpolation"]["method"], "linear");
  EXPECT_TRUE(report["interpolation"]["binding"].is_null());
  EXPECT_TRUE(report["interpolation"]["blend"].is_null());
}

TEST(JsonErrors, ATruncatedProjectIsExplainedInPlainWords) {
  const auto dir = test::scratch_dir("json-errors");
  const std::string text = test::read_text(test::asset("T-U.mmproj"));
  std::ofstream(dir / "cut.mmproj") << text.substr(0, text.size() / 2);
  std::ofstream(dir / "bad.mmproj") << "{\"format\": \"metamorph-project\",, }";
  for (const char* name : {"cut.mmproj", "bad.mmproj"}) {
    try {
      (void)Document::open(dir / name);
      FAIL() << name << " opened";
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_THAT(what, Not(HasSubstr("json.exception"))) << what;
      EXPECT_THAT(what, HasSubstr(std::string(name) + ": not valid JSON"));
      EXPECT_THAT(what, HasSubstr("line "));
      if (std::string(name) == "cut.mmproj") EXPECT_THAT(what, HasSubstr("truncated"));
    }
  }
}
