// Issue 22: the cow-triceratops demo's meshes are third-party files kept outside the repository.
// `demo-assets --from DIR` copies them after checking their SHA-256; a project that references them
// while they are missing explains what to do; and no file of the repository is a copy of a file of
// ../shared.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <map>
#include <nlohmann/json.hpp>

#include "core/base/error.h"
#include "core/project/demo_meshes.h"
#include "core/project/document.h"
#include "tests/support.h"

using namespace mm;
using ::testing::HasSubstr;
namespace fs = std::filesystem;

namespace {

fs::path shared_dir() { return test::source_dir().parent_path() / "shared"; }

// A folder holding both demo meshes as read from ../shared/assets, one of them (broken_file) changed or left out.
fs::path demo_folder(const std::string& name, const std::string& broken_file = "", bool remove = false) {
  const auto dir = test::scratch_dir(name);
  for (const char* f : {"cow.obj", "triceratops.obj"}) {
    if (f == broken_file && remove) continue;
    std::string text = test::read_text(shared_dir() / "assets" / f);
    if (f == broken_file) text += "# one more line\n";
    std::ofstream(dir / f, std::ios::binary) << text;
  }
  return dir;
}

}  // namespace

TEST(DemoAssets, CopiesTheThirdPartyMeshesCheckedBySha256) {
  if (!fs::is_directory(shared_dir() / "assets")) GTEST_SKIP() << "skipped: ../shared/assets does not exist";
  const auto out = test::scratch_dir("demo-assets-out");
  const auto r = test::run(test::cli() + " demo-assets --from " + test::quoted(shared_dir() / "assets") + " --out " +
                           test::quoted(out));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["written"].size(), 4u);  // T.obj, U.obj and the two copies
  for (const char* f : {"cow.obj", "triceratops.obj"}) {
    EXPECT_EQ(test::read_text(out / f), test::read_text(shared_dir() / "assets" / f)) << f;
    EXPECT_EQ(sha256_of_file(out / f), find_demo_mesh(f)->sha256) << f;
  }
  // The copies open as the demo: its meshes beside the project.
  fs::copy_file(test::asset("cow-triceratops.mmproj"), out / "cow-triceratops.mmproj");
  const auto doc = Document::open(out / "cow-triceratops.mmproj");
  EXPECT_EQ(doc.model(Side::kSource).decomposition.mesh().n_vertices(), 2904u);
}

TEST(DemoAssets, RefusesAChangedOrMissingFileNamingItAndWritesNothing) {
  if (!fs::is_directory(shared_dir() / "assets")) GTEST_SKIP() << "skipped: ../shared/assets does not exist";
  const auto changed = demo_folder("demo-assets-changed", "triceratops.obj");
  const auto out = test::scratch_dir("demo-assets-refused");
  auto r = test::run(test::cli() + " demo-assets --from " + test::quoted(changed) + " --out " + test::quoted(out));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("triceratops.obj: differs from the demo's triceratops.obj (SHA-256 "));
  EXPECT_THAT(r.err, HasSubstr(std::string("expected ") + find_demo_mesh("triceratops.obj")->sha256));
  EXPECT_TRUE(fs::is_empty(out)) << "nothing is written when one file is refused";

  const auto missing = demo_folder("demo-assets-missing", "cow.obj", true);
  r = test::run(test::cli() + " demo-assets --from " + test::quoted(missing) + " --out " + test::quoted(out));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("cow.obj: missing; the folder must hold cow.obj"));
  EXPECT_THAT(r.err, HasSubstr("assets/README.md"));
  EXPECT_TRUE(fs::is_empty(out));

  r = test::run(test::cli() + " demo-assets --from " + test::quoted(out / "no-such-folder") + " --out " + test::quoted(out));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("no-such-folder: no such folder"));
}

// Without the meshes, opening the demo says which two files are missing, where their sources are
// listed and the command that puts them in place (CLI and, through Document::open, the editor).
TEST(DemoAssets, OpeningTheDemoWithoutItsMeshesExplains) {
  const auto dir = test::scratch_dir("demo-assets-absent");
  fs::copy_file(test::asset("cow-triceratops.mmproj"), dir / "cow-triceratops.mmproj");
  try {
    (void)Document::open(dir / "cow-triceratops.mmproj");
    FAIL() << "opened without its meshes";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr("cow-triceratops.mmproj: the demo meshes "));
    EXPECT_THAT(what, HasSubstr((dir / "cow.obj").string() + " and " + (dir / "triceratops.obj").string() + " are missing"));
    EXPECT_THAT(what, HasSubstr("assets/README.md"));
    EXPECT_THAT(what, HasSubstr("metamorph-cli demo-assets --from DIR --out " + dir.string()));
  }
  const auto r = test::run(test::cli() + " info " + test::quoted(dir / "cow-triceratops.mmproj"));
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("are missing"));
  EXPECT_THAT(r.err, HasSubstr("demo-assets --from"));
}

// The repository carries only what the project made: no tracked file equals a file of ../shared.
TEST(DemoAssets, NoRepositoryFileIsACopyOfASharedFile) {
  if (!fs::is_directory(shared_dir())) GTEST_SKIP() << "skipped: ../shared does not exist";
  std::map<uintmax_t, std::vector<fs::path>> shared_by_size;
  for (const auto& e : fs::recursive_directory_iterator(shared_dir()))
    if (e.is_regular_file()) shared_by_size[e.file_size()].push_back(e.path());
  const auto listed = test::run("git -C " + test::quoted(test::source_dir()) + " ls-files -z");
  if (listed.exit_code != 0) GTEST_SKIP() << "skipped: not a git checkout (" << listed.err << ")";
  size_t checked = 0;
  for (size_t at = 0; at < listed.out.size();) {
    const size_t end = listed.out.find('\0', at);
    const fs::path file = test::source_dir() / listed.out.substr(at, end - at);
    at = end == std::string::npos ? listed.out.size() : end + 1;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) continue;
    ++checked;
    const auto same_size = shared_by_size.find(fs::file_size(file));
    if (same_size == shared_by_size.end()) continue;
    const std::string digest = sha256_of_file(file);
    for (const auto& s : same_size->second)
      EXPECT_NE(digest, sha256_of_file(s)) << file << " is a copy of " << s << ": third-party data stays in ../shared";
  }
  EXPECT_GT(checked, 100u);
}
