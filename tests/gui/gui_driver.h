// Drives the real editor in tests: an App in an (unmapped) X window, stepped frame by frame with
// synthetic mouse and keyboard input, read back through its framebuffer and its state.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <filesystem>
#include <memory>
#include <string>

#include "gui/app.h"
#include "tests/demo_meshes.h"
#include "gui/object_view.h"
#include "gui/worker.h"

namespace mm::gui::test {

std::filesystem::path source_dir();
std::filesystem::path asset(const std::string& name);
// A fresh, empty folder under the build tree for one test.
std::filesystem::path scratch(const std::string& name);
std::string read_text(const std::filesystem::path& path);

using Rgb = std::array<int, 3>;
// Colour difference, and chromaticity (colour over brightness) difference: shading scales a colour,
// so two components of one colour differ in brightness but not in chromaticity.
double distance(const Rgb& a, const Rgb& b);
double chroma_distance(const Rgb& a, const Rgb& b);

// A job of the test that keeps the editor's single worker busy until released (or destroyed), so
// that what the test does meanwhile finds the editor's own jobs queued: deterministic cancels.
class WorkerHold {
 public:
  explicit WorkerHold(Worker& worker);
  ~WorkerHold() { release(); }
  WorkerHold(const WorkerHold&) = delete;
  WorkerHold& operator=(const WorkerHold&) = delete;
  void release() { *released_ = true; }

 private:
  std::shared_ptr<std::atomic<bool>> released_ = std::make_shared<std::atomic<bool>>(false);
};

class Driver {
 public:
  // An editor window of 1280 x 800 logical pixels, fixed clock, UI scale 1 (unless given), autosave
  // off (or 1 s of the test clock after a change), its own config folder, and $XDG_STATE_HOME (where
  // unsaved projects autosave) set to `state_dir` (default: the test's folder/state).
  explicit Driver(const std::string& test_name, bool autosave = false, float ui_scale = 1,
                  std::filesystem::path state_dir = {});
  App& app() { return *app_; }
  ObjectView& view() { return app_->object_view(); }
  const Document& doc() const;
  const std::filesystem::path& dir() const { return dir_; }

  // Opens a project and waits until it and its correspondence are ready.
  void open(const std::filesystem::path& project);
  void idle();
  void frames(int n);

  void move(const glm::dvec2& p);
  void click(const glm::dvec2& p, Modifiers mods = {}, MouseButton button = MouseButton::kLeft);
  void drag(const glm::dvec2& from, const glm::dvec2& to, MouseButton button = MouseButton::kLeft, int steps = 12);
  void key(int code, Modifiers mods = {});
  void type(const std::string& text);
  // Clicks the centre of a widget the UI named (App::widget_rect); fails the test if it is absent.
  void click_widget(const std::string& name, Modifiers mods = {});
  // The same without waiting for the editor to be idle afterwards (a few frames only), for a widget
  // anywhere, the status bar's included: to click while a job of the test holds the worker.
  void press_widget(const std::string& name);
  bool has_widget(const std::string& name) const;
  // Scrolls the panel under a widget until the widget is above the status bar (panels taller than
  // the window: the frame view's Export section, the object view's Target placement).
  void scroll_into_view(const std::string& name);

  // Component id by name, and a window position where it is visible.
  ComponentId id(int side, const std::string& name) const;
  glm::dvec2 where(int side, const std::string& name);
  // The colour of the last frame at a window position (logical pixels).
  Rgb pixel(const glm::dvec2& p) const;
  // The frame has content: many distinct colours, not one flat fill.
  bool frame_has_content() const;
  std::vector<std::vector<std::string>> constraints() const;
  void screenshot(const std::string& file) const;  // into the test's scratch folder

 private:
  std::filesystem::path dir_;
  std::unique_ptr<App> app_;
};

// Passes triangles of component `from` to its neighbour `to` with the pass tool (which must be
// selected): picks two vertices of their boundary and an inner vertex of `from` between them, then
// Enter; tries the reverse order if the first one encloses the rest of `from` instead (refused).
void pass_triangles(Driver& d, int side, const std::string& from, const std::string& to);

}  // namespace mm::gui::test
