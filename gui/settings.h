// What the editor remembers between sessions (not part of any project): recent projects, kept in
// CONFIG_DIR/recent-projects.txt, one absolute path per line, most recent first.
// CONFIG_DIR is $XDG_CONFIG_HOME/metamorph, else ~/.config/metamorph (tests pass their own).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace mm::gui {

std::filesystem::path default_config_dir();

class RecentProjects {
 public:
  static constexpr size_t kMax = 10;
  explicit RecentProjects(std::filesystem::path config_dir);
  const std::vector<std::filesystem::path>& paths() const { return paths_; }
  // Moves `path` to the front and saves the list (errors writing it are ignored: it is a
  // convenience, not user data).
  void add(const std::filesystem::path& path);
  void remove(const std::filesystem::path& path);
  void clear();

 private:
  void save() const;
  std::filesystem::path file_;
  std::vector<std::filesystem::path> paths_;
};

}  // namespace mm::gui
