// The user's layout adjustments (thesis 4.2.4, last paragraph; issue 5 item 5): a link between two
// feature vertices that the automatic layout did not join, a link re-routed through a picked vertex,
// refusals with the reason, and the project commands with undo.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>

#include "core/base/error.h"
#include "core/local/layout_input.h"
#include "core/patches/layout.h"
#include "core/project/commands.h"
#include "core/project/pipeline.h"
#include "tests/support.h"

using namespace mm;
using ::testing::HasSubstr;

namespace {

// The layout input of the cow-triceratops body pair (many feature vertices: legs, head, tail).
struct BodyPair {
  Document doc = Document::open(test::asset("cow-triceratops.mmproj"));
  LayoutInput input;
  CompatibleLayouts plain;
  BodyPair() : plain(make()) {}

  CompatibleLayouts make() {
    const auto global = compute_global(doc);
    const auto local = local::compute_local(doc, global);
    for (const auto& p : local.pairs)
      if (p.name.find("body") != std::string::npos) {
        input = local::to_layout_input(doc, p);
        return build_compatible_layouts(input);
      }
    throw Error("no body pair in cow-triceratops");
  }
  // The source parent vertex of node n.
  VertexHandle node(int n) const { return plain.source.region.parent_vertex(plain.source.nodes[n]); }
  int file(VertexHandle v) const { return file_index(*input.source_mesh, v); }
  bool joined(const CompatibleLayouts& l, int a, int b) const {
    for (const auto& s : l.source.sides)
      if ((s.from == a && s.to == b) || (s.from == b && s.to == a)) return true;
    return false;
  }
};

}  // namespace

TEST(LayoutLinks, LinkBetweenFeatureVerticesTheTreesDidNotJoin) {
  MM_REQUIRE_DEMO_MESHES();
  BodyPair b;
  ASSERT_EQ(layout_problem(b.plain), "");
  const int n = static_cast<int>(b.plain.source.nodes.size());
  ASSERT_GE(n, 4);
  // The unjoined node pair nearest on the source: a link a user would plausibly add.
  int best_a = -1, best_b = -1;
  double best = 1e300;
  for (int x = 0; x < n; ++x)
    for (int y = x + 1; y < n; ++y) {
      if (b.joined(b.plain, x, y)) continue;
      const double d = (to_eigen(b.input.source_mesh->point(b.node(x))) - to_eigen(b.input.source_mesh->point(b.node(y)))).norm();
      if (d < best) best = d, best_a = x, best_b = y;
    }
  ASSERT_GE(best_a, 0) << "every node pair is already linked";
  LayoutInput in = b.input;
  LayoutLinkHint hint;
  hint.from = b.node(best_a);
  hint.to = b.node(best_b);
  hint.required = true;
  in.links.push_back(hint);
  const auto l = build_compatible_layouts(in);
  EXPECT_EQ(layout_problem(l), "");
  EXPECT_EQ(l.hinted_links, 1);
  EXPECT_TRUE(l.skipped_links.empty());
  EXPECT_TRUE(b.joined(l, best_a, best_b));
  // The link is one side on both layouts, with the same ends.
  for (const SideLayout* side : {&l.source, &l.target}) {
    const auto hinted = std::count_if(side->sides.begin(), side->sides.end(), [](const LayoutSide& s) { return s.hint == 0; });
    EXPECT_EQ(hinted, 1);
  }
}

TEST(LayoutLinks, LinkReroutedThroughAPickedVertex) {
  MM_REQUIRE_DEMO_MESHES();
  BodyPair b;
  // An inter-link of the automatic layout with at least three vertices, and a free vertex beside its
  // middle vertex (not on any side, not on the boundary).
  std::vector<char> on_side(b.plain.source.region.mesh().n_vertices(), 0);
  for (const auto& s : b.plain.source.sides)
    for (auto v : s.path) on_side[v.idx()] = 1;
  const auto& m = b.plain.source.region.mesh();
  for (const auto& s : b.plain.source.sides) {
    if (s.kind != SideKind::kInterLink || s.path.size() < 3) continue;
    const auto mid = s.path[s.path.size() / 2];
    VertexHandle beside;
    for (auto w : m.vv_range(mid))
      if (!on_side[w.idx()] && !m.is_boundary(w) && b.plain.source.region.parent_vertex(w).is_valid()) beside = w;
    if (!beside.is_valid()) continue;
    LayoutInput in = b.input;
    LayoutLinkHint hint;
    hint.from = b.node(s.from);
    hint.to = b.node(s.to);
    hint.source_via = {b.plain.source.region.parent_vertex(beside)};
    hint.required = true;
    in.links.push_back(hint);
    const auto l = build_compatible_layouts(in);
    EXPECT_EQ(layout_problem(l), "");
    EXPECT_EQ(l.hinted_links, 1);
    bool through = false;
    for (const auto& t : l.source.sides)
      if (t.hint == 0)
        for (auto v : t.path) through |= l.source.region.parent_vertex(v) == hint.source_via[0];
    EXPECT_TRUE(through) << "the re-routed link passes through the picked vertex";
    return;
  }
  FAIL() << "no inter-link with a free vertex beside it";
}

