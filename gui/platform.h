// The narrow interface to the window system (STYLE.md §9). Only platform_glfw.cpp includes GLFW;
// everything else sees a Window that makes an OpenGL 3.3 core context current, reports input as
// InputEvents and presents frames.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "gui/input.h"

namespace mm::gui {

struct WindowOptions {
  int width = 1600, height = 1000;  // logical pixels
  std::string title = "Metamorph";
  bool visible = true;  // false: an unmapped window (screenshots, tests); rendering still works
};

struct Size {
  int width = 0, height = 0;
};

class Window {
 public:
  // Creates the window and makes its OpenGL 3.3 core context current on the calling thread. Throws
  // mm::Error with a message naming the problem (no display, no OpenGL 3.3) otherwise.
  static std::unique_ptr<Window> create(const WindowOptions& options);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  // Appends the events that arrived since the last call. With `timeout_s` > 0, first waits up to
  // that long for an event (an idle editor does not spin).
  void poll_events(std::vector<InputEvent>& out, double timeout_s = 0);
  // Wakes a poll_events that is waiting (safe from any thread: the worker calls it when done).
  static void post_empty_event();
  void swap_buffers();
  // Makes this window's OpenGL context current on the calling thread (several windows may exist,
  // e.g. in tests).
  void make_current();

  Size window_size() const;       // logical pixels
  Size framebuffer_size() const;  // device pixels
  // The monitor's content scale (1 on a standard display, 2 on a HiDPI one): the UI scales its
  // fonts and spacing by it.
  float content_scale() const;
  void set_title(const std::string& title);
  std::string clipboard() const;
  void set_clipboard(const std::string& text);
  // Position in logical pixels of the mouse as the window system knows it.
  void cursor_position(double& x, double& y) const;

  // Version string of the OpenGL context, for the About box and error reports.
  std::string gl_description() const;

 private:
  Window();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mm::gui
