// An RGBA8 image in memory (rows top to bottom), as read back from the framebuffer, and PNG output.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace mm::gui {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // width * height * 4, row 0 at the top

  bool empty() const { return width == 0 || height == 0; }
  std::array<std::uint8_t, 4> pixel(int x, int y) const;  // clamped to the image
};

// Writes `image` as PNG; throws mm::Error naming the file if it cannot.
void write_png(const std::filesystem::path& path, const Image& image);

}  // namespace mm::gui
