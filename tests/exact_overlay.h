// Tests about the exact overlay of thesis 4.2.5 itself (every input vertex kept, areas exact, the
// bindings compared on it) open the demos with it as their meta-mesh: the compatible remesh is the
// default (issue 16).
#pragma once

#include <filesystem>
#include <utility>

#include "core/project/document.h"
#include "core/project/project.h"

namespace mm::test {

inline Document open_exact(const std::filesystem::path& project_file) {
  auto project = read_project_file(project_file);
  project.meta_mesh.mesh = "exact";
  return Document::from_project(std::move(project), project_file.parent_path(), project_file.filename().string());
}

}  // namespace mm::test
