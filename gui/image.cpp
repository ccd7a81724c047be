#include "gui/image.h"

#include <stb/stb_image_write.h>

#include <algorithm>

#include "core/base/error.h"

namespace mm::gui {

std::array<std::uint8_t, 4> Image::pixel(int x, int y) const {
  if (empty()) return {0, 0, 0, 0};
  x = std::clamp(x, 0, width - 1);
  y = std::clamp(y, 0, height - 1);
  const size_t i = (static_cast<size_t>(y) * width + x) * 4;
  return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

void write_png(const std::filesystem::path& path, const Image& image) {
  if (image.empty()) throw Error(cat("cannot write ", path.string(), ": the image is empty"));
  if (path.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(path.parent_path(), ec);
  }
  if (!stbi_write_png(path.string().c_str(), image.width, image.height, 4, image.rgba.data(), image.width * 4))
    throw Error(cat("cannot write ", path.string(), ": check that its folder exists and is writable"));
}

}  // namespace mm::gui
