// Autosave and crash recovery (docs/testing.md, "Crash-safe saving"). Saves are atomic
// (write_file_atomically: temporary file, fsync, rename, fsync of the folder), so a crash leaves the
// previous project file intact; the autosave bounds what a crash can lose to a few minutes or a few
// commands of work.
//
// Where autosaves live:
//   - a saved project `/art/cow.mmproj` autosaves beside itself, to `/art/cow.mmproj.autosave`;
//   - an unsaved project autosaves to `<state>/metamorph/autosave/unsaved-<session>.mmproj.autosave`,
//     where <state> is $XDG_STATE_HOME, or ~/.local/state without it (the XDG base directory rule
//     for "state that should persist between restarts"), or the system temporary folder without a
//     home. <session> is chosen by the editor (e.g. its process id and start time).
// An autosave holds exactly what a save would write, with its mesh paths relative to the autosave's
// own folder (so it opens like any project), except that an unsaved project's autosave, far from
// its meshes, uses absolute mesh paths.
//
// The editor's loop (wired by the editor, not here):
//   AutosaveSchedule schedule;  // on open
//   after each frame:  if (schedule.due(doc.revision(), doc.modified(), now)) { write_autosave(doc, path); schedule.autosaved(...); }
//   after a save:      remove_autosave(path);
//   on open:           if (auto r = find_recovery(project)) offer "recover the autosave from <time>?";
//                      yes: recover(*r) and Save As the project; no: remove_autosave(r->autosave).
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "core/project/document.h"

namespace mm {

// `<project>.autosave` beside the project file.
std::filesystem::path autosave_path(const std::filesystem::path& project_file);
// The folder for autosaves of unsaved projects (see above); not created.
std::filesystem::path unsaved_autosave_dir();
// `<unsaved_autosave_dir()>/unsaved-<session>.mmproj.autosave`. `session` must be a non-empty file
// name part (letters, digits, '-', '_', '.'); throws mm::Error otherwise.
std::filesystem::path unsaved_autosave_path(const std::string& session);
// The autosave a document should write to: beside its file, or the unsaved location.
std::filesystem::path autosave_path_for(const Document& doc, const std::string& session);

// When to autosave: after `commands` changes (executed, undone or redone commands) since the last
// autosave, or when `interval` has passed since the last autosave and there is a change since then;
// never while the document is unmodified (nothing would be lost).
struct AutosavePolicy {
  int commands = 20;
  std::chrono::seconds interval{180};
};

class AutosaveSchedule {
 public:
  using Clock = std::chrono::steady_clock;
  // `revision` is the document's revision at the start (Document::revision()), `now` the time.
  explicit AutosaveSchedule(AutosavePolicy policy = {}, std::uint64_t revision = 0, Clock::time_point now = Clock::now());
  const AutosavePolicy& policy() const { return policy_; }
  // Is an autosave due? `revision` and `modified` come from the document.
  bool due(std::uint64_t revision, bool modified, Clock::time_point now) const;
  // Records an autosave (or a save) of `revision` at `now`.
  void autosaved(std::uint64_t revision, Clock::time_point now);

 private:
  AutosavePolicy policy_;
  std::uint64_t revision_;
  Clock::time_point time_;
};

// The project text of `doc` as it would be saved in `folder`: mesh paths relative to `folder`, or
// absolute where no relative path exists or `folder` is empty.
std::string project_text_in(const Document& doc, const std::filesystem::path& folder);
// Writes the autosave atomically (the folder is created if missing). Throws mm::Error if it cannot;
// the previous autosave is then intact.
void write_autosave(const Document& doc, const std::filesystem::path& autosave_file);
// Removes an autosave (after a save, or when the user declines recovery). No error if absent.
void remove_autosave(const std::filesystem::path& autosave_file);

// An autosave worth offering: newer than its project (or the project is gone), readable as a
// project, and different from the project's text.
struct Recovery {
  std::filesystem::path autosave;
  std::filesystem::path project;  // empty for an unsaved project
  std::filesystem::file_time_type autosave_time;
  std::optional<std::filesystem::file_time_type> project_time;  // none if the project file is missing
};
// For a project about to be opened: its autosave, if it should be offered.
std::optional<Recovery> find_recovery(const std::filesystem::path& project_file);
// Autosaves of unsaved projects left in unsaved_autosave_dir() by sessions that did not end
// cleanly, newest first (only readable ones).
std::vector<Recovery> find_unsaved_recoveries();
// Opens the autosaved document. Its file() is empty (Save As writes it where the user wants, the
// project's path for a saved project); mesh paths resolve against the autosave's folder.
Document recover(const Recovery& recovery);

}  // namespace mm
