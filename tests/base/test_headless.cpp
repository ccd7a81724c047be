// The core is headless (DESIGN.md): no file under core/ may include an OpenGL, GLFW, ImGui or
// libepoxy header. This test scans the sources so that a stray debug-drawing include fails CI.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

TEST(Headless, NoCoreFileIncludesAGuiHeader) {
  const std::filesystem::path core = std::filesystem::path(MM_SOURCE_DIR) / "core";
  const std::regex forbidden(R"(^\s*#\s*include\s*[<"](GL/|GLFW/|epoxy/|imgui|backends/imgui|glad/|GLES))");
  const std::regex comment(R"(^\s*#)");
  const std::regex gui_library(R"(glfw|imgui|OpenGL|epoxy)", std::regex::icase);
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(core)) {
    if (!entry.is_regular_file()) continue;
    const auto ext = entry.path().extension().string();
    if (ext != ".h" && ext != ".cpp" && ext != ".hpp" && ext != ".inl" && ext != ".txt") continue;
    ++files;
    std::ifstream in(entry.path());
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      EXPECT_FALSE(std::regex_search(line, forbidden)) << entry.path() << ":" << number << ": " << line;
      // CMake recipes: no GUI library may be linked (comment lines may name them).
      if (ext == ".txt" && !std::regex_search(line, comment)) {
        EXPECT_FALSE(std::regex_search(line, gui_library)) << entry.path() << ":" << number << ": " << line;
      }
    }
  }
  EXPECT_GT(files, 3);
}
