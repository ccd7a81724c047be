#include "gui/canvas.h"

#include <imgui.h>

#include <algorithm>

namespace mm::gui {

CanvasInput begin_canvas(const char* id, const Rect& rect) {
  const glm::vec2 size = rect.size();
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(size.x, size.y));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(0, 0));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowBorderSize, 0);
  ImGui::Begin(id, nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoBackground | ImGuiWindowFlags_NoMove |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus |
                   ImGuiWindowFlags_NoScrollWithMouse | ImGuiWindowFlags_NoFocusOnAppearing);
  ImGui::PopStyleVar(2);
  ImGui::InvisibleButton("##canvas", ImVec2(size.x, size.y),
                         ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                             ImGuiButtonFlags_MouseButtonMiddle);
  const ImGuiIO& io = ImGui::GetIO();
  CanvasInput in;
  in.hovered = ImGui::IsItemHovered();
  in.mouse = glm::dvec2(io.MousePos.x, io.MousePos.y);
  in.local = in.mouse - glm::dvec2(rect.min);
  in.size = glm::dvec2(std::max(size.x, 1.0f), std::max(size.y, 1.0f));
  return in;
}

int pressed_button() {
  const ImGuiIO& io = ImGui::GetIO();
  return io.MouseClicked[0] ? 0 : io.MouseClicked[1] ? 1 : 2;
}

void drag_camera(ArcballCamera& camera, int button, const glm::dvec2& from, const glm::dvec2& to, const glm::dvec2& viewport) {
  if (button == 2 || (button == 1 && ImGui::GetIO().KeyShift))
    camera.pan(to - from, viewport);
  else
    camera.rotate(from, to, viewport);
}

}  // namespace mm::gui
