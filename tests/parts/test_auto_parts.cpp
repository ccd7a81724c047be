// Automatic parts (issue 18, item 2; core/parts/auto_parts.h) and Auto-prepare (items 3-4;
// core/project/auto_prepare.h): the demo animals' parts, as the demo's author cut them by hand, are
// found again from the plain meshes, also with the triceratops turned; parts pair only with their own
// kind; Auto-prepare is one undoable step; a mesh the skeleton cannot take gets a note, not a crash
// (a mesh in several pieces never gets here: the loader refuses it).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <thread>

#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/mesh/shapes.h"
#include "core/parts/auto_parts.h"
#include "core/project/auto_prepare.h"
#include "core/project/commands.h"
#include "core/project/document.h"
#include "core/project/project.h"
#include "tests/creatures/creature.h"
#include "tests/support.h"

namespace mm {
namespace {

using ::testing::HasSubstr;

// The decomposition `parts` gives on `mesh` in one component called `whole`.
Decomposition cut_into_parts(const std::shared_ptr<const TriMesh>& mesh, const AutoParts& parts, const std::string& whole) {
  Decomposition d(mesh, std::vector<int>(mesh->n_faces(), 0), {whole});
  for (const auto& c : parts.cuts) d.cut_by_plane(d.require(c.component).id, c.plane, c.seed, c.above, c.below);
  return d;
}

// The kind a demo component's name starts with ("leg-front-left": "leg").
std::string kind_of(const std::string& name) { return name.substr(0, name.find('-')); }

struct Recovered {
  int parts = 0, found = 0, head_parts_confused = 0;
};

// Each true part of at least 1 % of the area is found if some automatic part overlaps it with an
// IoU of 0.6 or more. A body, leg, head, neck or tail found must then be of its own kind (issue 18
// asks it of these); an ear found as a horn or the other way is counted in `head_parts_confused`.
Recovered recovered(const Decomposition& truth, const Decomposition& found, const AutoParts& parts, const std::string& whole) {
  const TriMesh& mesh = truth.mesh();
  std::map<std::pair<int, int>, double> both;
  std::map<int, double> ta, fa;
  double total = 0;
  for (auto f : mesh.faces()) {
    const double a = face_area(mesh, f);
    const int t = truth.component_of(f), g = found.component_of(f);
    both[{t, g}] += a, ta[t] += a, fa[g] += a, total += a;
  }
  std::map<std::string, std::string> kind;
  for (const auto& p : parts.parts) kind[p.name] = part_kind_name(p.kind);
  kind[whole] = "body";
  Recovered r;
  for (const auto& c : truth.components()) {
    if (ta[c.id] < 0.01 * total) continue;
    ++r.parts;
    double best = 0;
    std::string name;
    for (const auto& g : found.components()) {
      const double inter = both[{c.id, g.id}];
      const double iou = inter / (ta[c.id] + fa[g.id] - inter);
      if (iou > best) best = iou, name = g.name;
    }
    if (best >= 0.6) {
      ++r.found;
      const std::string truth_kind = kind_of(c.name);
      if (truth_kind == "ear" || truth_kind == "horn")
        r.head_parts_confused += kind[name] != truth_kind;
      else
        EXPECT_EQ(kind[name], truth_kind) << c.name << " was found as " << name;
    }
    if (std::getenv("MM_PARTS_VERBOSE")) std::printf("  %s: best IoU %.2f with %s\n", c.name.c_str(), best, name.c_str());
    ::testing::Test::RecordProperty(c.name, std::to_string(best));
  }
  return r;
}

TEST(AutoParts, FindTheDemoAnimalsPartsAsTheirAuthorCutThem) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  Recovered all;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const auto& truth = doc.model(side).decomposition;
    Decomposition whole(truth.mesh_ptr(), std::vector<int>(truth.mesh().n_faces(), 0), {"whole"});
    const AutoParts parts = auto_parts(whole, whole.components().front().id);
    const Recovered r = recovered(truth, cut_into_parts(truth.mesh_ptr(), parts, "whole"), parts, "whole");
    all.parts += r.parts, all.found += r.found;
    EXPECT_GE(r.found, r.parts - 2) << side_name(side);
  }
  // Issue 18: at least 85 % of the true parts.
  EXPECT_GE(all.found, 0.85 * all.parts) << all.found << " of " << all.parts;
}

