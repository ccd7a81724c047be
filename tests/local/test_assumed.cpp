// Assumed local-level correspondence (4.2.3): recomputed from scratch when the user's pairs change,
// never replacing a user pair; parallel connections re-assigned after a user pair (mug-donut,
// Fig 4.17); a pair without features gets the principal-axes set; mixed pairs (Fig 4.22).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "core/local/layout_input.h"
#include "core/local/report.h"
#include "core/mesh/shapes.h"
#include "tests/local/helpers.h"

using namespace mm;
using local::Origin;
using local::Rule;
using ::testing::HasSubstr;

namespace {

std::string stage_text(const Document& doc) {
  return local::local_json(doc, test::stage_of(doc)).dump();
}

// A torus around z (major radius 2, minor 0.7) in two groups, `a` for u in [0, pi) and `b` for
// [pi, 2 pi): the two halves meet along two loops, at u = 0 and u = pi. Vertex i * nv + j is at
// u = 2 pi i / nu (+ `phase`), v = 2 pi j / nv.
std::string torus_obj(int nu, int nv, double phase) {
  std::ostringstream obj;
  obj.precision(17);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu + phase, v = 2 * M_PI * j / nv;
      obj << "v " << (2 + 0.7 * std::cos(v)) * std::cos(u) << " " << (2 + 0.7 * std::cos(v)) * std::sin(u) << " "
          << 0.7 * std::sin(v) << "\n";
    }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv) + 1; };
  for (const char* group : {"a", "b"}) {
    obj << "g " << group << "\n";
    for (int i = group[0] == 'a' ? 0 : nu / 2; i < (group[0] == 'a' ? nu / 2 : nu); ++i)
      for (int j = 0; j < nv; ++j) {
        obj << "f " << id(i, j) << " " << id(i + 1, j) << " " << id(i + 1, j + 1) << "\n";
        obj << "f " << id(i, j) << " " << id(i + 1, j + 1) << " " << id(i, j + 1) << "\n";
      }
  }
  return obj.str();
}

Document two_tori(const std::string& test_name, std::vector<FeaturePairSpec> features) {
  const auto dir = test::scratch_dir(test_name);
  std::ofstream(dir / "mug.obj") << torus_obj(16, 8, 0);
  std::ofstream(dir / "donut.obj") << torus_obj(20, 10, 0.05);
  Project p;
  p.source.mesh = "mug.obj";
  p.target.mesh = "donut.obj";
  p.constraints = {{{"a"}, {"a"}}, {{"b"}, {"b"}}};
  p.features = std::move(features);
  return Document::from_project(std::move(p), dir, "tori.mmproj");
}

// The x coordinate of a loop's centroid: +2 for the loop at u = 0, -2 for the one at u = pi.
double loop_x(const Document& doc, Side side, const std::vector<VertexHandle>& loop) {
  double x = 0;
  for (auto v : loop) x += doc.model(side).decomposition.mesh().point(v)[0];
  return x / static_cast<double>(loop.size());
}

}  // namespace

// Assumed pairs are derived, never stored: adding a user pair removes the ones it makes unnecessary
// and recomputes the rest; undoing it brings the old ones back exactly; the user pair stays as given.
TEST(AssumedPairs, RecomputedWhenTheUserAddsAPair) {
  auto doc = test::demo_with("T-U.mmproj", {});
  const std::string before = stage_text(doc);
  {
    const auto stage = test::stage_of(doc);
    const auto& left = test::pair_named(doc, stage, "left");
    EXPECT_EQ(test::count_rule(left, Rule::kTip), 1);  // one feature per side: the tips (Fig 4.16)
    EXPECT_EQ(test::count_rule(left, Rule::kLoopNearestFeature), 1);
    EXPECT_EQ(test::count_rule(left, Rule::kLoopOpposite), 1);
    EXPECT_EQ(left.count(Origin::kUser), 0);
  }
  const FeaturePairSpec line{{FeatureType::kLine, {6, 7}}, {FeatureType::kLine, {81, 1}}};
  doc.execute(std::make_unique<AddFeaturePairCommand>(line));
  ASSERT_EQ(doc.project().features.size(), 1u);
  EXPECT_EQ(doc.project().features[0], line) << "the user's pair is stored as given";
  {
    const auto stage = test::stage_of(doc);
    const auto& left = test::pair_named(doc, stage, "left");
    EXPECT_EQ(left.count(Origin::kUser), 1);
    EXPECT_EQ(test::count_rule(left, Rule::kTip), 0) << "two features now: the tip assumption is gone";
    EXPECT_EQ(test::count_rule(left, Rule::kLoopNearestFeature), 0) << "the line's end aligns the loop now";
    ASSERT_EQ(test::count_rule(left, Rule::kLoopOpposite), 1);
    const auto* user = test::find_rule(left, Rule::kUser);
    EXPECT_EQ(test::indices(doc, Side::kSource, user->source.path), (std::vector<int>{6, 7}));
    EXPECT_EQ(test::indices(doc, Side::kTarget, user->target.picks), (std::vector<int>{81, 1}));
    // The opposite pair is now computed from the user's line end.
    const auto* opposite = test::find_rule(left, Rule::kLoopOpposite);
    EXPECT_EQ(test::indices(doc, Side::kSource, opposite->source.path), std::vector<int>{19});
    EXPECT_EQ(test::indices(doc, Side::kTarget, opposite->target.path), std::vector<int>{83});
    // No assumed pair uses a vertex the user paired.
    for (const auto& fp : left.pairs)
      if (fp.origin == Origin::kAssumed) {
        EXPECT_NE(fp.source.path[0], user->source.path.front());
        EXPECT_NE(fp.target.path[0], user->target.path.front());
      }
    // The right pair is recomputed too: its loop shares the U boundary with the left's.
    const auto& right = test::pair_named(doc, stage, "right");
    EXPECT_EQ(test::count_rule(right, Rule::kSharedLoop), 2);
  }
  doc.undo();
  EXPECT_EQ(stage_text(doc), before) << "undoing the user pair brings back exactly the old assumptions";
  doc.redo();
  EXPECT_NE(stage_text(doc), before);
}

