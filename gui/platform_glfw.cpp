// The one file that talks to GLFW (STYLE.md §9): window, OpenGL context, input events.
#include <epoxy/gl.h>

#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cstdlib>
#include <mutex>
#include <string>
#include <thread>

#include "core/base/error.h"
#include "gui/platform.h"

namespace mm::gui {
namespace {

std::mutex g_error_mutex;
std::string g_last_error;
int g_windows = 0;  // GLFW is terminated with the last window

void on_glfw_error(int code, const char* description) {
  std::lock_guard lock(g_error_mutex);
  g_last_error = cat(description, " (GLFW error ", code, ")");
}

std::string last_error() {
  std::lock_guard lock(g_error_mutex);
  return g_last_error.empty() ? std::string("unknown error") : g_last_error;
}

int translate_key(int k) {
  if ((k >= GLFW_KEY_A && k <= GLFW_KEY_Z) || (k >= GLFW_KEY_0 && k <= GLFW_KEY_9) || k == GLFW_KEY_SPACE) return k;
  switch (k) {
    case GLFW_KEY_TAB:
      return key::kTab;
    case GLFW_KEY_LEFT:
      return key::kLeft;
    case GLFW_KEY_RIGHT:
      return key::kRight;
    case GLFW_KEY_UP:
      return key::kUp;
    case GLFW_KEY_DOWN:
      return key::kDown;
    case GLFW_KEY_PAGE_UP:
      return key::kPageUp;
    case GLFW_KEY_PAGE_DOWN:
      return key::kPageDown;
    case GLFW_KEY_HOME:
      return key::kHome;
    case GLFW_KEY_END:
      return key::kEnd;
    case GLFW_KEY_INSERT:
      return key::kInsert;
    case GLFW_KEY_DELETE:
      return key::kDelete;
    case GLFW_KEY_BACKSPACE:
      return key::kBackspace;
    case GLFW_KEY_ENTER:
      return key::kEnter;
    case GLFW_KEY_ESCAPE:
      return key::kEscape;
    case GLFW_KEY_KP_ENTER:
      return key::kKeypadEnter;
    case GLFW_KEY_LEFT_SHIFT:
      return key::kLeftShift;
    case GLFW_KEY_RIGHT_SHIFT:
      return key::kRightShift;
    case GLFW_KEY_LEFT_CONTROL:
      return key::kLeftControl;
    case GLFW_KEY_RIGHT_CONTROL:
      return key::kRightControl;
    case GLFW_KEY_LEFT_ALT:
      return key::kLeftAlt;
    case GLFW_KEY_RIGHT_ALT:
      return key::kRightAlt;
    case GLFW_KEY_LEFT_SUPER:
      return key::kLeftSuper;
    case GLFW_KEY_RIGHT_SUPER:
      return key::kRightSuper;
    case GLFW_KEY_F1:
      return key::kF1;
    case GLFW_KEY_F2:
      return key::kF2;
    case GLFW_KEY_F5:
      return key::kF5;
    default:
      return 0;
  }
}

Modifiers translate_mods(int mods) {
  return {(mods & GLFW_MOD_SHIFT) != 0, (mods & GLFW_MOD_CONTROL) != 0, (mods & GLFW_MOD_ALT) != 0,
          (mods & GLFW_MOD_SUPER) != 0};
}

}  // namespace

struct Window::Impl {
  GLFWwindow* window = nullptr;
  std::vector<InputEvent> events;
  // Screen coordinates to logical pixels: GLFW reports the cursor in screen coordinates, which
  // equal logical pixels on every platform GLFW 3.3 supports.
  static Impl& of(GLFWwindow* w) { return *static_cast<Impl*>(glfwGetWindowUserPointer(w)); }
};

Window::Window() : impl_(std::make_unique<Impl>()) {}

Window::~Window() {
  if (impl_->window) glfwDestroyWindow(impl_->window);
  if (--g_windows == 0) glfwTerminate();
}

std::unique_ptr<Window> Window::create(const WindowOptions& options) {
  glfwSetErrorCallback(on_glfw_error);
  bool ready = glfwInit();
  // A display that is set but refuses the connection for a moment (a virtual display busy with
  // other clients: "Failed to open display :99" came back twice in 2026-12-20's full test runs,
  // each time for one test among 87 on the same display) gets a few more tries before the editor
  // gives up; an unset display fails at once.
  for (int attempt = 0; !ready && std::getenv("DISPLAY") && attempt < 5; ++attempt) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ready = glfwInit();
  }
  if (!ready)
    throw Error(cat("cannot open a window: ", last_error(),
                    ". Run the editor on a desktop, or under a virtual display: xvfb-run -a metamorph ..."));
  std::unique_ptr<Window> self(new Window());
  ++g_windows;
  glfwDefaultWindowHints();
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  glfwWindowHint(GLFW_SCALE_TO_MONITOR, GLFW_TRUE);  // HiDPI: the window grows with the content scale
  glfwWindowHint(GLFW_VISIBLE, options.visible ? GLFW_TRUE : GLFW_FALSE);
  glfwWindowHint(GLFW_DEPTH_BITS, 24);
  GLFWwindow* w = glfwCreateWindow(options.width, options.height, options.title.c_str(), nullptr, nullptr);
  if (!w) {
    const std::string why = last_error();
    throw Error(cat("cannot create an OpenGL 3.3 core window: ", why,
                    ". Check the graphics driver (glxinfo | grep 'core profile')"));
  }
  self->impl_->window = w;
  glfwSetWindowUserPointer(w, self->impl_.get());
  glfwMakeContextCurrent(w);
  glfwSwapInterval(1);

