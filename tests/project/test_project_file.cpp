// The project document: save -> load gives the identical project; loading names the JSON path of
// every problem; a project reproduces its decomposition exactly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/base/error.h"
#include "core/project/document.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using namespace mm;

namespace {

// Writes `json` as a project beside copies of T.obj and U.obj and returns the error opening it.
std::string open_error(const std::string& name, const std::string& json) {
  const auto dir = test::scratch_dir("project-errors-" + name);
  std::filesystem::copy_file(test::asset("T.obj"), dir / "T.obj");
  std::filesystem::copy_file(test::asset("U.obj"), dir / "U.obj");
  std::ofstream(dir / (name + ".mmproj")) << json;
  try {
    Document::open(dir / (name + ".mmproj"));
  } catch (const Error& e) {
    return e.what();
  }
  ADD_FAILURE() << name << " opened, but should have been refused";
  return {};
}

const char* kHeader = R"("format": "metamorph-project", "version": 1, )";
std::string with_meshes(const std::string& rest) {
  return std::string("{") + kHeader + R"("source": {"mesh": "T.obj"}, "target": {"mesh": "U.obj"})" +
         (rest.empty() ? "" : ", " + rest) + "}";
}

}  // namespace

TEST(ProjectFile, DemosRoundTripExactly) {
  MM_REQUIRE_DEMO_MESHES();
  for (const char* demo : {"T-U.mmproj", "cow-triceratops.mmproj"}) {
    SCOPED_TRACE(demo);
    auto doc = Document::open(test::asset(demo));
    const auto dir = test::scratch_dir(std::string("roundtrip-") + demo);
    doc.save_as(dir / demo);
    EXPECT_FALSE(doc.modified());
    const auto saved = test::read_text(dir / demo);
    const auto again = Document::open(dir / demo);
    EXPECT_EQ(again.text(), saved);
    EXPECT_TRUE(again.project() == doc.project());
    // The decomposition is reproduced exactly, face by face.
    for (Side side : {Side::kSource, Side::kTarget}) {
      EXPECT_EQ(again.model(side).decomposition.face_labels(), doc.model(side).decomposition.face_labels());
      ASSERT_EQ(again.model(side).decomposition.components().size(), doc.model(side).decomposition.components().size());
      for (size_t i = 0; i < doc.model(side).decomposition.components().size(); ++i)
        EXPECT_EQ(again.model(side).decomposition.components()[i].name, doc.model(side).decomposition.components()[i].name);
    }
    // Mesh paths are written relative to the project file.
    EXPECT_THAT(saved, HasSubstr("\"mesh\": \"../../../assets/"));
  }
}

TEST(ProjectFile, JsonConversionIsLossless) {
  MM_REQUIRE_DEMO_MESHES();
  Project p = read_project_file(test::asset("cow-triceratops.mmproj"));
  p.features.push_back({{FeatureType::kLine, {1, 2, 3}}, {FeatureType::kLoop, {4, 5, 6, 7}}});
  p.source.colours["head"] = {0.25f, 0.5f, 1.0f};
  p.skeleton = {{"bones", nlohmann::json::array({1, 2})}};
  EXPECT_TRUE(project_from_json(project_to_json(p), "x.mmproj") == p);
}

TEST(ProjectFile, MissingOptionalSectionsMeanNothingSpecified) {
  const auto dir = test::scratch_dir("minimal-project");
  std::filesystem::copy_file(test::asset("T.obj"), dir / "T.obj");
  std::filesystem::copy_file(test::asset("U.obj"), dir / "U.obj");
  std::ofstream(dir / "p.mmproj") << with_meshes("");
  const auto doc = Document::open(dir / "p.mmproj");
  EXPECT_TRUE(doc.project().constraints.empty());
  EXPECT_TRUE(doc.project().features.empty());
  EXPECT_EQ(doc.model(Side::kSource).decomposition.components().size(), 3u);
}

TEST(ProjectFileErrors, NotJson) { EXPECT_THAT(open_error("notjson", "{ this is not json"), HasSubstr("not valid JSON")); }

TEST(ProjectFileErrors, WrongFormat) {
  EXPECT_THAT(open_error("format", R"({"format": "something", "version": 1})"),
              HasSubstr("format.mmproj: format: this is not a Metamorph project"));
}

TEST(ProjectFileErrors, NewerVersion) {
  EXPECT_THAT(open_error("version", R"({"format": "metamorph-project", "version": 7})"),
              HasSubstr("version: version 7 is not supported"));
}

TEST(ProjectFileErrors, MissingSource) {
  EXPECT_THAT(open_error("nosource", std::string("{") + kHeader + R"("target": {"mesh": "U.obj"}})"),
              HasSubstr("top level: missing required key `source`"));
}

TEST(ProjectFileErrors, UnknownKeyIsATypo) {
  EXPECT_THAT(open_error("typo", with_meshes(R"("constraint": [])")), HasSubstr("unknown key `constraint`"));
}