// On the cow: a user vertex pair on the neck boundary replaces the assumed nearest-feature pair
// there, in both the body and the head pair (carried across, 4.2.2), and the opposite pair follows.
TEST(AssumedPairs, UserVertexOnASharedBoundary) {
  MM_REQUIRE_DEMO_MESHES();
  auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto before = test::stage_of(doc);
  const auto& body_before = test::pair_named(doc, before, "body");
  const int neck = [&] {
    for (size_t i = 0; i < before.loop_pairs.size(); ++i)
      if (before.loop_pairs[i].pairs.size() == 2 && test::index_set(doc, Side::kSource, before.loop_pairs[i].source) ==
                                                        test::boundary_between(doc, Side::kSource, "body", "head"))
        return static_cast<int>(i);
    return -1;
  }();
  ASSERT_GE(neck, 0);
  // Pick the loop vertices a quarter of the way round from the assumed ones.
  const auto& lp = before.loop_pairs[neck];
  auto quarter = [](const std::vector<VertexHandle>& loop, VertexHandle from) {
    const size_t at = std::find(loop.begin(), loop.end(), from) - loop.begin();
    return loop[(at + loop.size() / 4) % loop.size()];
  };
  const VertexHandle s = quarter(lp.source, lp.vertices[0].source), t = quarter(lp.target, lp.vertices[0].target);
  const FeaturePairSpec pair{{FeatureType::kVertex, {file_index(doc.model(Side::kSource).decomposition.mesh(), s)}},
                             {FeatureType::kVertex, {file_index(doc.model(Side::kTarget).decomposition.mesh(), t)}}};
  doc.execute(std::make_unique<AddFeaturePairCommand>(pair));
  const auto after = test::stage_of(doc);
  const auto& body = test::pair_named(doc, after, "body");
  const auto& head = test::pair_named(doc, after, "head");
  EXPECT_EQ(body.count(Origin::kUser) + head.count(Origin::kUser), 1);
  EXPECT_EQ(test::count_rule(body, Rule::kCarriedAcross) + test::count_rule(head, Rule::kCarriedAcross), 1);
  const auto& neck_after = after.loop_pairs[neck];
  ASSERT_EQ(neck_after.vertices.size(), 2u);
  EXPECT_EQ(neck_after.vertices[0].origin, Origin::kUser);
  EXPECT_EQ(neck_after.vertices[0].source, s);
  EXPECT_EQ(neck_after.vertices[0].target, t);
  EXPECT_EQ(neck_after.vertices[1].rule, Rule::kLoopOpposite);
  // The other loops of the body keep two vertex pairs each and the loop pairs stay implied.
  EXPECT_EQ(test::count_rule(body, Rule::kConnectionPair), test::count_rule(body_before, Rule::kConnectionPair));
  for (const auto& l : after.loop_pairs) EXPECT_EQ(l.vertices.size(), 2u);
  // Layouts still glue: both pairs list the same vertex pairs on the neck.
  for (const auto* p : {&body, &head}) {
    int on_neck = 0;
    for (const auto& fp : p->pairs)
      if (fp.loop_pair == neck && fp.source.type == FeatureType::kVertex) ++on_neck;
    bool user_here = false;
    for (const auto& fp : p->pairs) user_here |= fp.origin == Origin::kUser || fp.rule == Rule::kCarriedAcross;
    EXPECT_TRUE(user_here);
    EXPECT_EQ(on_neck, 1) << "the opposite pair; the user vertex is listed as the user's (or carried) pair";
  }
}

