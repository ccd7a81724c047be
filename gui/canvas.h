// The canvas every 3D viewport of the editor draws into (object, component and frame views): a
// borderless ImGui window over the viewport's rectangle holding one full-size invisible button, so
// that ImGui reports presses, drags and the wheel over the 3D picture and panels above it still take
// the mouse first. And the camera gestures the views share: a left drag turns, a middle drag or a
// Shift+right drag pans, the wheel zooms.
#pragma once

#include <glm/glm.hpp>

#include "gui/camera.h"
#include "gui/frame.h"

namespace mm::gui {

struct CanvasInput {
  bool hovered = false;
  glm::dvec2 mouse{0, 0};  // window coordinates
  glm::dvec2 local{0, 0};  // relative to the viewport's corner
  glm::dvec2 size{1, 1};   // the viewport's size, at least 1 x 1
};

// Begins the window `id` over `rect` and its button "##canvas" (the last item, for probes); the
// caller ends the window with ImGui::End().
CanvasInput begin_canvas(const char* id, const Rect& rect);

// The mouse button whose press activated the canvas: 0 left, 1 right, 2 middle.
int pressed_button();

// The camera gesture of a drag from `from` to `to` (viewport coordinates) with `button` held.
void drag_camera(ArcballCamera& camera, int button, const glm::dvec2& from, const glm::dvec2& to, const glm::dvec2& viewport);

}  // namespace mm::gui