TEST(ProjectFileErrors, MissingMeshFile) {
  const auto e = open_error("nomesh", std::string("{") + kHeader + R"("source": {"mesh": "gone.obj"}, "target": {"mesh": "U.obj"}})");
  EXPECT_THAT(e, HasSubstr("source.mesh:"));
  EXPECT_THAT(e, HasSubstr("gone.obj: no such file"));
}

TEST(ProjectFileErrors, BadPlaneNormalNamesItsPath) {
  const auto e = open_error(
      "normal", std::string("{") + kHeader +
                    R"("source": {"mesh": "T.obj", "decomposition": [{"op": "cut", "component": "central", "point": [0,0,0], "normal": [0, 1], "seed": [0,0,0], "above": "a", "below": "b"}]}, "target": {"mesh": "U.obj"}})");
  EXPECT_THAT(e, HasSubstr("source.decomposition[0].normal: expected an array of 3 numbers"));
}

TEST(ProjectFileErrors, EditThatFailsNamesItsIndexAndReason) {
  const auto e = open_error("merge", std::string("{") + kHeader +
                                         R"("source": {"mesh": "T.obj", "decomposition": [{"op": "merge", "components": ["left", "right"], "name": "arms"}]}, "target": {"mesh": "U.obj"}})");
  EXPECT_THAT(e, HasSubstr("source.decomposition[0] (merge `left` and `right` into `arms`)"));
  EXPECT_THAT(e, HasSubstr("not adjacent"));
}

TEST(ProjectFileErrors, UnknownEditOp) {
  const auto e = open_error("op", std::string("{") + kHeader +
                                      R"("source": {"mesh": "T.obj", "decomposition": [{"op": "explode"}]}, "target": {"mesh": "U.obj"}})");
  EXPECT_THAT(e, HasSubstr("source.decomposition[0].op: unknown decomposition edit `explode`"));
}

TEST(ProjectFileErrors, ConstraintOnUnknownComponent) {
  EXPECT_THAT(open_error("constraint", with_meshes(R"("constraints": [{"source": ["tail"], "target": ["left"]}])")),
              HasSubstr("constraints[0].source[0]: there is no component `tail` on the source mesh"));
}

TEST(ProjectFileErrors, EmptyConstraintGroup) {
  EXPECT_THAT(open_error("empty", with_meshes(R"("constraints": [{"source": [], "target": ["left"]}])")),
              HasSubstr("constraints[0].source: a constraint pairs non-empty groups"));
}

TEST(ProjectFileErrors, FeatureVertexOutOfRange) {
  EXPECT_THAT(open_error("feature", with_meshes(R"("features": [{"source": {"type": "vertex", "vertices": [999]}, "target": {"type": "vertex", "vertices": [0]}}])")),
              HasSubstr("features[0].source.vertices[0]: vertex index 999 does not exist: T.obj has vertices 0 to 19"));
}

TEST(ProjectFileErrors, FeatureTypeAndSize) {
  EXPECT_THAT(open_error("ftype", with_meshes(R"("features": [{"source": {"type": "curve", "vertices": [1]}, "target": {"type": "vertex", "vertices": [0]}}])")),
              HasSubstr("features[0].source.type: unknown feature type `curve`"));
  EXPECT_THAT(open_error("fsize", with_meshes(R"("features": [{"source": {"type": "line", "vertices": [1]}, "target": {"type": "line", "vertices": [0, 1]}}])")),
              HasSubstr("features[0].source.vertices: a feature line needs at least 2 vertices"));
}

TEST(AtomicSave, FailureLeavesThePreviousFile) {
  const auto dir = test::scratch_dir("atomic");
  write_file_atomically(dir / "a.txt", "first");
  EXPECT_EQ(test::read_text(dir / "a.txt"), "first");
  write_file_atomically(dir / "a.txt", "second");
  EXPECT_EQ(test::read_text(dir / "a.txt"), "second");
  EXPECT_THROW(write_file_atomically(dir / "missing-folder" / "a.txt", "x"), Error);
  // No temporary files are left behind.
  int files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1);
}

TEST(Document, SaveWithoutAFileAsksForSaveAs) {
  auto doc = Document::from_meshes(test::asset("T.obj"), test::asset("U.obj"));
  EXPECT_TRUE(doc.modified());
  try {
    doc.save();
    FAIL();
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("Save As"));
  }
}

TEST(ProjectFile, ACutWithoutSeedRoundTrips) {
  Project p = read_project_file(test::asset("T-U.mmproj"));
  p.source.decomposition.push_back(CutEdit{"central", {0, 1, 0}, {0, 1, 0}, std::nullopt, "a", "b"});
  const auto j = project_to_json(p);
  EXPECT_FALSE(j["source"]["decomposition"][0].contains("seed"));
  EXPECT_TRUE(project_from_json(j, "x.mmproj") == p);
}
