// The editor application: window, Dear ImGui, renderer, the open document and its history, menus,
// status bar, file dialogs, autosave and recovery, and the views (thesis 6.1).
//
// One frame (step): input -> UI (the views read the document and queue actions) -> the apply point
// (queued commands executed, undone or redone; worker results delivered) -> derived data refreshed
// -> render -> present. The App can be stepped frame by frame with injected input and read back its
// framebuffer, which is how the GUI tests and `metamorph --screenshot` drive it.
#pragma once

#include <chrono>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/project/autosave.h"
#include "core/project/document.h"
#include "gui/frame.h"
#include "gui/image.h"
#include "gui/input.h"
#include "gui/platform.h"

struct ImGuiContext;

namespace mm::gui {

class ObjectView;
class ComponentView;
class FrameView;
class Renderer;
class Worker;
class FileDialog;
class RecentProjects;

struct AppOptions {
  WindowOptions window;
  std::filesystem::path config_dir;  // recent projects; empty: default_config_dir()
  // Autosave (core/project/autosave.h): after this many changes, or this many seconds after a
  // change, whichever comes first; an interval <= 0 turns autosaving off.
  int autosave_after_commands = AutosavePolicy{}.commands;
  double autosave_interval_s = static_cast<double>(AutosavePolicy{}.interval.count());
  // Each step advances the clock by exactly 1/60 s (deterministic blinking, tests, screenshots).
  bool fixed_clock = false;
  float ui_scale = 0;            // 0: the monitor's content scale (HiDPI)
  bool load_system_font = true;  // DejaVu Sans when installed; else Dear ImGui's built-in font
};

// Which view the main area shows (View menu).
enum class ViewKind { kObject, kComponent, kFrame };

// What the App has done with commands, for tests: each successful execute with the project text
// before and after.
struct CommandRecord {
  std::string name;
  std::string before, after;
};

class App {
 public:
  // Creates the window and the renderer; throws mm::Error if there is no usable display/OpenGL.
  explicit App(AppOptions options);
  ~App();
  App(const App&) = delete;
  App& operator=(const App&) = delete;

  // ---- Documents (asynchronous: the document arrives a few frames later; see busy()) ----
  // Opens a project; asks first to save unsaved work, and offers its autosave if it is newer than
  // the file and differs from it (mm::find_recovery).
  void open(const std::filesystem::path& project);
  // `align`: the target is then aligned onto the source (core/align/align.h) as the first, undoable
  // step of the history (the New dialog's "Align the target onto the source", on by default).
  // `prepare`: then both meshes are cut into parts, paired and given tip features
  // (core/project/auto_prepare.h) as the next undoable step (the dialog's "Find parts, pairs and
  // features", on by default).
  void new_from_meshes(const std::filesystem::path& source, const std::filesystem::path& target, bool align = false,
                       bool prepare = false);
  // Edit > Auto-prepare: the open project's parts, pairs and tip features made automatically, computed
  // on the worker and applied as one undoable step. Refused (nothing changes) if the project was
  // edited while it ran.
  void auto_prepare();
  // Saves to the project file (asks for one if there is none). Returns false if it did not save.
  bool save();
  bool save_as(const std::filesystem::path& path);
  // If a never saved project of an earlier session left an autosave, offers to recover it
  // (mm::find_unsaved_recoveries, the newest).
  void offer_unsaved_recovery();
  // Quit as the menu does: asks to save unsaved work first.
  void request_quit();

  // ---- Frames ----
  // Runs frames until the user quits; returns the process exit code.
  int run();
  // One frame.
  void step();
  bool quitting() const { return quit_; }
  // Queues an input event for the next frames (events are spread over frames so that a press and
  // a release never fall in the same frame).
  void inject(const InputEvent& event);
  // Work is queued or running (loading, correspondence, previews), or input is still queued.
  bool busy() const;
  // Steps until not busy (and then two more frames so the UI shows the result); false on timeout.
  bool run_until_idle(int max_frames = 2000);

  // Makes this App's window and Dear ImGui context current: needed before calling into the views
  // from outside step() when several Apps exist (tests).
  void make_current();

