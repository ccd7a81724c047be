// Variants of the cow-triceratops demo that several suites use (tests that read them start with
// MM_REQUIRE_DEMO_MESHES, tests/demo_meshes.h).
#pragma once

#include <Eigen/Core>
#include <filesystem>

#include "core/project/project.h"

namespace mm::test_demo {

// cow-triceratops with the triceratops tail cut in two at x = -7: tail-1 (next to the body) and
// tail-2 (the tip), as a user would with one plane cut (issue 21, item 1).
inline Project tail_cut_project() {
  Project p = read_project_file(std::filesystem::path(MM_SOURCE_DIR) / "assets" / "cow-triceratops.mmproj");
  CutEdit cut;
  cut.component = "tail";
  cut.point = {-7, 0, 0};
  cut.normal = {-1, 0, 0};
  cut.seed = Eigen::Vector3d(-7, 0.85, 0);
  cut.above = "tail-2";
  cut.below = "tail-1";
  p.target.decomposition.push_back(cut);
  return p;
}

}  // namespace mm::test_demo
