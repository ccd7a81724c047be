// Small ImGui pieces the panels share: a section title, help and error text, and probes (widget
// rectangles recorded by name for tests and documentation, FrameContext::probes).
#pragma once

#include <imgui.h>

#include <string>

#include "gui/frame.h"

namespace mm::gui::widgets {

// Records the last item's rectangle as `name`.
inline void probe(const FrameContext& ctx, const std::string& name) {
  if (!ctx.probes) return;
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  (*ctx.probes)[name] = Rect{{a.x, a.y}, {b.x, b.y}};
}

inline void section(const char* title) {
  ImGui::Spacing();
  ImGui::TextColored(ImVec4(0.62f, 0.75f, 0.95f, 1.0f), "%s", title);
  ImGui::Separator();
}

inline void help(const std::string& text) {
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(0.72f, 0.74f, 0.78f, 1.0f));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

inline void error_text(const std::string& text) {
  if (text.empty()) return;
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.5f, 0.42f, 1.0f));
  ImGui::TextWrapped("%s", text.c_str());
  ImGui::PopStyleColor();
}

}  // namespace mm::gui::widgets