TEST(AutoParts, FindTheSamePartsOnATurnedMesh) {
  MM_REQUIRE_DEMO_MESHES();
  const auto doc = Document::open(test::asset("cow-triceratops.mmproj"));
  const auto& truth = doc.model(Side::kTarget).decomposition;
  auto turned = std::make_shared<TriMesh>(truth.mesh());
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(75 * M_PI / 180, Eigen::Vector3d(0.3, 1, 0.2).normalized()).toRotationMatrix();
  for (auto v : turned->vertices()) turned->set_point(v, to_om(turn * to_eigen(turned->point(v))));
  std::vector<std::string> names;
  std::map<ComponentId, int> index;
  for (const auto& c : truth.components()) index[c.id] = static_cast<int>(names.size()), names.push_back(c.name);
  std::vector<int> labels;
  for (ComponentId id : truth.face_labels()) labels.push_back(index.at(id));
  Decomposition truth_turned(turned, labels, names);
  Decomposition whole(turned, std::vector<int>(turned->n_faces(), 0), {"whole"});
  const AutoParts parts = auto_parts(whole, whole.components().front().id);
  const Recovered r = recovered(truth_turned, cut_into_parts(turned, parts, "whole"), parts, "whole");
  EXPECT_GE(r.found, 0.85 * r.parts) << r.found << " of " << r.parts;
  // The legs point down the turned mesh's "down", whatever the turn.
  EXPECT_GT(parts.down.dot(turn * Eigen::Vector3d(0, -1, 0)), 0.9);
}

// The parts are the same on every run, whatever the process allocated and freed before: CGAL orders
// the skeleton's collapses by address, and its memory comes from an arena (core/parts/cgal_arena.h).
// Between the runs the heap is churned on threads as a long-lived editor does.
TEST(AutoParts, TheSamePartsOnEveryRunInOneProcess) {
  MM_REQUIRE_DEMO_MESHES();
  const auto mesh = load_mesh(test::asset("cow.obj")).mesh;
  Decomposition whole(mesh, std::vector<int>(mesh->n_faces(), 0), {"whole"});
  auto summary = [&] {
    const AutoParts parts = auto_parts(whole, whole.components().front().id);
    std::string s = cat(parts.skeleton_points, " points;");
    for (const auto& c : parts.cuts) s += cat(" ", c.component, ">", c.above, "|", c.below, "@", c.seed.transpose());
    for (const auto& p : parts.parts) s += cat(" ", p.name, ":", p.area);
    return s;
  };
  const std::string first = summary();
  std::vector<std::unique_ptr<char[]>> kept;
  for (int run = 0; run < 3; ++run) {
    // Churn: blocks of many sizes allocated on a thread, every other one freed, the rest kept.
    std::thread([&kept, run] {
      std::vector<std::unique_ptr<char[]>> blocks;
      for (int i = 0; i < 20000; ++i) blocks.push_back(std::make_unique<char[]>(16 + (i * 37 + run * 11) % 300));
      for (size_t i = 0; i < blocks.size(); i += 2) kept.push_back(std::move(blocks[i]));
    }).join();
    EXPECT_EQ(summary(), first) << "run " << run + 2;
  }
}

// Issue 18's criterion on data the demo's author did not cut: procedural creatures
// (tests/creatures/creature.h) with their groups removed, every other one turned by 75 degrees. At
// least 85 % of the true parts of at least 1 % of the area are found with an IoU of 0.6 or more, each
// body, leg, head, neck and tail as its own kind. (Creatures 1-80 were measured on 2026-12-22:
// docs/performance.md; ears are the weak part. MM_PARTS_VERBOSE=1 prints each true part's best IoU.)
TEST(AutoParts, FindTheTruePartsOfPlainCreatures) {
  Recovered all;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    test::Creature c = test::make_creature(seed);
    if (seed % 2 == 0) c = test::turned(c, Eigen::Vector3d(0.3, 1, 0.2), 75);
    SCOPED_TRACE(c.description);
    Decomposition truth(c.mesh, c.part_of_face, c.parts);
    Decomposition whole(c.mesh, std::vector<int>(c.mesh->n_faces(), 0), {"whole"});
    const AutoParts parts = auto_parts(whole, whole.components().front().id);
    const Recovered r = recovered(truth, cut_into_parts(c.mesh, parts, "whole"), parts, "whole");
    std::string found;
    for (const auto& p : parts.parts) found += " " + p.name;
    std::printf("%s: %d of %d;%s\n", c.description.c_str(), r.found, r.parts, found.c_str());
    all.parts += r.parts, all.found += r.found, all.head_parts_confused += r.head_parts_confused;
  }
  std::printf("all: %d of %d parts found; %d ears or horns found as the other\n", all.found, all.parts,
              all.head_parts_confused);
  EXPECT_GE(all.found, 0.85 * all.parts) << all.found << " of " << all.parts;
}