  // ---- State, for tests and documentation ----
  const Document* document() const { return doc_.get(); }
  ObjectView& object_view() { return *object_view_; }
  Worker& worker() { return *worker_; }  // for tests that hold the worker busy
  ComponentView& component_view() { return *component_view_; }
  FrameView& frame_view() { return *frame_view_; }
  ViewKind view() const { return view_; }
  void set_view(ViewKind v) { view_ = v; }
  // The view to show once the project being opened is installed (opening shows the object view
  // otherwise): the editor's --view.
  void set_view_after_open(ViewKind v) { view_after_open_ = v; }
  const std::string& status() const { return status_; }
  bool status_is_error() const { return status_error_; }
  // Unsaved work: modified since the last save, or recovered from an autosave and not saved yet.
  bool unsaved() const;
  const std::vector<CommandRecord>& command_log() const { return command_log_; }
  const std::vector<HistoryNote>& notes() const { return notes_; }
  // The rectangle of a widget as last drawn (logical window pixels), by the name the UI gave it
  // ("history/undo/0", "tool/cut", "viewport/source", "dialog/save", ...).
  std::optional<Rect> widget_rect(const std::string& name) const;
  // The last frame as an image (framebuffer pixels, rows top down).
  Image screenshot() const;
  void save_screenshot(const std::filesystem::path& path) const;
  float pixel_scale() const { return pixel_scale_; }
  // The autosave file of the current document: beside its project, or for a project never saved in
  // mm::unsaved_autosave_dir() under this session's name.
  std::filesystem::path autosave_path() const;
  // Writes the autosave now (if there is unsaved work).
  void autosave_now();
  const FileDialog& file_dialog() const { return *file_dialog_; }
  bool help_open() const { return help_; }
  // In the last frame: a menu, popup or dialog was open; a tooltip was shown.
  bool popup_open() const { return popup_open_; }
  bool tooltip_shown() const { return tooltip_shown_; }
  // Whether the UI font draws `codepoint` itself (not as its fallback "?"); call make_current first
  // when several Apps exist.
  bool font_has(unsigned codepoint) const;
  // The UI font is DejaVu Sans (else Dear ImGui's built-in font, Latin-1 only).
  bool system_font() const { return system_font_; }
  const std::vector<std::filesystem::path>& recent_projects() const;

 private:
  void feed_input();
  void draw_ui();
  void draw_menu_bar();
  void draw_status_bar(const Rect& rect);
  void draw_dialogs();
  void draw_help();
  void apply_actions();
  void install(std::unique_ptr<Document> doc, std::string message);
  void start_open(const std::filesystem::path& project);
  void start_recover(const Recovery& recovery);
  AutosavePolicy autosave_policy() const;
  AutosaveSchedule::Clock::time_point clock() const;  // the App's clock (fixed steps in tests)
  // Runs `then` once unsaved work has been saved or deliberately discarded.
  void after_saving_or_discarding(std::function<void()> then);
  // Removes the document's autosave, and the one it was recovered from.
  void remove_autosave();
  void message(const std::string& text);
  void error(const std::string& text);
  void update_title();
  void setup_imgui_style(float scale, float pixel_scale);

  AppOptions options_;
  std::unique_ptr<Window> window_;
  ImGuiContext* imgui_ = nullptr;
  std::unique_ptr<Renderer> renderer_;
  std::unique_ptr<ObjectView> object_view_;
  std::unique_ptr<ComponentView> component_view_;
  std::unique_ptr<FrameView> frame_view_;
  std::unique_ptr<FileDialog> file_dialog_;
  std::unique_ptr<RecentProjects> recent_;
  std::unique_ptr<Document> doc_;
  // Declared after the views: destroyed first, so no finished job outlives what it refers to.
  std::unique_ptr<Worker> worker_;

  ViewKind view_ = ViewKind::kObject;
  std::optional<ViewKind> view_after_open_;
  std::vector<Action> actions_;
  std::vector<InputEvent> pending_input_;
  std::vector<CommandRecord> command_log_;
  std::vector<HistoryNote> notes_, undone_notes_;
  std::map<std::string, Rect> probes_;
  std::string status_;
  bool status_error_ = false;
  std::string title_;
  bool quit_ = false;
  bool recovered_ = false;                    // the document came from an autosave and is not saved yet
  std::filesystem::path recovered_for_;       // the project file it belongs to (empty: never saved)
  std::filesystem::path recovered_autosave_;  // the autosave it came from, removed once it is saved
  std::optional<AutosaveSchedule> schedule_;
  std::string session_;  // names this session's autosave of a project never saved
  double time_ = 0;
  std::chrono::steady_clock::time_point start_, last_frame_;
  float ui_scale_ = 1, pixel_scale_ = 1, font_scale_ = 0, font_pixel_scale_ = 0;
  std::uint64_t shown_revision_ = ~std::uint64_t{0};

  // Dialog state.
  std::function<void()> after_save_;  // continuation of "save or discard?"
  bool ask_save_ = false;
  std::optional<Recovery> ask_recover_;  // an autosave to offer
  enum class FileAction { kNone, kOpen, kSaveAs, kNewSource, kNewTarget };
  FileAction file_action_ = FileAction::kNone;
  bool new_dialog_ = false;
  std::string new_source_, new_target_;
  bool new_align_ = true, new_prepare_ = true;
  bool about_ = false;
  bool help_ = false;  // the Help window (Help > User guide and shortcuts, F1)
  bool popup_open_ = false, tooltip_shown_ = false, system_font_ = false;
};

}  // namespace mm::gui
