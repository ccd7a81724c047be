// The cow-triceratops demo's meshes (cow.obj, triceratops.obj) are third-party files that the
// repository does not carry (issue 22): ./test.sh copies them into assets/ from ../shared/assets.
// A test that needs them starts with MM_REQUIRE_DEMO_MESHES(): it runs when they are in place, is
// skipped (saying why) where ../shared/assets does not exist, and fails, saying what to run, where
// ../shared/assets exists but they were not copied (so a developer never skips them by mistake).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace mm::test_demo {

struct DemoMeshState {
  bool present = false;
  bool shared_exists = false;
};

inline DemoMeshState demo_mesh_state() {
  namespace fs = std::filesystem;
  const fs::path root = MM_SOURCE_DIR;
  std::error_code ec;
  DemoMeshState s;
  s.present = fs::exists(root / "assets" / "cow.obj", ec) && fs::exists(root / "assets" / "triceratops.obj", ec);
  s.shared_exists = fs::is_directory(root.parent_path() / "shared" / "assets", ec);
  return s;
}

}  // namespace mm::test_demo

#define MM_REQUIRE_DEMO_MESHES()                                                                                   \
  do {                                                                                                           \
    const auto mm_demo_state_ = ::mm::test_demo::demo_mesh_state();                                             \
    if (!mm_demo_state_.present && mm_demo_state_.shared_exists)                                                 \
      FAIL() << "assets/cow.obj and assets/triceratops.obj are missing although ../shared/assets exists; run "    \
                "build/app/metamorph-cli demo-assets --from ../shared/assets --out assets (./test.sh does)";        \
    if (!mm_demo_state_.present)                                                                                 \
      GTEST_SKIP() << "skipped: needs the cow-triceratops demo meshes (assets/cow.obj, assets/triceratops.obj), "  \
                      "which are not in the repository and ../shared/assets does not exist; see assets/README.md"; \
  } while (false)
