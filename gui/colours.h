// Component colours (thesis Figs 6.4-6.10: corresponding components share a colour). Each
// correspondence node of G_st gets one palette colour, chosen from its first source component's
// position in the source's component list (target-only nodes continue after the source's), so that
// source colours stay put while pairs change. A user colour from the project (MeshSpec::colours)
// overrides the palette for its component and, where its partner has none, for the partner too.
// Members of null nodes (paired with the null component) are flagged to be drawn striped.
#pragma once

#include <array>
#include <map>
#include <set>
#include <vector>

#include <glm/glm.hpp>

#include "gui/correspondence.h"

namespace mm::gui {

// Twelve distinct colours of moderate saturation, then hues stepped by the golden angle.
glm::vec3 palette_colour(int index);

inline const glm::vec3 kSelectionColour{1.0f, 0.88f, 0.22f};

struct ColourInput {
  std::array<std::vector<int>, 2> components;       // component ids per side, in list order
  std::array<std::map<int, glm::vec3>, 2> user;     // user colours by component id
  const std::vector<DeducedPair>* pairs = nullptr;  // G_st's nodes, or none yet
};

struct ComponentColours {
  std::array<std::map<int, glm::vec3>, 2> colour;  // every component of the input
  std::array<std::set<int>, 2> null;               // members of null nodes
};

ComponentColours assign_colours(const ColourInput& input);

// Style of a component as drawn: highlighted when selected, pulsing towards white while it is a
// candidate (`phase` in [0, 1], from the clock).
glm::vec3 selected_colour(const glm::vec3& c);
glm::vec3 blink_colour(const glm::vec3& c, double phase);

}  // namespace mm::gui
