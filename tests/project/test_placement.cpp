// The placement of a mesh (issue 18, item 1; MeshSpec::placement): kept in the project file exactly,
// applied to the mesh's points on opening, undoable, and never changing the components, whose cuts
// stay in the file's coordinates.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/project/commands.h"
#include "core/skeleton/spec.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using namespace mm;

namespace {

Placement turned() {
  Placement p;
  p.rotation = Eigen::Quaterniond(Eigen::AngleAxisd(75 * M_PI / 180, Eigen::Vector3d(1, 2, 0.5).normalized()));
  p.scale = 2.5;
  p.translation = {3, -1, 0.25};
  return p;
}

std::vector<Eigen::Vector3d> points(const MeshModel& m) {
  std::vector<Eigen::Vector3d> out;
  for (auto v : m.loaded.mesh->vertices()) out.push_back(to_eigen(m.loaded.mesh->point(v)));
  return out;
}

// T-U with the target's right arm cut in two (the cut's plane is in U.obj's coordinates).
Document tu_with_cut() {
  auto doc = Document::open(test::asset("T-U.mmproj"));
  doc.execute(std::make_unique<EditDecompositionCommand>(
      Side::kTarget, CutEdit{"right", {0, 2.5, 0}, {0, 1, 0}, Eigen::Vector3d(1, 2.5, 0), "tip", "right"}));
  return doc;
}

}  // namespace

TEST(Placement, TheProjectFileKeepsItExactlyAndOmitsTheIdentity) {
  auto doc = Document::open(test::asset("T-U.mmproj"));
  EXPECT_EQ(doc.text().find("placement"), std::string::npos);
  Project p = doc.project();
  p.target.placement = turned();
  const Project back = project_from_json(nlohmann::json::parse(project_text(p)), "p.mmproj");
  EXPECT_EQ(back.target.placement, p.target.placement);  // bit for bit
  EXPECT_TRUE(back.source.placement.is_identity());
  EXPECT_EQ(back, p);
}

