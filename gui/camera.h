// The per-viewport camera: an arcball (Shoemake's trackball, "the trackball simulation" of the
// Appendix) orbiting a target, with pan, zoom and frame-all; and the screen <-> world mappings the
// tools need (Algorithm A.1 builds its cutting plane from them).
//
// Conventions: world space is the meshes' own space (right-handed, y up for the demo meshes); the
// camera looks down its -z axis. Screen positions are viewport-local logical pixels, origin at the
// top left, y down; depth 0 is the near plane and 1 the far plane (as gluUnProject's winZ).
#pragma once

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <optional>
#include <vector>

namespace mm::gui {

struct Ray {
  glm::dvec3 origin, direction;  // direction is unit length
};

class ArcballCamera {
 public:
  ArcballCamera() = default;

  // Centres the view on a bounding box and moves back until its corners fit a viewport of the
  // given aspect ratio (width / height), keeping the orientation.
  void frame(const glm::dvec3& lo, const glm::dvec3& hi, double aspect = 1);
  // The same for a point set (a mesh's vertices): the view is centred on the points' projection
  // and moved back until all of them fit, so that the shape fills the viewport.
  void frame(const std::vector<glm::dvec3>& points, double aspect = 1);
  // The default orientation: a three-quarter view from the front (+z), y up, turned 30 degrees
  // about y and tilted 15 degrees down, so that depth reads at a glance.
  void reset_orientation();

  // Rotates as if the mouse dragged a sphere filling the viewport from `from` to `to`.
  void rotate(const glm::dvec2& from, const glm::dvec2& to, const glm::dvec2& viewport);
  // Moves the target so that the point under the mouse at the target's depth follows the mouse.
  void pan(const glm::dvec2& delta, const glm::dvec2& viewport);
  // Positive steps move closer (each wheel step by 12%).
  void zoom(double steps);
  // Takes the leader's orientation, and its zoom and pan relative to the framed sphere, so that
  // linked viewports show both meshes the same way.
  void follow(const ArcballCamera& leader);

  glm::dmat4 view() const;
  glm::dmat4 projection(double aspect) const;
  glm::dvec3 eye() const;
  const glm::dquat& rotation() const { return rotation_; }
  void set_rotation(const glm::dquat& q) { rotation_ = glm::normalize(q); }
  double distance() const { return distance_; }
  const glm::dvec3& target() const { return target_; }

  // World -> viewport pixels; nothing behind the eye.
  std::optional<glm::dvec2> project(const glm::dvec3& world, const glm::dvec2& viewport) const;
  // Viewport pixels and depth in [0, 1] -> world (gluUnProject).
  glm::dvec3 unproject(const glm::dvec2& screen, double depth, const glm::dvec2& viewport) const;
  // The world offset that keeps `world` under the mouse through a drag from `from` to `to` (viewport
  // pixels): the move in the plane parallel to the screen at its depth.
  glm::dvec3 drag_offset(const glm::dvec3& world, const glm::dvec2& from, const glm::dvec2& to,
                         const glm::dvec2& viewport) const;
  // The view ray through a pixel, from the near plane.
  Ray ray(const glm::dvec2& screen, const glm::dvec2& viewport) const;

  // A key that changes whenever what the camera shows changes (caches of picking buffers).
  bool same_view(const ArcballCamera& o) const {
    return rotation_ == o.rotation_ && target_ == o.target_ && distance_ == o.distance_ && radius_ == o.radius_;
  }

 private:
  glm::dquat rotation_{1, 0, 0, 0};  // world -> camera rotation
  glm::dvec3 target_{0, 0, 0};
  double distance_ = 3;
  glm::dvec3 centre_{0, 0, 0};  // of the framed sphere
  double radius_ = 1;
  double fov_y_ = glm::radians(30.0);
};

// Algorithm A.1, step 2: the cutting plane of a line a-b drawn on the screen is the plane through
// p0, p1 (the points on the near plane under a and b) and p2 (the point on the far plane under the
// midpoint); its normal is (p1 - p0) x (p2 - p0), normalised. It contains every view ray through
// the line, so it looks like the line from the camera. Screen positions as in ArcballCamera.
struct ScreenPlane {
  glm::dvec3 point, normal;
};
ScreenPlane screen_line_plane(const ArcballCamera& camera, const glm::dvec2& a, const glm::dvec2& b,
                              const glm::dvec2& viewport);

// The ray parameter where `ray` meets triangle (p0, p1, p2) (Moeller-Trumbore), if it does.
std::optional<double> intersect_triangle(const Ray& ray, const glm::dvec3& p0, const glm::dvec3& p1,
                                         const glm::dvec3& p2);

}  // namespace mm::gui
