#include "gui/settings.h"

#include <algorithm>
#include <cstdlib>
#include <fstream>

#include "core/project/project.h"

namespace mm::gui {

std::filesystem::path default_config_dir() {
  if (const char* xdg = std::getenv("XDG_CONFIG_HOME"); xdg && *xdg) return std::filesystem::path(xdg) / "metamorph";
  if (const char* home = std::getenv("HOME"); home && *home)
    return std::filesystem::path(home) / ".config" / "metamorph";
  return std::filesystem::temp_directory_path() / "metamorph-config";
}

RecentProjects::RecentProjects(std::filesystem::path config_dir)
    : file_(std::move(config_dir) / "recent-projects.txt") {
  std::ifstream in(file_);
  std::string line;
  while (std::getline(in, line) && paths_.size() < kMax)
    if (!line.empty()) paths_.emplace_back(line);
}

void RecentProjects::add(const std::filesystem::path& path) {
  const auto absolute = std::filesystem::absolute(path).lexically_normal();
  std::erase(paths_, absolute);
  paths_.insert(paths_.begin(), absolute);
  if (paths_.size() > kMax) paths_.resize(kMax);
  save();
}

void RecentProjects::remove(const std::filesystem::path& path) {
  std::erase(paths_, std::filesystem::absolute(path).lexically_normal());
  save();
}

void RecentProjects::clear() {
  paths_.clear();
  save();
}

void RecentProjects::save() const {
  try {
    std::error_code ec;
    std::filesystem::create_directories(file_.parent_path(), ec);
    std::string text;
    for (const auto& p : paths_) text += p.string() + "\n";
    write_file_atomically(file_, text);
  } catch (...) {
    // A read-only home must not stop the editor.
  }
}

}  // namespace mm::gui
