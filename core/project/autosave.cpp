#include "core/project/autosave.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "core/base/error.h"
#include "core/project/project.h"

namespace mm {

namespace fs = std::filesystem;

namespace {
constexpr const char* kAutosaveSuffix = ".autosave";
constexpr const char* kUnsavedPrefix = "unsaved-";
}  // namespace

fs::path autosave_path(const fs::path& project_file) {
  if (project_file.filename().empty())
    throw Error(cat("`", project_file.string(), "` is a folder, not a project file; autosaves sit beside a project file"));
  fs::path p = project_file;
  p += kAutosaveSuffix;
  return p;
}

fs::path unsaved_autosave_dir() {
  if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state && fs::path(state).is_absolute())
    return fs::path(state) / "metamorph" / "autosave";
  if (const char* home = std::getenv("HOME"); home && *home) return fs::path(home) / ".local" / "state" / "metamorph" / "autosave";
  return fs::temp_directory_path() / "metamorph-autosave";
}

fs::path unsaved_autosave_path(const std::string& session) {
  const bool valid = !session.empty() && session != "." && session != ".." &&
                     std::all_of(session.begin(), session.end(), [](unsigned char c) {
                       return std::isalnum(c) || c == '-' || c == '_' || c == '.';
                     });
  if (!valid)
    throw Error(cat("the autosave session name `", session, "` must be letters, digits, '-', '_' or '.'"));
  return unsaved_autosave_dir() / cat(kUnsavedPrefix, session, ".mmproj", kAutosaveSuffix);
}

fs::path autosave_path_for(const Document& doc, const std::string& session) {
  return doc.file().empty() ? unsaved_autosave_path(session) : autosave_path(doc.file());
}

AutosaveSchedule::AutosaveSchedule(AutosavePolicy policy, std::uint64_t revision, Clock::time_point now)
    : policy_(policy), revision_(revision), time_(now) {}

bool AutosaveSchedule::due(std::uint64_t revision, bool modified, Clock::time_point now) const {
  if (!modified || revision == revision_) return false;
  const std::uint64_t changes = revision > revision_ ? revision - revision_ : 1;
  if (policy_.commands > 0 && changes >= static_cast<std::uint64_t>(policy_.commands)) return true;
  return policy_.interval.count() > 0 && now - time_ >= policy_.interval;
}

void AutosaveSchedule::autosaved(std::uint64_t revision, Clock::time_point now) {
  revision_ = revision;
  time_ = now;
}

std::string project_text_in(const Document& doc, const fs::path& folder) {
  Project copy = doc.project();
  for (Side side : {Side::kSource, Side::kTarget}) {
    const auto& absolute = doc.model(side).absolute_path;
    std::error_code ec;
    const auto relative = folder.empty() ? fs::path() : fs::relative(absolute, fs::absolute(folder).lexically_normal(), ec);
    copy.mesh(side).mesh = (!ec && !relative.empty()) ? relative.generic_string() : absolute.generic_string();
  }
  return project_text(copy);
}

void write_autosave(const Document& doc, const fs::path& autosave_file) {
  const fs::path file = fs::absolute(autosave_file).lexically_normal();
  std::error_code ec;
  fs::create_directories(file.parent_path(), ec);
  if (ec)
    throw Error(cat(file.parent_path().string(), ": cannot create the autosave folder (", ec.message(),
                    "); your work is not autosaved, save it yourself"));
  // An unsaved project's autosave lives far from its meshes: absolute paths survive moving either.
  write_file_atomically(file, doc.file().empty() ? project_text_in(doc, {}) : project_text_in(doc, file.parent_path()));
}

void remove_autosave(const fs::path& autosave_file) {
  std::error_code ec;
  fs::remove(autosave_file, ec);
}

namespace {

std::optional<Project> readable(const fs::path& file) {
  try {
    return read_project_file(file);
  } catch (const Error&) {
    return std::nullopt;
  }
}

}  // namespace

std::optional<Recovery> find_recovery(const fs::path& project_file) {
  const fs::path autosave = autosave_path(project_file);
  std::error_code ec;
  if (!fs::is_regular_file(autosave, ec)) return std::nullopt;
  Recovery r{autosave, project_file, fs::last_write_time(autosave, ec), std::nullopt};
  if (ec) return std::nullopt;
  if (fs::exists(project_file, ec)) {
    const auto project_time = fs::last_write_time(project_file, ec);
    if (!ec) {
      r.project_time = project_time;
      if (r.autosave_time <= project_time) return std::nullopt;  // saved since: a leftover
    }
  }
  const auto autosaved = readable(autosave);
  if (!autosaved) return std::nullopt;  // torn or foreign: nothing we could open
  // Both files are in the same folder, so equal projects mean nothing was lost.
  if (r.project_time) {
    const auto saved = readable(project_file);
    if (saved && *saved == *autosaved) return std::nullopt;
  }
  return r;
}

std::vector<Recovery> find_unsaved_recoveries() {
  std::vector<Recovery> out;
  std::error_code ec;
  const fs::path dir = unsaved_autosave_dir();
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || name.rfind(kUnsavedPrefix, 0) != 0 || !name.ends_with(kAutosaveSuffix)) continue;
    if (!readable(entry.path())) continue;
    out.push_back({entry.path(), {}, fs::last_write_time(entry.path(), ec), std::nullopt});
  }
  std::sort(out.begin(), out.end(), [](const Recovery& a, const Recovery& b) { return a.autosave_time > b.autosave_time; });
  return out;
}

Document recover(const Recovery& recovery) {
  Project project = read_project_file(recovery.autosave);
  const fs::path folder = fs::absolute(recovery.autosave).lexically_normal().parent_path();
  return Document::from_project(std::move(project), folder, recovery.autosave.filename().string());
}

}  // namespace mm
