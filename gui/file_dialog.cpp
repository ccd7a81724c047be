#include "gui/file_dialog.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>

#include "core/base/error.h"

namespace mm::gui {

namespace fs = std::filesystem;

namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}
}  // namespace

void FileDialog::open(std::string title, Mode mode, std::vector<std::string> extensions, const fs::path& start,
                      std::string file_name) {
  title_ = std::move(title);
  mode_ = mode;
  extensions_ = std::move(extensions);
  name_field_ = std::move(file_name);
  error_.clear();
  confirm_replace_ = false;
  std::error_code ec;
  fs::path folder = start.empty() ? fs::current_path(ec) : start;
  if (fs::is_regular_file(folder, ec)) {
    if (name_field_.empty()) name_field_ = folder.filename().string();
    folder = folder.parent_path();
  }
  if (!fs::is_directory(folder, ec)) folder = fs::current_path(ec);
  navigate(folder);
  open_ = true;
  popup_requested_ = true;
}

bool FileDialog::wanted(const fs::path& file) const {
  if (extensions_.empty()) return true;
  const std::string ext = lower(file.extension().string());
  return std::find(extensions_.begin(), extensions_.end(), ext) != extensions_.end();
}

void FileDialog::navigate(const fs::path& folder) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(folder, ec).lexically_normal();
  std::vector<std::string> folders, files;
  fs::directory_iterator it(absolute, fs::directory_options::skip_permission_denied, ec);
  if (ec) {
    error_ = cat("cannot list ", absolute.string(), ": ", ec.message());
    folder_field_ = folder_.string();
    return;
  }
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const auto name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;  // hidden files
    std::error_code type_ec;
    if (it->is_directory(type_ec))
      folders.push_back(name + "/");
    else if (wanted(it->path()))
      files.push_back(name);
  }
  std::sort(folders.begin(), folders.end());
  std::sort(files.begin(), files.end());
  entries_ = std::move(folders);
  entries_.insert(entries_.end(), files.begin(), files.end());
  folder_ = absolute;
  folder_field_ = folder_.string();
  selected_ = -1;
  error_.clear();
}

std::optional<fs::path> FileDialog::accept() {
  if (name_field_.empty()) {
    error_ = mode_ == Mode::kOpen ? "choose a file" : "type a file name";
    return std::nullopt;
  }
  fs::path chosen = fs::path(name_field_).is_absolute() ? fs::path(name_field_) : folder_ / name_field_;
  std::error_code ec;
  if (fs::is_directory(chosen, ec)) {
    navigate(chosen);
    name_field_.clear();
    return std::nullopt;
  }
  if (mode_ == Mode::kOpen) {
    if (!fs::is_regular_file(chosen, ec)) {
      error_ = cat(chosen.filename().string(), " does not exist in ", chosen.parent_path().string());
      return std::nullopt;
    }
  } else {
    if (!wanted(chosen)) chosen += extensions_.front();  // "name" or "name.txt" become "name.mmproj"
    if (!fs::is_directory(chosen.parent_path(), ec)) {
      error_ = cat("the folder ", chosen.parent_path().string(), " does not exist");
      return std::nullopt;
    }
    if (fs::exists(chosen, ec) && !confirm_replace_) {
      confirm_replace_ = true;
      error_ = cat(chosen.filename().string(), " exists; press Save again to replace it");
      return std::nullopt;
    }
  }
  open_ = false;
  ImGui::CloseCurrentPopup();
  return chosen.lexically_normal();
}

std::optional<fs::path> FileDialog::draw(std::map<std::string, Rect>* probes) {
  auto probe = [&](const char* name) {
    if (!probes) return;
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    (*probes)[name] = Rect{{a.x, a.y}, {b.x, b.y}};
  };
  if (!open_) return std::nullopt;
  const std::string id = title_ + "###file-dialog";
  if (popup_requested_) {
    ImGui::OpenPopup(id.c_str());
    popup_requested_ = false;
  }
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(viewport->Size.x * 0.5f, viewport->Size.y * 0.6f), ImGuiCond_Appearing);
  std::optional<fs::path> result;
  bool keep = true;
  if (ImGui::BeginPopupModal(id.c_str(), &keep)) {
    if (ImGui::Button("Up") && folder_.has_parent_path()) navigate(folder_.parent_path());
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1);
    if (ImGui::InputText("##folder", &folder_field_, ImGuiInputTextFlags_EnterReturnsTrue)) navigate(folder_field_);
    probe("file-dialog/folder");

    const float footer = ImGui::GetFrameHeightWithSpacing() * 3 + ImGui::GetTextLineHeightWithSpacing();
    if (ImGui::BeginChild("##listing", ImVec2(0, -footer), true)) {
      for (int i = 0; i < static_cast<int>(entries_.size()); ++i) {
        const std::string& e = entries_[i];
        const bool is_folder = !e.empty() && e.back() == '/';
        if (ImGui::Selectable(e.c_str(), selected_ == i, ImGuiSelectableFlags_AllowDoubleClick)) {
          selected_ = i;
          if (!is_folder) {
            name_field_ = e;
            confirm_replace_ = false;
          }
          if (ImGui::IsMouseDoubleClicked(0)) {
            if (is_folder) {
              navigate(folder_ / e.substr(0, e.size() - 1));
              break;
            }
            result = accept();
          }
        }
      }
      if (entries_.empty()) ImGui::TextDisabled("(no folders or matching files here)");
    }
    ImGui::EndChild();
    ImGui::TextUnformatted("File name");
    ImGui::SameLine();
    ImGui::SetNextItemWidth(-1);
    if (ImGui::InputText("##name", &name_field_, ImGuiInputTextFlags_EnterReturnsTrue)) result = accept();
    probe("file-dialog/name");
    if (ImGui::IsItemEdited()) confirm_replace_ = false;
    std::string filter = "Showing: ";
    if (extensions_.empty()) filter += "all files";
    for (size_t i = 0; i < extensions_.size(); ++i) filter += (i ? ", *" : "*") + extensions_[i];
    ImGui::TextDisabled("%s", filter.c_str());
    if (!error_.empty()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
      ImGui::TextWrapped("%s", error_.c_str());
      ImGui::PopStyleColor();
    }
    if (ImGui::Button(mode_ == Mode::kOpen ? "Open" : "Save", ImVec2(ImGui::GetFontSize() * 6, 0)) && !result)
      result = accept();
    probe("file-dialog/accept");
    ImGui::SameLine();
    if (ImGui::Button("Cancel", ImVec2(ImGui::GetFontSize() * 6, 0))) {
      open_ = false;
      ImGui::CloseCurrentPopup();
    }
    probe("file-dialog/cancel");
    if (ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false) && open_) {
      open_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
  if (!keep) open_ = false;
  return result;
}

}  // namespace mm::gui
