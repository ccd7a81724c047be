// Component colours (thesis Figs 6.4-6.10: corresponding components share a colour). Each
// correspondence node of G_st gets the palette colour of its first source component (of its first
// target component for a target-only node). Which palette entry a component gets is view state,
// chosen once per component by choose_palette() (new components take an entry no neighbour and
// few others use), so that colours stay put while pairs change and while other components are cut
// or merged. A user colour from the project (MeshSpec::colours) overrides the palette for its
// component and, where its partner has none, for the partner too. Members of null nodes (paired
// with the null component) are flagged to be drawn striped.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <set>
#include <vector>

#include <glm/glm.hpp>

#include "gui/correspondence.h"

namespace mm::gui {

// Sixteen distinct colours of moderate saturation (none close to the selection's yellow), then
// hues stepped by the golden angle.
glm::vec3 palette_colour(int index);
inline constexpr int kPaletteSize = 16;

inline const glm::vec3 kSelectionColour{1.0f, 0.88f, 0.22f};

struct ColourInput {
  std::array<std::vector<int>, 2> components;       // component ids per side
  std::array<std::map<int, int>, 2> palette;        // palette entry by component id (choose_palette)
  std::array<std::map<int, glm::vec3>, 2> user;     // user colours by component id
  const std::vector<DeducedPair>* pairs = nullptr;  // G_st's nodes, or none yet
};

// Gives every component of `components` without an entry in `palette` one: the entry used by no
// adjacent component (`neighbours(side, id)`) and by the fewest components of both meshes, lowest
// index first. Components are taken in order, so the result is deterministic.
void choose_palette(const std::array<std::vector<int>, 2>& components,
                    const std::function<std::vector<int>(int side, int id)>& neighbours,
                    std::array<std::map<int, int>, 2>& palette);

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