  glfwSetCursorPosCallback(
      w, [](GLFWwindow* win, double x, double y) { Impl::of(win).events.push_back(InputEvent::mouse_move(x, y)); });
  glfwSetMouseButtonCallback(w, [](GLFWwindow* win, int button, int action, int mods) {
    if (button > GLFW_MOUSE_BUTTON_MIDDLE || action == GLFW_REPEAT) return;
    const MouseButton b = button == GLFW_MOUSE_BUTTON_LEFT    ? MouseButton::kLeft
                          : button == GLFW_MOUSE_BUTTON_RIGHT ? MouseButton::kRight
                                                              : MouseButton::kMiddle;
    auto e = InputEvent::mouse_button(b, action == GLFW_PRESS, translate_mods(mods));
    glfwGetCursorPos(win, &e.x, &e.y);
    Impl::of(win).events.push_back(e);
  });
  glfwSetScrollCallback(
      w, [](GLFWwindow* win, double dx, double dy) { Impl::of(win).events.push_back(InputEvent::scroll(dx, dy)); });
  glfwSetKeyCallback(w, [](GLFWwindow* win, int k, int, int action, int mods) {
    const int code = translate_key(k);
    if (code == 0) return;
    Impl::of(win).events.push_back(InputEvent::key_event(code, action != GLFW_RELEASE, translate_mods(mods)));
  });
  glfwSetCharCallback(
      w, [](GLFWwindow* win, unsigned codepoint) { Impl::of(win).events.push_back(InputEvent::text(codepoint)); });
  glfwSetWindowCloseCallback(w, [](GLFWwindow* win) {
    glfwSetWindowShouldClose(win, GLFW_FALSE);  // the editor decides (it may ask to save first)
    Impl::of(win).events.push_back(InputEvent::close_request());
  });
  return self;
}

void Window::poll_events(std::vector<InputEvent>& out, double timeout_s) {
  if (timeout_s > 0)
    glfwWaitEventsTimeout(timeout_s);
  else
    glfwPollEvents();
  out.insert(out.end(), impl_->events.begin(), impl_->events.end());
  impl_->events.clear();
}

void Window::post_empty_event() {
  glfwPostEmptyEvent();
}

void Window::swap_buffers() {
  glfwSwapBuffers(impl_->window);
}

void Window::make_current() {
  if (glfwGetCurrentContext() != impl_->window) glfwMakeContextCurrent(impl_->window);
}

Size Window::window_size() const {
  Size s;
  glfwGetWindowSize(impl_->window, &s.width, &s.height);
  return s;
}

Size Window::framebuffer_size() const {
  Size s;
  glfwGetFramebufferSize(impl_->window, &s.width, &s.height);
  return s;
}

float Window::content_scale() const {
  float x = 1, y = 1;
  glfwGetWindowContentScale(impl_->window, &x, &y);
  return x > 0 ? x : 1.0f;
}

void Window::set_title(const std::string& title) {
  glfwSetWindowTitle(impl_->window, title.c_str());
}

std::string Window::clipboard() const {
  const char* text = glfwGetClipboardString(impl_->window);
  return text ? text : "";
}

void Window::set_clipboard(const std::string& text) {
  glfwSetClipboardString(impl_->window, text.c_str());
}

void Window::cursor_position(double& x, double& y) const {
  glfwGetCursorPos(impl_->window, &x, &y);
}

std::string Window::gl_description() const {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return cat(version ? version : "?", " on ", renderer ? renderer : "?");
}

}  // namespace mm::gui