TEST(Placement, BadPlacementsAreRefusedWithTheirPath) {
  auto text_with = [](const std::string& placement) {
    return nlohmann::json::parse(R"({"format": "metamorph-project", "version": 1, "source": {"mesh": "T.obj"},
                                     "target": {"mesh": "U.obj", "placement": )" + placement + "}}");
  };
  auto error_of = [&](const std::string& placement) {
    try {
      project_from_json(text_with(placement), "p.mmproj");
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(error_of(R"({"rotation": [0.5, 0, 0, 0]})"),
              HasSubstr("p.mmproj: target.placement: the rotation must be a unit quaternion [w, x, y, z]; this one has length 0.5"));
  EXPECT_THAT(error_of(R"({"rotation": [1, 0, 0]})"), HasSubstr("target.placement.rotation: expected a rotation quaternion"));
  EXPECT_THAT(error_of(R"({"scale": -2})"), HasSubstr("target.placement: the scale must be a number from 1e-9 to 1e9; it is -2"));
  EXPECT_THAT(error_of(R"({"scale": 1, "turn": 3})"), HasSubstr("target.placement"));
  EXPECT_THAT(error_of(R"({"translation": [1, 2]})"), HasSubstr("target.placement.translation"));
  EXPECT_EQ(error_of(R"({"scale": 2})"), "accepted");
}

TEST(Placement, PlacesThePointsKeepsTheComponentsAndUndoesExactly) {
  auto doc = tu_with_cut();
  const auto file_points = points(doc.model(Side::kTarget));
  const auto labels = doc.model(Side::kTarget).decomposition.face_labels();
  const auto tip = doc.model(Side::kTarget).decomposition.stats(doc.model(Side::kTarget).decomposition.require("tip").id);
  const std::string text = doc.text();
  const Placement p = turned();

  const std::shared_ptr<const TriMesh> held = doc.model(Side::kTarget).loaded.mesh;  // as a view or job holds it
  doc.execute(std::make_unique<SetPlacementCommand>(Side::kTarget, p, "Align"));
  EXPECT_EQ(doc.undo_name(), "Align the target mesh");
  EXPECT_NE(doc.model(Side::kTarget).loaded.mesh, held);
  EXPECT_EQ(doc.model(Side::kTarget).decomposition.mesh_ptr(), doc.model(Side::kTarget).loaded.mesh);
  for (auto v : held->vertices()) ASSERT_EQ(to_eigen(held->point(v)), file_points[v.idx()]);  // untouched
  const auto& model = doc.model(Side::kTarget);
  const auto placed = points(model);
  for (size_t i = 0; i < placed.size(); ++i) EXPECT_LT((placed[i] - p.apply(file_points[i])).norm(), 1e-12);
  EXPECT_EQ(model.decomposition.face_labels(), labels);
  const auto tip_placed = model.decomposition.stats(model.decomposition.require("tip").id);
  EXPECT_LT((tip_placed.centroid - p.apply(tip.centroid)).norm(), 1e-9);
  EXPECT_NEAR(tip_placed.area, tip.area * p.scale * p.scale, 1e-9);
  EXPECT_EQ(points(doc.model(Side::kSource)), points(Document::open(test::asset("T-U.mmproj")).model(Side::kSource)));

  // Saved and opened again: the same points, bit for bit, and the same components.
  Project saved = doc.project();
  saved.source.mesh = test::asset("T.obj").string();
  saved.target.mesh = test::asset("U.obj").string();
  const auto dir = test::scratch_dir("placement-reload");
  write_file_atomically(dir / "placed.mmproj", project_text(saved));
  const auto reopened = Document::open(dir / "placed.mmproj");
  EXPECT_EQ(points(reopened.model(Side::kTarget)), placed);
  EXPECT_EQ(reopened.model(Side::kTarget).decomposition.face_labels(), labels);

  // A cut made now is given in the file's coordinates, as on the unplaced mesh.
  doc.execute(std::make_unique<EditDecompositionCommand>(
      Side::kTarget, CutEdit{"left", {0, 2.5, 0}, {0, 1, 0}, Eigen::Vector3d(-1, 2.5, 0), "left-tip", "left"}));
  auto plain = tu_with_cut();
  plain.execute(std::make_unique<EditDecompositionCommand>(
      Side::kTarget, CutEdit{"left", {0, 2.5, 0}, {0, 1, 0}, Eigen::Vector3d(-1, 2.5, 0), "left-tip", "left"}));
  EXPECT_EQ(doc.model(Side::kTarget).decomposition.face_labels(), plain.model(Side::kTarget).decomposition.face_labels());
  doc.undo();

  doc.undo();
  EXPECT_EQ(doc.model(Side::kTarget).loaded.mesh, held);  // the very mesh it had
  EXPECT_EQ(points(doc.model(Side::kTarget)), file_points);  // bit for bit
  EXPECT_EQ(doc.model(Side::kTarget).decomposition.face_labels(), labels);
  EXPECT_EQ(doc.text(), text);
  doc.redo();
  EXPECT_EQ(points(doc.model(Side::kTarget)), placed);
}

TEST(Placement, TheUsersBonesOnThatSideMoveWithTheMesh) {
  Project project = Document::open(test::asset("T-U.mmproj")).project();
  SkeletonSpec skeleton;
  skeleton.bones[side_index(Side::kTarget)]["left"] = Bone{{{-1, 1, 0}, {-1, 3, 0}}};
  skeleton.bones[side_index(Side::kSource)]["left"] = Bone{{{-0.5, 2.5, 0}, {-1.5, 2.5, 0}}};
  project.skeleton = skeleton_spec_to_json(skeleton);
  auto doc = Document::from_project(project, test::source_dir() / "assets", "T-U.mmproj");
  const Placement p = turned();
  doc.execute(std::make_unique<SetPlacementCommand>(Side::kTarget, p));
  const auto moved = skeleton_spec_from_json(doc.project().skeleton, "p");
  const Bone& bone = moved.bones[side_index(Side::kTarget)].at("left");
  EXPECT_LT((bone.points[0] - p.apply({-1, 1, 0})).norm(), 1e-12);
  EXPECT_LT((bone.points[1] - p.apply({-1, 3, 0})).norm(), 1e-12);
  EXPECT_EQ(moved.bones[side_index(Side::kSource)], skeleton.bones[side_index(Side::kSource)]);
  doc.undo();
  EXPECT_EQ(doc.project().skeleton, project.skeleton);
}

TEST(Placement, ARefusedPlacementChangesNothing) {
  auto doc = tu_with_cut();
  const std::string text = doc.text();
  const auto before = points(doc.model(Side::kTarget));
  Placement bad;
  bad.scale = 0;
  try {
    doc.execute(std::make_unique<SetPlacementCommand>(Side::kTarget, bad));
    FAIL() << "a zero scale was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("the target mesh's placement: the scale must be a number from 1e-9 to 1e9; it is 0"));
  }
  EXPECT_EQ(doc.text(), text);
  EXPECT_EQ(points(doc.model(Side::kTarget)), before);
  EXPECT_FALSE(doc.can_redo());
}