// Fig 4.17 (mug and donut): two connections between the same two components. G_st pairs them by
// position; when the user pairs a boundary with the other one, the remaining boundaries are
// re-assigned consistently with it.
TEST(AssumedPairs, ParallelConnectionsFollowTheUsersPair) {
  {
    const auto doc = two_tori("tori-plain", {});
    const auto stage = test::stage_of(doc);
    ASSERT_EQ(stage.pairs.size(), 2u);
    for (const auto& pair : stage.pairs) {
      EXPECT_EQ(test::count_rule(pair, Rule::kConnectionPair), 2) << pair.name;
      for (const auto& fp : pair.pairs)
        if (fp.rule == Rule::kConnectionPair)  // by position: the loop at x = +2 with the one at x = +2
          EXPECT_GT(loop_x(doc, Side::kSource, fp.source.path) * loop_x(doc, Side::kTarget, fp.target.path), 0);
    }
  }
  // The user pairs the source loop at u = 0 (x = +2) with the target loop at u = pi (x = -2): three
  // picks on each boundary name it.
  const FeaturePairSpec swap{{FeatureType::kLoop, {0, 1, 2}}, {FeatureType::kLoop, {100, 101, 102}}};
  const auto doc = two_tori("tori-swapped", {swap});
  const auto stage = test::stage_of(doc);
  EXPECT_TRUE(stage.inactive.empty()) << stage.inactive[0].reason;
  for (const auto& pair : stage.pairs) {
    SCOPED_TRACE(pair.name);
    EXPECT_EQ(test::count_rule(pair, Rule::kConnectionPair), 0);
    ASSERT_EQ(test::count_rule(pair, Rule::kParallelConnections), 1);
    const auto* user =
        pair.pairs[0].origin == Origin::kUser ? &pair.pairs[0] : test::find_rule(pair, Rule::kCarriedAcross);
    ASSERT_NE(user, nullptr);
    EXPECT_GT(loop_x(doc, Side::kSource, user->source.path), 0);
    EXPECT_LT(loop_x(doc, Side::kTarget, user->target.path), 0);
    const auto* rest = test::find_rule(pair, Rule::kParallelConnections);
    EXPECT_EQ(rest->origin, Origin::kAssumed);
    EXPECT_LT(loop_x(doc, Side::kSource, rest->source.path), 0);
    EXPECT_GT(loop_x(doc, Side::kTarget, rest->target.path), 0);
    // Patch partitioning accepts it (each half torus is a tube, a sphere with two holes).
    const auto layouts = build_compatible_layouts(local::to_layout_input(doc, pair));
    EXPECT_EQ(layout_problem(layouts), "");
  }
}

// A component pair with no feature at all (two whole spheres): three vertex pairs at the extremes
// of the matched principal axes, enough for patch partitioning.
TEST(AssumedPairs, PrincipalAxesForAPairWithoutFeatures) {
  const auto dir = test::scratch_dir("local-spheres");
  // Ellipsoids target: the sphere stretched along x, so the first axes are well defined.
  {
    std::istringstream in(sphere_obj(10, 14, 1.0));
    std::ofstream out(dir / "b.obj");
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("v ", 0) == 0) {
        std::istringstream v(line.substr(2));
        double x, y, z;
        v >> x >> y >> z;
        out << "v " << 2 * x << " " << 1.3 * y << " " << z << "\n";
      } else {
        out << line << "\n";
      }
    }
  }
  {
    std::istringstream in(sphere_obj(8, 12, 1.0));
    std::ofstream out(dir / "a.obj");
    std::string line;
    while (std::getline(in, line)) {
      if (line.rfind("v ", 0) == 0) {
        std::istringstream v(line.substr(2));
        double x, y, z;
        v >> x >> y >> z;
        out << "v " << 1.5 * x << " " << 1.2 * y << " " << z << "\n";
      } else {
        out << line << "\n";
      }
    }
  }
  Project p;
  p.source.mesh = "a.obj";
  p.target.mesh = "b.obj";
  const auto doc = Document::from_project(p, dir, "spheres.mmproj");
  const auto stage = test::stage_of(doc);
  ASSERT_EQ(stage.pairs.size(), 1u);
  const auto& pair = stage.pairs[0];
  ASSERT_EQ(pair.pairs.size(), 3u);
  for (const auto& fp : pair.pairs) {
    EXPECT_EQ(fp.origin, Origin::kAssumed);
    EXPECT_EQ(fp.rule, Rule::kPrincipalAxes);
  }
  // The first pair: the +x ends of both (the longest axis, oriented alike); the second the -x ends.
  const auto& ms = doc.model(Side::kSource).decomposition.mesh();
  const auto& mt = doc.model(Side::kTarget).decomposition.mesh();
  const auto xs0 = ms.point(pair.pairs[0].source.path[0])[0], xt0 = mt.point(pair.pairs[0].target.path[0])[0];
  EXPECT_NEAR(std::abs(xs0), 1.5, 1e-9);
  EXPECT_NEAR(std::abs(xt0), 2.0, 1e-9);
  EXPECT_GT(xs0 * xt0, 0);
  EXPECT_LT(ms.point(pair.pairs[1].source.path[0])[0] * xs0, 0);
  const auto layouts = build_compatible_layouts(local::to_layout_input(doc, pair));
  EXPECT_EQ(layout_problem(layouts), "");
}

