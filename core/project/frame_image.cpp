#include "core/project/frame_image.h"

#include <stb/stb_image_write.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/error.h"

namespace mm {

RasterView fit_view(std::span<const std::vector<Eigen::Vector3d>> frames) {
  RasterView view;
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(-30.0 * M_PI / 180, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Matrix3d tilt = Eigen::AngleAxisd(15.0 * M_PI / 180, Eigen::Vector3d::UnitX()).toRotationMatrix();
  view.rotation = tilt * yaw;
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const auto& frame : frames)
    for (const auto& p : frame) {
      const Eigen::Vector3d q = view.rotation * p;
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  if (!(lo.x() <= hi.x())) return view;
  view.centre = view.rotation.transpose() * ((lo + hi) / 2);
  view.radius = std::max((hi - lo).head<2>().maxCoeff() / 2, 1e-9);
  return view;
}

RgbaImage rasterize(std::span<const std::array<int, 3>> triangles, std::span<const Eigen::Vector3d> positions,
                    std::span<const Colour> face_colour, int width, int height, const RasterView& view,
                    std::span<const std::uint8_t> face_striped) {
  if (width < 1 || height < 1 || width > 16384 || height > 16384)
    throw Error(cat("image size ", width, "x", height, " is out of range (1 to 16384 pixels a side)"));
  RgbaImage image{width, height, std::vector<std::uint8_t>(static_cast<size_t>(width) * height * 4)};
  // Background: the editor's vertical gradient.
  for (int y = 0; y < height; ++y) {
    const double s = double(y) / std::max(1, height - 1);
    const double c[3] = {0.30 + (0.12 - 0.30) * s, 0.33 + (0.13 - 0.33) * s, 0.38 + (0.15 - 0.38) * s};
    for (int x = 0; x < width; ++x)
      for (int k = 0; k < 3; ++k) image.rgba[(static_cast<size_t>(y) * width + x) * 4 + k] = std::uint8_t(c[k] * 255 + 0.5);
    for (int x = 0; x < width; ++x) image.rgba[(static_cast<size_t>(y) * width + x) * 4 + 3] = 255;
  }
  const double scale = 0.9 * std::min(width, height) / (2 * view.radius);
  std::vector<Eigen::Vector3d> screen(positions.size());
  for (size_t i = 0; i < positions.size(); ++i) {
    const Eigen::Vector3d q = view.rotation * (positions[i] - view.centre);
    screen[i] = Eigen::Vector3d(width / 2.0 + q.x() * scale, height / 2.0 - q.y() * scale, q.z());
  }
  std::vector<double> depth(static_cast<size_t>(width) * height, -std::numeric_limits<double>::infinity());
  for (size_t t = 0; t < triangles.size(); ++t) {
    const auto& tri = triangles[t];
    const Eigen::Vector3d &a = screen[tri[0]], &b = screen[tri[1]], &c = screen[tri[2]];
    // The editor's flat shading (shaders/mesh.frag.glsl), in camera space: the normal turned to the
    // eye (two-sided; the view is orthographic, the eye along +z), diffuse from a light slightly
    // from the upper left over 30% ambient, and a faint white highlight.
    Eigen::Vector3d n = (view.rotation * (positions[tri[1]] - positions[tri[0]]))
                            .cross(view.rotation * (positions[tri[2]] - positions[tri[0]]));
    const double len = n.norm();
    if (!(len > 0)) continue;
    n /= len;
    if (n.z() < 0) n = -n;
    const Eigen::Vector3d to_eye = Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d light = Eigen::Vector3d(-0.3, 0.45, 1.0).normalized();
    const double diffuse = std::max(n.dot(light), 0.0);
    const double specular = std::pow(std::max(n.dot((light + to_eye).normalized()), 0.0), 48.0) * 0.15;
    const Colour colour = t < face_colour.size() ? face_colour[t] : Colour{0.6f, 0.6f, 0.6f};
    const bool striped = t < face_striped.size() && face_striped[t] != 0;
    std::uint8_t rgb[2][3];  // plain, and the dark stripe of a null component
    for (int k = 0; k < 3; ++k) {
      const double c = colour[k] * (0.3 + 0.7 * diffuse) + specular;
      rgb[0][k] = std::uint8_t(std::clamp(c, 0.0, 1.0) * 255 + 0.5);
      rgb[1][k] = std::uint8_t(std::clamp(c * 0.3, 0.0, 1.0) * 255 + 0.5);
    }
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(width - 1, int(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, int(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(height - 1, int(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        const double w0 = ((b.x() - px) * (c.y() - py) - (b.y() - py) * (c.x() - px)) / area;
        const double w1 = ((c.x() - px) * (a.y() - py) - (c.y() - py) * (a.x() - px)) / area;
        const double w2 = 1 - w0 - w1;
        if (w0 < 0 || w1 < 0 || w2 < 0) continue;
        const double z = w0 * a.z() + w1 * b.z() + w2 * c.z();
        const size_t i = static_cast<size_t>(y) * width + x;
        if (z <= depth[i]) continue;  // larger z is nearer (the camera looks down -z)
        depth[i] = z;
        // The editor's stripes run along x + y = const with y up (gl_FragCoord), 6 pixels each.
        const int stripe = striped ? ((x + (height - 1 - y)) / 6) % 2 : 0;
        for (int k = 0; k < 3; ++k) image.rgba[i * 4 + k] = rgb[stripe][k];
      }
  }
  return image;
}

std::string png_bytes(const RgbaImage& image) {
  if (image.width < 1 || image.height < 1) throw Error("cannot write an empty image");
  std::string out;
  auto sink = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<size_t>(size));
  };
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, 4, image.rgba.data(), image.width * 4))
    throw Error("cannot encode the PNG image");
  return out;
}

void write_png_atomically(const std::filesystem::path& path, const RgbaImage& image) {
  write_file_atomically(path, png_bytes(image));
}

}  // namespace mm
