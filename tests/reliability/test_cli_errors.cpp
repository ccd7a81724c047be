// Every metamorph-cli subcommand on malformed input (issue 11, item 5): exit code 1, a message on
// stderr that starts with "metamorph-cli: error:", nothing on stdout, and never a crash, a stack
// trace, "terminate called" or an internal assertion.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>

#include "core/mesh/shapes.h"
#include "tests/support.h"

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::StartsWith;
namespace fs = std::filesystem;
namespace test = mm::test;

namespace {


fs::path write(const fs::path& dir, const std::string& name, const std::string& text) {
  const fs::path p = dir / name;
  std::ofstream out(p, std::ios::binary);
  out << text;
  return p;
}

// Runs `metamorph-cli <args>` and checks the error contract; `message` must appear on stderr.
void expect_refused(const std::string& args, const std::string& message) {
  SCOPED_TRACE("metamorph-cli " + args);
  const auto r = test::run("timeout 60 " + test::cli() + " " + args);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(r.out.empty()) << "stdout: " << r.out;
  EXPECT_THAT(r.err, StartsWith("metamorph-cli: error: "));
  EXPECT_THAT(r.err, HasSubstr(message));
  for (const char* alarming : {"terminate called", "internal error", "Please report", "Assertion", "Segmentation",
                               "Aborted", "AddressSanitizer", "runtime error", "what():"})
    EXPECT_THAT(r.err, Not(HasSubstr(alarming)));
  // One message, not a cascade.
  EXPECT_LE(std::count(r.err.begin(), r.err.end(), '\n'), 2) << r.err;
}

class CliErrors : public ::testing::Test {
 protected:
  // A folder per test: ctest runs each test in its own process, in parallel, and scratch_dir empties
  // the folder it returns.
  void SetUp() override {
    dir_ = test::scratch_dir(std::string("cli-errors-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::copy_file(test::asset("T.obj"), dir_ / "T.obj");
    fs::copy_file(test::asset("U.obj"), dir_ / "U.obj");
  }
  fs::path dir_;
};

}  // namespace

TEST_F(CliErrors, InfoOnBrokenMeshes) {
  for (const auto& entry : fs::directory_iterator(test::data("broken"))) {
    const auto r = test::run(test::cli() + " info " + test::quoted(entry.path()));
    if (r.exit_code == 0) continue;  // repaired, not refused (their own tests say which)
    expect_refused("info " + test::quoted(entry.path()), entry.path().filename().string());
  }
  expect_refused("info " + test::quoted(dir_ / "missing.obj"), "no such file");
  expect_refused("info " + test::quoted(dir_), "unknown mesh format");
  expect_refused("info " + test::quoted(write(dir_, "empty.obj", "")), "no faces");
  expect_refused("info " + test::quoted(write(dir_, "empty.off", "")), "empty.off");
  expect_refused("info " + test::quoted(write(dir_, "empty.ply", "")), "empty.ply");
  expect_refused("info " + test::quoted(write(dir_, "empty.stl", "")), "empty.stl");
  expect_refused("info " + test::quoted(write(dir_, "garbage.obj", std::string("\x7f" "ELF\x02\x01\x01\0\0\0\xff\xfe", 12))), "garbage.obj");
  expect_refused("info " + test::quoted(write(dir_, "garbage.ply", "ply\nformat ascii 1.0\nelement vertex x\nend_header\n")), "garbage.ply");
  expect_refused("info " + test::quoted(write(dir_, "text.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n")), "text.stl");
  expect_refused("info " + test::quoted(write(dir_, "mesh.xyz", "v 0 0 0\n")), "Metamorph reads .obj, .off, .ply and .stl");
  expect_refused("info " + test::quoted(write(dir_, "short.off", "OFF\n3 4000000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")),
                 "short.off:2: the mesh has 4000000000 faces");
  expect_refused("info " + test::quoted(write(dir_, "ngon.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n1000000000 0 1 2\n")),
                 "a face has 1000000000 corners");
  expect_refused("info " + test::quoted(write(dir_, "binary.off", "OFF BINARY\n\x03\0\0\0")), "binary OFF files are not supported");
  std::string stl(80, ' ');
  const std::uint32_t claimed = 4'000'000'000u;
  stl.append(reinterpret_cast<const char*>(&claimed), 4);
  expect_refused("info " + test::quoted(write(dir_, "claim.stl", stl)), "the mesh has 4000000000 faces");
  std::string truncated(80, ' ');
  const std::uint32_t some = 1000;
  truncated.append(reinterpret_cast<const char*>(&some), 4);
  expect_refused("info " + test::quoted(write(dir_, "truncated.stl", truncated + std::string(70, '\0'))), "truncated");
}

TEST_F(CliErrors, InfoAndDecomposeOnBrokenProjects) {
  const std::string valid_start = R"({"format": "metamorph-project", "version": 1, "source": {"mesh": "T.obj"}, )";
  const std::vector<std::pair<std::string, std::string>> projects = {
      {"", "not valid JSON"},
      {"[1, 2, 3]", "expected an object"},
      {"{\"format\": \"metamorph-project\", \"version\": 1,", "not valid JSON"},
      {R"({"format": "something-else", "version": 1})", "not a Metamorph project"},
      {R"({"format": "metamorph-project", "version": 99, "source": {"mesh": "T.obj"}, "target": {"mesh": "U.obj"}})",
       "version 99 is not supported"},
      {valid_start + R"("target": {"mesh": "missing.obj"}})", "missing.obj: no such file"},
      {valid_start + R"("target": {"mesh": "U.obj"}, "constraint": []})", "unknown key `constraint`"},
      {valid_start + R"("target": {"mesh": "U.obj"}, "constraints": [{"source": ["tail"], "target": ["left"]}]})",
       "there is no component `tail`"},
      {valid_start +
           R"("target": {"mesh": "U.obj", "decomposition": [{"op": "merge", "components": ["left", "nope"], "name": "x"}]}})",
       "target.decomposition[0]"},
      {valid_start + R"("target": {"mesh": "U.obj"}, "features": [{"source": {"type": "vertex", "vertices": [1e9]},)"
                     R"( "target": {"type": "vertex", "vertices": [0]}}]})",
       "expected an integer"},
      {valid_start + R"("target": {"mesh": "U.obj"}, "features": [{"source": {"type": "vertex", "vertices": [99999]},)"
                     R"( "target": {"type": "vertex", "vertices": [0]}}]})",
       "vertex index 99999 does not exist"},
      {valid_start + R"("target": {"mesh": "U.obj", "colours": {"left": [2, 0, 0]}}})", "colour channels are in [0, 1]"},
      {valid_start + R"("target": {"mesh": "U.obj"}, "skeleton": )" + std::string(100000, '[') + std::string(100000, ']') + "}",
       "nested"},
      {std::string("\xef\xbb\xbf\xff\xfe", 5), "not valid JSON"},
  };
  int i = 0;
  for (const auto& [text, message] : projects) {
    const fs::path p = write(dir_, "p" + std::to_string(i++) + ".mmproj", text);
    expect_refused("info " + test::quoted(p), message);
    expect_refused("decompose " + test::quoted(p) + " --out " + test::quoted(dir_ / "out"), message);
  }
  expect_refused("info " + test::quoted(dir_ / "missing.mmproj"), "cannot be opened");
  fs::create_directories(dir_ / "folder.mmproj");
  expect_refused("info " + test::quoted(dir_ / "folder.mmproj"), "folder.mmproj");
}

TEST_F(CliErrors, DecomposeIntoAnImpossibleFolder) {
  const fs::path p = write(dir_, "ok.mmproj", R"({"format": "metamorph-project", "version": 1, "source": {"mesh": "T.obj"},)"
                                               R"( "target": {"mesh": "U.obj"}})");
  expect_refused("decompose " + test::quoted(p) + " --out /dev/null/out", "cannot create the folder");
  expect_refused("decompose " + test::quoted(dir_ / "missing.mmproj") + " --out " + test::quoted(dir_ / "out"), "cannot be opened");
}

TEST_F(CliErrors, GlobalOnBrokenInput) {
  for (const auto& entry : fs::directory_iterator(test::source_dir() / "tests" / "global" / "data")) {
    if (entry.path().filename().string().rfind("invalid_", 0) != 0) continue;
    expect_refused("global " + test::quoted(entry.path()), entry.path().filename().string());
  }
  expect_refused("global " + test::quoted(dir_ / "missing.json"), "cannot read");
  expect_refused("global " + test::quoted(write(dir_, "empty.json", "")), "not valid JSON");
  expect_refused("global " + test::quoted(write(dir_, "array.json", "[]")), "must be an object");
  expect_refused("global " + test::quoted(write(dir_, "deep.json", std::string(100000, '[') + std::string(100000, ']'))),
                 "deep.json");
  expect_refused("global " + test::quoted(write(dir_, "types.json", R"({"source": {"components": [1, 2]}, "target": {"components": []}})")),
                 "source.components[0]");
  expect_refused("global " + test::quoted(write(dir_, "ops.json", R"({"source": {"components": ["a"]}, "target": {"components": ["b"]},)"
                                                              R"( "operations": [{"op": "undo", "constraint": 1.5}]})")),
                 "\"constraint\" must be a number");
  // A deeply nested value in an error message was written recursively (a stack overflow).
  expect_refused("global " + test::quoted(write(dir_, "deep-op.json", R"({"source": {"components": ["a"]}, "target": {"components": ["b"]},)"
                                                                 R"( "operations": [{"op": "undo", "constraint": )" +
                                                                     std::string(200000, '[') + std::string(200000, ']') + "}]}")),
                 "\"constraint\" must be a number from 1 to 0 (the active constraints, in the order given), not array");
  expect_refused("global " + test::quoted(dir_), "cli-errors");
}

TEST_F(CliErrors, DemoAssetsIntoAnImpossibleFolder) {
  expect_refused("demo-assets --out /dev/null/assets", "cannot create the folder");
  const fs::path file = write(dir_, "a-file", "x");
  expect_refused("demo-assets --out " + test::quoted(file), "a-file");
}

TEST_F(CliErrors, UsageErrorsAreNotCrashes) {
  for (const char* args : {"", "no-such-command", "info", "decompose", "global", "info a b c", "demo-assets --out"}) {
    SCOPED_TRACE(args);
    const auto r = test::run(test::cli() + " " + args);
    EXPECT_NE(r.exit_code, 0);
    EXPECT_NE(r.exit_code, -1) << "killed by a signal";
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_FALSE(r.err.empty());
    EXPECT_THAT(r.err, Not(HasSubstr("terminate called")));
  }
}
