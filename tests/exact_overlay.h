// Tests about the exact overlay of thesis 4.2.5 itself (every input vertex kept, areas exact, the
// bindings compared on it) open the demos with it as their meta-mesh and with the thesis's
// convex-combination maps: the compatible remesh (issue 16) and the low-distortion maps (issue 15)
// are the defaults. open_harmonic keeps the default meta-mesh and takes the thesis's maps, for tests
// that compare interpolation methods or remeshes on the maps they were measured on.
#pragma once

#include <filesystem>
#include <utility>

#include "core/project/document.h"
#include "core/project/project.h"

namespace mm::test {

// The project file opened with the thesis's harmonic maps, and with the exact overlay if `exact`.
inline Document open_harmonic(const std::filesystem::path& project_file, bool exact = false) {
  auto project = read_project_file(project_file);
  project.maps = "harmonic";
  if (exact) project.meta_mesh.mesh = "exact";
  return Document::from_project(std::move(project), project_file.parent_path(), project_file.filename().string());
}

inline Document open_exact(const std::filesystem::path& project_file) { return open_harmonic(project_file, true); }

}  // namespace mm::test
