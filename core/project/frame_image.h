// PNG frames of a morph without a GPU (`metamorph-cli morph --format png`): a small z-buffered
// rasteriser with Lambert shading under a head light, in a three-quarter view that fits every frame.
// The editor's frame view exports its PNG frames with it too, so both need no GPU.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/project/project.h"

namespace mm {

struct RgbaImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  // rows top down
};

// An orthographic view: world -> camera rotation (camera looks down -z, y up) and the sphere it fits.
struct RasterView {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double radius = 1;
};
// The editor's default orientation (turned 30 degrees about y, tilted 15 degrees down) fitted to
// every point of every frame, so that the camera stays put through the sequence.
RasterView fit_view(std::span<const std::vector<Eigen::Vector3d>> frames);

// Renders triangles (vertex indices into `positions`) with one colour per triangle (RGB in 0..1, as
// the editor's palette), shaded as the editor's mesh shader shades them (shaders/mesh.frag.glsl: a
// headlight from slightly upper left, 30% ambient, a faint highlight) over the editor's background.
// Triangles whose entry of `face_striped` is non-zero (null components) get the editor's diagonal
// stripes, 6 pixels wide; an empty `face_striped` stripes nothing.
RgbaImage rasterize(std::span<const std::array<int, 3>> triangles, std::span<const Eigen::Vector3d> positions,
                    std::span<const Colour> face_colour, int width, int height, const RasterView& view,
                    std::span<const std::uint8_t> face_striped = {});

// PNG bytes of an image, and writing them atomically (mm::Error on failure).
std::string png_bytes(const RgbaImage& image);
void write_png_atomically(const std::filesystem::path& path, const RgbaImage& image);

}  // namespace mm
