#include "gui/colours.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mm::gui {

namespace {

glm::vec3 hsv(double h, double s, double v) {
  h = h - std::floor(h);
  const double i = std::floor(h * 6), f = h * 6 - i;
  const double p = v * (1 - s), q = v * (1 - f * s), t = v * (1 - (1 - f) * s);
  switch (static_cast<int>(i) % 6) {
    case 0:
      return glm::vec3(v, t, p);
    case 1:
      return glm::vec3(q, v, p);
    case 2:
      return glm::vec3(p, v, t);
    case 3:
      return glm::vec3(p, q, v);
    case 4:
      return glm::vec3(t, p, v);
    default:
      return glm::vec3(v, p, q);
  }
}

}  // namespace

glm::vec3 palette_colour(int index) {
  static const glm::vec3 palette[kPaletteSize] = {
      {0.89f, 0.40f, 0.33f},  // coral
      {0.33f, 0.60f, 0.87f},  // sky blue
      {0.45f, 0.75f, 0.40f},  // green
      {0.74f, 0.52f, 0.86f},  // lilac
      {0.93f, 0.63f, 0.30f},  // orange
      {0.33f, 0.75f, 0.73f},  // teal
      {0.87f, 0.45f, 0.64f},  // pink
      {0.66f, 0.56f, 0.40f},  // tan
      {0.52f, 0.58f, 0.95f},  // periwinkle
      {0.68f, 0.78f, 0.36f},  // lime
      {0.62f, 0.36f, 0.33f},  // brick
      {0.45f, 0.49f, 0.68f},  // slate
      {0.55f, 0.85f, 0.65f},  // mint
      {0.60f, 0.38f, 0.62f},  // plum
      {0.86f, 0.74f, 0.58f},  // sand
      {0.38f, 0.60f, 0.68f},  // steel
  };
  if (index < 0) index = -index;
  if (index < kPaletteSize) return palette[index];
  return hsv(0.55 + (index - kPaletteSize) * 0.381966, 0.5, 0.85);
}

void choose_palette(const std::array<std::vector<int>, 2>& components,
                    const std::function<std::vector<int>(int side, int id)>& neighbours,
                    std::array<std::map<int, int>, 2>& palette) {
  std::map<int, int> usage;
  for (int s = 0; s < 2; ++s)
    for (int id : components[s])
      if (auto it = palette[s].find(id); it != palette[s].end()) ++usage[it->second];
  const int total = static_cast<int>(components[0].size() + components[1].size());
  const int choices = std::max(kPaletteSize, total);
  for (int s = 0; s < 2; ++s)
    for (int id : components[s]) {
      if (palette[s].count(id)) continue;
      std::set<int> taken;
      for (int n : neighbours(s, id))
        if (auto it = palette[s].find(n); it != palette[s].end()) taken.insert(it->second);
      int best = 0;
      long best_cost = std::numeric_limits<long>::max();
      for (int i = 0; i < choices; ++i) {
        const long cost = (taken.count(i) ? 1000000L : 0L) + usage[i] * 1000L + i;
        if (cost < best_cost) best_cost = cost, best = i;
      }
      palette[s][id] = best;
      ++usage[best];
    }
}

ComponentColours assign_colours(const ColourInput& input) {
  ComponentColours out;
  std::array<std::set<int>, 2> exists;
  for (int s = 0; s < 2; ++s) exists[s].insert(input.components[s].begin(), input.components[s].end());
  auto palette_of = [&](int side, int id) {
    auto it = input.palette[side].find(id);
    return palette_colour(it != input.palette[side].end() ? it->second : id + side * kPaletteSize / 2);
  };
  auto user = [&](int side, int id) -> const glm::vec3* {
    auto it = input.user[side].find(id);
    return it == input.user[side].end() ? nullptr : &it->second;
  };

  if (input.pairs) {
    for (const auto& pair : *input.pairs) {
      const std::array<const std::vector<int>*, 2> members{&pair.source, &pair.target};
      // Only components that still exist (a result may be older than the document).
      std::array<std::vector<int>, 2> live;
      for (int s = 0; s < 2; ++s)
        for (int id : *members[s])
          if (exists[s].count(id)) live[s].push_back(id);
      if (live[0].empty() && live[1].empty()) continue;
      glm::vec3 node = live[0].empty() ? palette_of(1, live[1].front()) : palette_of(0, live[0].front());
      const glm::vec3* node_user = nullptr;
      for (int s = 0; s < 2 && !node_user; ++s)
        for (int id : live[s])
          if ((node_user = user(s, id))) break;
      if (node_user) node = *node_user;
      const bool is_null = pair.null();
      for (int s = 0; s < 2; ++s)
        for (int id : live[s]) {
          const glm::vec3* own = user(s, id);
          out.colour[s][id] = own ? *own : node;
          if (is_null) out.null[s].insert(id);
        }
    }
  }
  for (int s = 0; s < 2; ++s)
    for (int id : input.components[s])
      if (!out.colour[s].count(id)) {
        const glm::vec3* own = user(s, id);
        out.colour[s][id] = own ? *own : palette_of(s, id);
      }
  return out;
}

glm::vec3 selected_colour(const glm::vec3& c) {
  return glm::mix(c, kSelectionColour, 0.7f);
}

glm::vec3 blink_colour(const glm::vec3& c, double phase) {
  const double pulse = 0.5 - 0.5 * std::cos(phase * 2 * M_PI);  // 0 at phase 0, 1 at phase 0.5
  return glm::mix(c, glm::vec3(1.0f), static_cast<float>(0.65 * pulse));
}

}  // namespace mm::gui
