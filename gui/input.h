// Input events of the editor: what the window system reports (platform_glfw.cpp) and what tests
// inject (App::inject). Positions are in logical window pixels, origin at the top left, y down;
// framebuffer pixels are these times the window's framebuffer scale (HiDPI).
#pragma once

#include <cstdint>

namespace mm::gui {

enum class MouseButton : std::uint8_t { kLeft = 0, kRight = 1, kMiddle = 2 };

// Key codes: printable keys are their upper-case ASCII code ('A'..'Z', '0'..'9', ' '), the others
// start at 256. Values stay below 512 (Dear ImGui 1.86's KeysDown array).
namespace key {
inline constexpr int kTab = 256, kLeft = 257, kRight = 258, kUp = 259, kDown = 260, kPageUp = 261, kPageDown = 262,
                     kHome = 263, kEnd = 264, kInsert = 265, kDelete = 266, kBackspace = 267, kEnter = 268,
                     kEscape = 269, kKeypadEnter = 270, kLeftShift = 271, kRightShift = 272, kLeftControl = 273,
                     kRightControl = 274, kLeftAlt = 275, kRightAlt = 276, kLeftSuper = 277, kRightSuper = 278,
                     kF1 = 279, kF2 = 280, kF5 = 283;
inline constexpr int kCount = 512;
}  // namespace key

struct Modifiers {
  bool shift = false, ctrl = false, alt = false, super = false;
};

struct InputEvent {
  enum class Type : std::uint8_t {
    kMouseMove,    // x, y
    kMouseButton,  // button, down, mods (x, y: where, when known)
    kScroll,       // dx, dy (wheel steps; positive dy scrolls up / zooms in)
    kKey,          // key, down, mods
    kChar,         // codepoint (text input)
    kCloseRequest  // the window's close button or the window manager asked to close
  };
  Type type = Type::kMouseMove;
  double x = 0, y = 0;
  double dx = 0, dy = 0;
  MouseButton button = MouseButton::kLeft;
  bool down = false;
  int key = 0;
  unsigned codepoint = 0;
  Modifiers mods;

  static InputEvent mouse_move(double x, double y) {
    InputEvent e;
    e.type = Type::kMouseMove;
    e.x = x;
    e.y = y;
    return e;
  }
  static InputEvent mouse_button(MouseButton b, bool down, Modifiers mods = {}) {
    InputEvent e;
    e.type = Type::kMouseButton;
    e.button = b;
    e.down = down;
    e.mods = mods;
    return e;
  }
  static InputEvent scroll(double dx, double dy) {
    InputEvent e;
    e.type = Type::kScroll;
    e.dx = dx;
    e.dy = dy;
    return e;
  }
  static InputEvent key_event(int k, bool down, Modifiers mods = {}) {
    InputEvent e;
    e.type = Type::kKey;
    e.key = k;
    e.down = down;
    e.mods = mods;
    return e;
  }
  static InputEvent text(unsigned codepoint) {
    InputEvent e;
    e.type = Type::kChar;
    e.codepoint = codepoint;
    return e;
  }
  static InputEvent close_request() {
    InputEvent e;
    e.type = Type::kCloseRequest;
    return e;
  }
};

}  // namespace mm::gui