TEST(AutoParts, AMeshWithAHoleGetsANoteAndNoParts) {
  LoadedMesh open = load_mesh_from_memory("v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\n", MeshFormat::kObj, "open.obj");
  Decomposition d(open.mesh, std::vector<int>(open.mesh->n_faces(), 0), {"open"});
  const AutoParts parts = auto_parts(d, d.components().front().id);
  ASSERT_EQ(parts.parts.size(), 1u);
  EXPECT_TRUE(parts.cuts.empty());
  ASSERT_EQ(parts.notes.size(), 1u);
  EXPECT_THAT(parts.notes.front(), HasSubstr("the mesh has a hole"));
  EXPECT_THAT(parts.notes.front(), HasSubstr("cut it by hand"));
}

TEST(AutoParts, StartFromOneComponent) {
  LoadedMesh two = load_mesh_from_memory(sphere_obj(8, 12), MeshFormat::kObj, "sphere.obj");
  std::vector<int> labels(two.mesh->n_faces(), 0);
  labels[0] = 1;
  Decomposition d(two.mesh, labels, {"a", "b"});
  EXPECT_THROW(
      {
        try {
          auto_parts(d, 0);
        } catch (const Error& e) {
          EXPECT_THAT(e.what(), HasSubstr("start from a mesh in one component; this one has 2"));
          throw;
        }
      },
      Error);
}

TEST(AutoPrepare, PairsPartsOnlyWithTheirOwnKindAndUndoesInOneStep) {
  MM_REQUIRE_DEMO_MESHES();
  auto doc = Document::from_meshes(test::asset("cow.obj"), test::asset("triceratops.obj"));
  const std::string before = doc.text();
  doc.execute(std::make_unique<AutoPrepareCommand>());
  EXPECT_EQ(doc.undo_name(), "Auto-prepare");
  const Project& p = doc.project();
  ASSERT_GE(p.constraints.size(), 6u);  // body, head and legs at least
  EXPECT_EQ(p.constraints.front().source, std::vector<std::string>{"body"});
  EXPECT_EQ(p.constraints.front().target, std::vector<std::string>{"body"});
  for (const auto& c : p.constraints) EXPECT_EQ(kind_of(c.source.front()), kind_of(c.target.front())) << describe(c);
  EXPECT_GE(p.features.size(), 3u);  // enough that the correspondence is not a guess (item 5)
  const std::string after = doc.text();
  doc.undo();
  EXPECT_EQ(doc.text(), before);
  EXPECT_EQ(doc.model(Side::kSource).decomposition.components().size(), 1u);
  doc.redo();
  EXPECT_EQ(doc.text(), after);
  // The project reopens to the same components.
  const auto dir = test::scratch_dir("auto-prepare");
  doc.save_as(dir / "auto.mmproj");
  const auto again = Document::open(dir / "auto.mmproj");
  for (Side side : {Side::kSource, Side::kTarget})
    EXPECT_EQ(again.model(side).decomposition.face_labels(), doc.model(side).decomposition.face_labels());
}

// The largest true part (by area) of a found component.
std::string true_part_of(const test::Creature& c, const Decomposition& found, const std::string& component) {
  std::map<int, double> area;
  const ComponentId id = found.require(component).id;
  for (auto f : found.faces_of(id)) area[c.part_of_face[f.idx()]] += face_area(found.mesh(), f);
  int best = -1;
  for (const auto& [part, a] : area)
    if (best < 0 || a > area[best]) best = part;
  return c.parts[best];
}

