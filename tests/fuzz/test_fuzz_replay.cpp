// Replays the seed corpus (tests/fuzz/corpus/<target>/) and every past finding
// (tests/fuzz/regressions/<target>/) through the fuzz targets, in every build: a finding stays
// fixed, and the targets keep working on real files even where libFuzzer is not built.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <typeinfo>

#include "tests/fuzz/targets.h"
#include "tests/support.h"

namespace {

std::vector<std::filesystem::path> inputs(const std::string& folder, const std::string& target) {
  std::vector<std::filesystem::path> files;
  const auto dir = mm::test::source_dir() / "tests" / "fuzz" / folder / target;
  if (!std::filesystem::is_directory(dir)) return files;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.is_regular_file() && entry.path().filename().string().front() != '.') files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

void replay(const mm::fuzz::Target& target, const std::filesystem::path& file) {
  SCOPED_TRACE(file.string());
  const std::string bytes = mm::test::read_text(file);
  try {
    target.run(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  } catch (const mm::fuzz::Finding& f) {
    ADD_FAILURE() << file << ": " << f.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << file << ": uncaught " << typeid(e).name() << ": " << e.what();
  }
}

class FuzzReplay : public ::testing::TestWithParam<std::string> {
 protected:
  void SetUp() override {
    // A scratch folder per test (SeedCorpus and Regressions of one target run in parallel under
    // ctest -j, and scratch_dir empties the folder it returns).
    std::string test = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    test = test.substr(0, test.find('/'));
    mm::fuzz::set_paths((mm::test::source_dir() / "assets").string(),
                        mm::test::scratch_dir("fuzz-replay-" + test + "-" + GetParam()).string());
  }
};

TEST_P(FuzzReplay, SeedCorpus) {
  const auto* target = mm::fuzz::find_target(GetParam());
  ASSERT_NE(target, nullptr);
  const auto files = inputs("corpus", GetParam());
  EXPECT_GE(files.size(), 3u) << "the seed corpus of " << GetParam() << " is (nearly) empty";
  for (const auto& f : files) replay(*target, f);
}

TEST_P(FuzzReplay, Regressions) {
  const auto* target = mm::fuzz::find_target(GetParam());
  ASSERT_NE(target, nullptr);
  for (const auto& f : inputs("regressions", GetParam())) replay(*target, f);
}

INSTANTIATE_TEST_SUITE_P(Targets, FuzzReplay, ::testing::Values("obj", "mesh", "project", "global", "commands"),
                         [](const auto& info) { return info.param; });

}  // namespace
