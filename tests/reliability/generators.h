// Cheap generated inputs for the reliability tests: grids with chosen groups and holes.
#pragma once

#include <functional>
#include <sstream>
#include <string>

namespace mm::test {

// An open W x H grid of unit quads in the z = 0 plane as OBJ, each quad two triangles. `group(i, j)`
// names the group of quad (i, j) ("" drops the quad, leaving a hole).
inline std::string grid_obj(int w, int h, const std::function<std::string(int, int)>& group) {
  std::ostringstream out;
  for (int j = 0; j <= h; ++j)
    for (int i = 0; i <= w; ++i) out << "v " << i << " " << j << " 0\n";
  auto vertex = [&](int i, int j) { return j * (w + 1) + i + 1; };
  std::string current;
  for (int j = 0; j < h; ++j)
    for (int i = 0; i < w; ++i) {
      const std::string g = group(i, j);
      if (g.empty()) continue;
      if (g != current) out << "g " << (current = g) << "\n";
      out << "f " << vertex(i, j) << " " << vertex(i + 1, j) << " " << vertex(i + 1, j + 1) << "\n";
      out << "f " << vertex(i, j) << " " << vertex(i + 1, j + 1) << " " << vertex(i, j + 1) << "\n";
    }
  return out.str();
}

}  // namespace mm::test