// Issue 18 end to end on pairs of plain creatures, the target turned by 75 degrees: `metamorph-cli
// auto` writes a project whose pairs join parts of the same true kind (bodies, legs, heads, necks,
// tails; a part without a counterpart goes with its parent), and its morph keeps at least 70 % of
// the end-volume blend in every mid-frame.
TEST(AutoCli, PlainCreaturePairsMorphPartByPart) {
  const auto dir = test::scratch_dir("auto-creatures");
  const std::string cli = std::string(MM_BINARY_DIR) + "/app/metamorph-cli";
  for (const auto& [a, b] : {std::pair(1u, 2u), std::pair(3u, 4u), std::pair(5u, 6u)}) {
    const test::Creature source = test::make_creature(a, 4000);
    const test::Creature target = test::turned(test::make_creature(b, 4000), Eigen::Vector3d(0.3, 1, 0.2), 75);
    SCOPED_TRACE(source.description + " -> " + target.description);
    const auto s = dir / cat("creature-", a, ".obj"), t = dir / cat("creature-", b, ".obj");
    write_file_atomically(s, test::creature_obj(source, false));
    write_file_atomically(t, test::creature_obj(target, false));
    const auto project = dir / cat("creatures-", a, "-", b, ".mmproj");
    const auto r = test::run(cli + " auto " + test::quoted(s) + " " + test::quoted(t) + " --out " + test::quoted(project));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto doc = Document::open(project);
    ASSERT_GE(doc.project().constraints.size(), 5u);
    for (const auto& c : doc.project().constraints) {
      // The first of each group is the part paired; the others went with it (a neck, an ear).
      const std::string from = kind_of(true_part_of(source, doc.model(Side::kSource).decomposition, c.source.front()));
      const std::string to = kind_of(true_part_of(target, doc.model(Side::kTarget).decomposition, c.target.front()));
      if (from == "ear" || to == "ear") continue;
      EXPECT_EQ(from, to) << describe(c);
    }
    const auto out = dir / cat("morph-", a, "-", b);
    const auto m = test::run(cli + " morph " + test::quoted(project) + " --frames 5 --out " + test::quoted(out));
    ASSERT_EQ(m.exit_code, 0) << m.err;
    const auto report = nlohmann::json::parse(test::read_text(out / "report.json"));
    for (const auto& frame : report["interpolation"]["frames"])
      EXPECT_GE(frame["volume_kept"].get<double>(), 0.7) << "t = " << frame["t"];
  }
}

// Very different scales (issue 18's bad input): the target is the source a thousand times larger and
// far away. The alignment scales it back, and the parts, whose thresholds are all relative, are the
// same on both: every part pairs.
TEST(AutoCli, AThousandTimesLargerTargetPairsAllItsParts) {
  const auto dir = test::scratch_dir("auto-scale");
  const std::string cli = std::string(MM_BINARY_DIR) + "/app/metamorph-cli";
  const test::Creature c = test::make_creature(7, 3000);
  test::Creature large = c;
  large.mesh = std::make_shared<TriMesh>(*c.mesh);
  for (auto v : large.mesh->vertices()) large.mesh->set_point(v, large.mesh->point(v) * 1000.0 + TriMesh::Point(5e4, 0, 0));
  write_file_atomically(dir / "small.obj", test::creature_obj(c, false));
  write_file_atomically(dir / "large.obj", test::creature_obj(large, false));
  const auto r = test::run(cli + " auto " + test::quoted(dir / "small.obj") + " " + test::quoted(dir / "large.obj") +
                           " --out " + test::quoted(dir / "scale.mmproj"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["placement"]["scale"].get<double>(), 1e-3, 1e-5);
  EXPECT_EQ(j["source"]["parts"].size(), j["target"]["parts"].size());
  EXPECT_EQ(j["pairs"].size(), j["source"]["parts"].size());
}

TEST(AutoCli, WritesAProjectThatOpensAndRefusesABadFileName) {
  MM_REQUIRE_DEMO_MESHES();
  const auto dir = test::scratch_dir("auto-cli");
  const std::string cli = std::string(MM_BINARY_DIR) + "/app/metamorph-cli";
  const auto r = test::run(cli + " auto " + test::asset("cow.obj").string() + " " + test::asset("triceratops.obj").string() +
                           " --out " + (dir / "ct.mmproj").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["source"]["parts"][0]["name"], "body");
  EXPECT_GE(j["pairs"].size(), 6u);
  const auto doc = Document::open(dir / "ct.mmproj");
  EXPECT_FALSE(doc.project().target.placement.is_identity());
  EXPECT_EQ(doc.project().constraints.size(), j["pairs"].size());
  const auto bad = test::run(cli + " auto " + test::asset("cow.obj").string() + " " + test::asset("triceratops.obj").string() +
                             " --out " + (dir / "ct.json").string());
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_THAT(bad.err, HasSubstr("a project file must end in .mmproj"));
  EXPECT_FALSE(std::filesystem::exists(dir / "ct.json"));
}

}  // namespace
}  // namespace mm
