#include "gui/camera.h"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace mm::gui {

void ArcballCamera::frame(const glm::dvec3& lo, const glm::dvec3& hi, double aspect) {
  std::vector<glm::dvec3> corners;
  for (int i = 0; i < 8; ++i) corners.emplace_back((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
  frame(corners, aspect);
}

void ArcballCamera::frame(const std::vector<glm::dvec3>& points, double aspect) {
  if (points.empty()) return;
  glm::dvec3 lo = points[0], hi = points[0];
  for (const auto& p : points) lo = glm::min(lo, p), hi = glm::max(hi, p);
  centre_ = (lo + hi) * 0.5;
  radius_ = std::max(glm::length(hi - lo) * 0.5, 1e-9);
  target_ = centre_;
  const double tan_y = std::tan(fov_y_ / 2), tan_x = tan_y * (aspect > 0 ? aspect : 1.0);
  const glm::dquat to_world = glm::conjugate(rotation_);
  // The distance at which every point lies inside both fields of view; then the target moves to
  // the middle of the points' projection, and the distance is found again.
  for (int pass = 0; pass < 3; ++pass) {
    double distance = 0;
    for (const auto& p : points) {
      const glm::dvec3 c = rotation_ * (p - target_);  // camera axes, relative to the target
      distance = std::max({distance, c.z + std::abs(c.x) / tan_x, c.z + std::abs(c.y) / tan_y});
    }
    distance_ = std::max(distance * 1.04, radius_ * 0.2);
    if (pass == 2) break;
    double min_u = 1e300, max_u = -1e300, min_v = 1e300, max_v = -1e300;
    for (const auto& p : points) {
      const glm::dvec3 c = rotation_ * (p - target_);
      const double depth = std::max(distance_ - c.z, 1e-9);
      min_u = std::min(min_u, c.x / depth), max_u = std::max(max_u, c.x / depth);
      min_v = std::min(min_v, c.y / depth), max_v = std::max(max_v, c.y / depth);
    }
    target_ += to_world * glm::dvec3((min_u + max_u) / 2 * distance_, (min_v + max_v) / 2 * distance_, 0);
  }
}

void ArcballCamera::reset_orientation() {
  rotation_ = glm::angleAxis(glm::radians(15.0), glm::dvec3(1, 0, 0)) *
              glm::angleAxis(glm::radians(-30.0), glm::dvec3(0, 1, 0));
}

namespace {

glm::dvec3 on_sphere(const glm::dvec2& p, const glm::dvec2& viewport) {
  const double r = std::max(1.0, std::min(viewport.x, viewport.y));
  glm::dvec3 v((2 * p.x - viewport.x) / r, (viewport.y - 2 * p.y) / r, 0);
  const double d2 = v.x * v.x + v.y * v.y;
  if (d2 <= 1)
    v.z = std::sqrt(1 - d2);
  else
    v /= std::sqrt(d2);
  return v;
}

}  // namespace

void ArcballCamera::rotate(const glm::dvec2& from, const glm::dvec2& to, const glm::dvec2& viewport) {
  const glm::dvec3 a = on_sphere(from, viewport), b = on_sphere(to, viewport);
  const glm::dvec3 axis = glm::cross(a, b);
  const double len = glm::length(axis);
  if (len < 1e-12) return;
  const double angle = std::atan2(len, glm::dot(a, b));
  // The axis is in camera space; applying it after the world -> camera rotation turns the scene.
  rotation_ = glm::normalize(glm::angleAxis(angle, axis / len) * rotation_);
}

void ArcballCamera::pan(const glm::dvec2& delta, const glm::dvec2& viewport) {
  const double pixel = 2 * distance_ * std::tan(fov_y_ / 2) / std::max(1.0, viewport.y);
  const glm::dquat to_world = glm::conjugate(rotation_);
  const glm::dvec3 right = to_world * glm::dvec3(1, 0, 0), up = to_world * glm::dvec3(0, 1, 0);
  target_ -= (right * delta.x - up * delta.y) * pixel;
}

void ArcballCamera::zoom(double steps) {
  distance_ = std::clamp(distance_ * std::pow(0.88, steps), radius_ * 0.05, radius_ * 100);
}

void ArcballCamera::follow(const ArcballCamera& leader) {
  rotation_ = leader.rotation_;
  const double scale = radius_ / leader.radius_;
  distance_ = leader.distance_ * scale;
  target_ = centre_ + (leader.target_ - leader.centre_) * scale;
}

glm::dmat4 ArcballCamera::view() const {
  return glm::translate(glm::dmat4(1), glm::dvec3(0, 0, -distance_)) * glm::mat4_cast(rotation_) *
         glm::translate(glm::dmat4(1), -target_);
}

glm::dmat4 ArcballCamera::projection(double aspect) const {
  // Near and far planes bracket the framed sphere wherever the camera is.
  const double to_centre = glm::length(eye() - centre_);
  const double far_plane = to_centre + radius_ * 2;
  const double near_plane = std::max({to_centre - radius_ * 2, far_plane * 1e-3, 1e-6});
  return glm::perspective(fov_y_, aspect > 0 ? aspect : 1.0, near_plane, far_plane);
}

glm::dvec3 ArcballCamera::eye() const {
  return target_ + glm::conjugate(rotation_) * glm::dvec3(0, 0, distance_);
}

std::optional<glm::dvec2> ArcballCamera::project(const glm::dvec3& world, const glm::dvec2& viewport) const {
  const glm::dvec4 clip = projection(viewport.x / viewport.y) * view() * glm::dvec4(world, 1);
  if (clip.w <= 1e-12) return std::nullopt;
  const glm::dvec2 ndc(clip.x / clip.w, clip.y / clip.w);
  return glm::dvec2((ndc.x * 0.5 + 0.5) * viewport.x, (0.5 - ndc.y * 0.5) * viewport.y);
}

glm::dvec3 ArcballCamera::unproject(const glm::dvec2& screen, double depth, const glm::dvec2& viewport) const {
  // Step 1 of Algorithm A.1: window y grows downwards, OpenGL's upwards.
  const glm::dvec4 ndc(2 * screen.x / viewport.x - 1, 1 - 2 * screen.y / viewport.y, 2 * depth - 1, 1);
  const glm::dvec4 world = glm::inverse(projection(viewport.x / viewport.y) * view()) * ndc;
  return glm::dvec3(world) / world.w;
}

glm::dvec3 ArcballCamera::drag_offset(const glm::dvec3& world, const glm::dvec2& from, const glm::dvec2& to,
                                      const glm::dvec2& viewport) const {
  const glm::dvec4 clip = projection(viewport.x / viewport.y) * view() * glm::dvec4(world, 1);
  const double depth = clip.z / clip.w * 0.5 + 0.5;
  return unproject(to, depth, viewport) - unproject(from, depth, viewport);
}

Ray ArcballCamera::ray(const glm::dvec2& screen, const glm::dvec2& viewport) const {
  const glm::dvec3 near_point = unproject(screen, 0, viewport), far_point = unproject(screen, 1, viewport);
  return {near_point, glm::normalize(far_point - near_point)};
}

ScreenPlane screen_line_plane(const ArcballCamera& camera, const glm::dvec2& a, const glm::dvec2& b,
                              const glm::dvec2& viewport) {
  const glm::dvec3 p0 = camera.unproject(a, 0, viewport);
  const glm::dvec3 p1 = camera.unproject(b, 0, viewport);
  const glm::dvec3 p2 = camera.unproject((a + b) * 0.5, 1, viewport);
  const glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
  const double len = glm::length(n);
  return {p0, len > 0 ? n / len : glm::dvec3(0)};
}

std::optional<double> intersect_triangle(const Ray& ray, const glm::dvec3& p0, const glm::dvec3& p1,
                                         const glm::dvec3& p2) {
  const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
  const glm::dvec3 p = glm::cross(ray.direction, e2);
  const double det = glm::dot(e1, p);
  if (std::abs(det) < 1e-18) return std::nullopt;
  const double inv = 1 / det;
  const glm::dvec3 s = ray.origin - p0;
  const double u = glm::dot(s, p) * inv;
  if (u < -1e-9 || u > 1 + 1e-9) return std::nullopt;
  const glm::dvec3 q = glm::cross(s, e1);
  const double v = glm::dot(ray.direction, q) * inv;
  if (v < -1e-9 || u + v > 1 + 1e-9) return std::nullopt;
  const double t = glm::dot(e2, q) * inv;
  if (t < 0) return std::nullopt;
  return t;
}

}  // namespace mm::gui