TEST(LayoutLinks, RefusedWithTheReasonWhenRequiredSkippedOtherwise) {
  MM_REQUIRE_DEMO_MESHES();
  BodyPair b;
  // A link from a vertex that is no feature vertex.
  VertexHandle plain_vertex;
  for (auto v : b.plain.source.region.mesh().vertices()) {
    const auto p = b.plain.source.region.parent_vertex(v);
    if (!p.is_valid() || b.plain.source.region.mesh().is_boundary(v)) continue;
    if (std::find(b.plain.source.nodes.begin(), b.plain.source.nodes.end(), v) == b.plain.source.nodes.end()) {
      plain_vertex = p;
      break;
    }
  }
  ASSERT_TRUE(plain_vertex.is_valid());
  LayoutInput in = b.input;
  LayoutLinkHint hint;
  hint.from = plain_vertex;
  hint.to = b.node(0);
  hint.required = true;
  in.links.push_back(hint);
  try {
    build_compatible_layouts(in);
    FAIL() << "a link from a non-feature vertex was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("layout link 1 cannot be made"));
    EXPECT_THAT(e.what(), HasSubstr("is not a feature vertex"));
  }
  // Not required (a stale link in a project): left out with the reason, the layout as without it.
  in.links[0].required = false;
  const auto l = build_compatible_layouts(in);
  EXPECT_EQ(layout_problem(l), "");
  ASSERT_EQ(l.skipped_links.size(), 1u);
  EXPECT_THAT(l.skipped_links[0].reason, HasSubstr("is not a feature vertex"));
  EXPECT_EQ(l.source.sides.size(), b.plain.source.sides.size());
}

TEST(LayoutLinkCommands, AddUndoRedoSaveAndRefuse) {
  MM_REQUIRE_DEMO_MESHES();
  BodyPair b;
  const int n = static_cast<int>(b.plain.source.nodes.size());
  int x = -1, y = -1;
  for (int i = 0; i < n && x < 0; ++i)
    for (int j = i + 1; j < n; ++j)
      if (!b.joined(b.plain, i, j)) {
        x = i, y = j;
        break;
      }
  ASSERT_GE(x, 0);
  // The body pair's components by name.
  Document& doc = b.doc;
  const std::string before = project_text(doc.project());
  LayoutLinkSpec link{{"body"}, {"body"}, b.file(b.node(x)), b.file(b.node(y)), {}, {}};
  // A refused link leaves the project as it was.
  LayoutLinkSpec wrong_pair = link;
  wrong_pair.target = {"head"};
  EXPECT_THROW(
      try { doc.execute(std::make_unique<AddLayoutLinkCommand>(wrong_pair)); } catch (const Error& e) {
        EXPECT_THAT(e.what(), HasSubstr("no component pair of the correspondence"));
        throw;
      },
      Error);
  LayoutLinkSpec missing = link;
  missing.to = 1 << 29;
  EXPECT_THROW(doc.execute(std::make_unique<AddLayoutLinkCommand>(missing)), Error);
  EXPECT_EQ(project_text(doc.project()), before);

  doc.execute(std::make_unique<AddLayoutLinkCommand>(link));
  ASSERT_EQ(doc.project().layout_links.size(), 1u);
  // The pipeline honours it.
  {
    const auto global = compute_global(doc);
    const auto local = local::compute_local(doc, global);
    for (const auto& p : local.pairs)
      if (p.name.find("body") != std::string::npos) {
        const auto in = local::to_layout_input(doc, p);
        ASSERT_EQ(in.links.size(), 1u);
        const auto l = build_compatible_layouts(in);
        EXPECT_EQ(l.hinted_links, 1);
        EXPECT_TRUE(l.skipped_links.empty());
      }
  }
  // Saved and read back exactly.
  const std::string with_link = project_text(doc.project());
  EXPECT_THAT(with_link, HasSubstr("\"layout_links\""));
  EXPECT_EQ(project_text(project_from_json(nlohmann::json::parse(with_link), "reloaded.mmproj")), with_link);
  doc.undo();
  EXPECT_EQ(project_text(doc.project()), before);
  doc.redo();
  EXPECT_EQ(project_text(doc.project()), with_link);
  doc.execute(std::make_unique<RemoveLayoutLinkCommand>(0));
  EXPECT_TRUE(doc.project().layout_links.empty());
  EXPECT_THROW(doc.execute(std::make_unique<RemoveLayoutLinkCommand>(3)), Error);
  doc.undo();
  EXPECT_EQ(project_text(doc.project()), with_link);
}