// Fig 4.22: the boundary of a component without counterpart (a teat) paired with a vertex of the
// other mesh's body says where it shrinks to. The teat is then constructed (4.2.6, first case)
// instead of merged back; patch partitioning needs the slit of docs/local.md, which the meta-mesh
// stage makes: to_layout_input says so.
TEST(MixedPairs, TeatBoundaryWithABodyVertex) {
  MM_REQUIRE_DEMO_MESHES();
  auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto teat = test::boundary_between(doc, Side::kSource, "body", "teat-front-left");
  std::vector<int> picks(teat.begin(), teat.end());
  picks.resize(3);
  const int belly = test::interior_vertex(doc, Side::kTarget, "body", 40);
  const FeaturePairSpec mixed{{FeatureType::kLoop, picks}, {FeatureType::kVertex, {belly}}};
  doc.execute(std::make_unique<AddFeaturePairCommand>(mixed));
  const auto stage = test::stage_of(doc);
  const auto& body = test::pair_named(doc, stage, "body");
  const local::FeaturePair* pair = nullptr;
  for (const auto& fp : body.pairs)
    if (fp.mixed()) pair = &fp;
  ASSERT_NE(pair, nullptr);
  EXPECT_EQ(pair->origin, Origin::kUser);
  EXPECT_EQ(pair->source.type, FeatureType::kLoop);
  EXPECT_TRUE(pair->source.boundary);
  EXPECT_EQ(test::index_set(doc, Side::kSource, pair->source.path), teat);
  EXPECT_EQ(test::indices(doc, Side::kTarget, pair->target.path), std::vector<int>{belly});
  // The teat stays a component of its own (constructed), the other three merge back.
  EXPECT_EQ(body.merged_source.size(), 3u);
  EXPECT_EQ(body.potential.size(), 3u);
  int constructed = 0;
  for (const auto& n : stage.nulls)
    if (n.merged_into < 0) {
      ++constructed;
      ASSERT_EQ(n.boundaries.size(), 1u);
      ASSERT_TRUE(n.boundaries[0].counterpart.has_value());
      EXPECT_EQ(n.boundaries[0].counterpart->type, FeatureType::kVertex);
    }
  EXPECT_EQ(constructed, 1);
  // The CLI reports the type as "loop-vertex".
  const auto json = local::local_json(doc, stage);
  bool reported = false;
  for (const auto& p : json["pairs"])
    for (const auto& f : p["features"]) reported |= f["type"] == "loop-vertex";
  EXPECT_TRUE(reported);
  EXPECT_THAT([&] { local::to_layout_input(doc, body); }, ::testing::ThrowsMessage<Error>(HasSubstr("slit")));
  // A boundary between corresponding components cannot be paired with a vertex.
  const auto neck = test::boundary_between(doc, Side::kSource, "body", "head");
  std::vector<int> neck_picks(neck.begin(), neck.end());
  neck_picks.resize(3);
  const std::string text = doc.text();
  EXPECT_THAT(
      [&] {
        doc.execute(std::make_unique<AddFeaturePairCommand>(
            FeaturePairSpec{{FeatureType::kLoop, neck_picks}, {FeatureType::kVertex, {belly}}}));
      },
      ::testing::ThrowsMessage<Error>(HasSubstr("can only be paired with a boundary")));
  EXPECT_EQ(doc.text(), text);
}
