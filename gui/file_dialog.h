// A file dialog drawn with Dear ImGui (no extra toolkit): a folder path field, a listing of the
// folder (folders first, then files with the wanted extensions), a file name field.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "gui/frame.h"

namespace mm::gui {

class FileDialog {
 public:
  enum class Mode { kOpen, kSave };

  // Shows the dialog from the next draw() on. `extensions` (lower case, with the dot, e.g. ".obj")
  // filter the listing; empty shows every file. In save mode the first extension is appended to a
  // name that has none of them.
  void open(std::string title, Mode mode, std::vector<std::string> extensions, const std::filesystem::path& start,
            std::string file_name = {});
  bool is_open() const { return open_; }
  // Draws the dialog if it is open; returns the chosen file once, when the user accepts. Records
  // the rectangles of its fields and buttons ("file-dialog/folder", "file-dialog/name",
  // "file-dialog/accept", "file-dialog/cancel") in `probes`.
  std::optional<std::filesystem::path> draw(std::map<std::string, Rect>* probes = nullptr);

  // The listing of the current folder (for tests): folders end with '/'.
  const std::vector<std::string>& entries() const { return entries_; }
  const std::filesystem::path& folder() const { return folder_; }

 private:
  void navigate(const std::filesystem::path& folder);
  bool wanted(const std::filesystem::path& file) const;
  std::optional<std::filesystem::path> accept();

  bool open_ = false, popup_requested_ = false;
  std::string title_;
  Mode mode_ = Mode::kOpen;
  std::vector<std::string> extensions_;
  std::filesystem::path folder_;
  std::string folder_field_, name_field_, error_;
  std::vector<std::string> entries_;
  int selected_ = -1;
  bool confirm_replace_ = false;
};

}  // namespace mm::gui
