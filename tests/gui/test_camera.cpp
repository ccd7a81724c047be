// The arcball camera and the screen <-> world mappings of the cut tool (Algorithm A.1, step 2).
#include <gtest/gtest.h>

#include <random>

#include "gui/camera.h"

namespace mm::gui {
namespace {

ArcballCamera random_camera(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  ArcballCamera camera;
  camera.frame(glm::dvec3(u(rng), u(rng), u(rng)) - 1.0, glm::dvec3(u(rng), u(rng), u(rng)) + 1.0, 1.3);
  camera.rotate({400 + 200 * u(rng), 300 + 200 * u(rng)}, {400 + 200 * u(rng), 300 + 200 * u(rng)}, {800, 600});
  camera.pan({30 * u(rng), 30 * u(rng)}, {800, 600});
  camera.zoom(2 * u(rng));
  return camera;
}

TEST(Camera, ProjectInvertsUnproject) {
  const unsigned seed = 20261213;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0, 800), y(0, 600), depth(0.05, 0.95);
  for (int i = 0; i < 200; ++i) {
    const ArcballCamera camera = random_camera(rng);
    const glm::dvec2 p(x(rng), y(rng));
    const glm::dvec3 world = camera.unproject(p, depth(rng), {800, 600});
    const auto back = camera.project(world, {800, 600});
    ASSERT_TRUE(back) << "seed " << seed << " case " << i;
    EXPECT_NEAR(back->x, p.x, 1e-6) << "seed " << seed << " case " << i;
    EXPECT_NEAR(back->y, p.y, 1e-6) << "seed " << seed << " case " << i;
  }
}

TEST(Camera, ScreenYGrowsDownwards) {
  ArcballCamera camera;
  camera.reset_orientation();
  camera.frame({-1, -1, -1}, {1, 1, 1});
  const auto top = camera.project({0, 0.5, 0}, {800, 600});
  const auto bottom = camera.project({0, -0.5, 0}, {800, 600});
  ASSERT_TRUE(top && bottom);
  EXPECT_LT(top->y, bottom->y);  // world y up is screen y smaller
}

TEST(Camera, FrameFitsTheBox) {
  for (double aspect : {0.5, 1.0, 2.0}) {
    ArcballCamera camera;
    camera.reset_orientation();
    const glm::dvec3 lo(-2, -0.5, -1), hi(3, 1.5, 0.5);
    camera.frame(lo, hi, aspect);
    const glm::dvec2 viewport(600 * aspect, 600);
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
    for (int i = 0; i < 8; ++i) {
      const glm::dvec3 corner((i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z);
      auto p = camera.project(corner, viewport);
      ASSERT_TRUE(p);
      min_x = std::min(min_x, p->x), max_x = std::max(max_x, p->x);
      min_y = std::min(min_y, p->y), max_y = std::max(max_y, p->y);
    }
    EXPECT_GE(min_x, 0);
    EXPECT_LE(max_x, viewport.x);
    EXPECT_GE(min_y, 0);
    EXPECT_LE(max_y, viewport.y);
    // ... and nearly fills it in one direction: one corner touches the 8% margin; in perspective the
    // opposite corner, farther away, projects somewhat closer to the centre.
    EXPECT_GT(std::max((max_x - min_x) / viewport.x, (max_y - min_y) / viewport.y), 0.7) << "aspect " << aspect;
  }
}

TEST(Camera, ArcballKeepsTheTargetAndDistance) {
  ArcballCamera camera;
  camera.frame({-1, -1, -1}, {1, 1, 1});
  const double before = glm::length(camera.eye() - camera.target());
  camera.rotate({400, 300}, {500, 250}, {800, 600});
  EXPECT_NEAR(glm::length(camera.eye() - camera.target()), before, 1e-9);
  EXPECT_NEAR(glm::length(camera.rotation()), 1.0, 1e-12);
  // Dragging right turns the scene to the right: a point in front moves right on the screen.
  ArcballCamera turned;
  turned.frame({-1, -1, -1}, {1, 1, 1});
  const auto p0 = turned.project({0, 0, 1}, {800, 600});
  turned.rotate({400, 300}, {450, 300}, {800, 600});
  const auto p1 = turned.project({0, 0, 1}, {800, 600});
  ASSERT_TRUE(p0 && p1);
  EXPECT_GT(p1->x, p0->x);
}

TEST(Camera, FollowCopiesTheViewRelativeToTheFramedBox) {
  ArcballCamera leader, follower;
  leader.frame({-1, -1, -1}, {1, 1, 1});
  follower.frame({9, 9, 9}, {13, 13, 13});  // twice as large, elsewhere
  leader.rotate({400, 300}, {470, 260}, {800, 600});
  leader.zoom(1.5);
  follower.follow(leader);
  EXPECT_NEAR(glm::dot(leader.rotation(), follower.rotation()), 1.0, 1e-12);
  EXPECT_NEAR(follower.distance(), leader.distance() * 2, 1e-9);
}

// Algorithm A.1, step 2: the plane of a screen line contains the view rays through the line, so
// every point on it projects onto the line, and its normal is perpendicular to the line.
TEST(Camera, ScreenLinePlaneContainsTheRaysThroughTheLine) {
  const unsigned seed = 7;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> x(0, 800), y(0, 600), t(0, 1), depth(0.01, 0.99);
  for (int i = 0; i < 100; ++i) {
    const ArcballCamera camera = random_camera(rng);
    const glm::dvec2 a(x(rng), y(rng)), b(x(rng), y(rng));
    if (glm::length(b - a) < 20) continue;
    const ScreenPlane plane = screen_line_plane(camera, a, b, {800, 600});
    EXPECT_NEAR(glm::length(plane.normal), 1.0, 1e-9);
    for (int k = 0; k < 5; ++k) {
      const glm::dvec2 on_line = a + (b - a) * t(rng);
      const glm::dvec3 p = camera.unproject(on_line, depth(rng), {800, 600});
      const double scale = glm::length(p - camera.eye()) + 1;
      EXPECT_NEAR(glm::dot(p - plane.point, plane.normal) / scale, 0, 1e-7) << "seed " << seed << " case " << i;
    }
    // A point off the line is off the plane, on the side its screen position says.
    const glm::dvec2 across = glm::normalize(glm::dvec2(-(b - a).y, (b - a).x));
    const glm::dvec2 mid = (a + b) * 0.5;
    const double left = glm::dot(camera.unproject(mid + across * 10.0, 0.5, {800, 600}) - plane.point, plane.normal);
    const double right = glm::dot(camera.unproject(mid - across * 10.0, 0.5, {800, 600}) - plane.point, plane.normal);
    EXPECT_LT(left * right, 0) << "seed " << seed << " case " << i;
  }
}

TEST(Camera, RayMeetsTriangle) {
  const Ray ray{{0.2, 0.2, 5}, {0, 0, -1}};
  auto t = intersect_triangle(ray, {0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  ASSERT_TRUE(t);
  EXPECT_NEAR(*t, 5, 1e-12);
  EXPECT_FALSE(intersect_triangle({{0.8, 0.8, 5}, {0, 0, -1}}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  EXPECT_FALSE(intersect_triangle({{0.2, 0.2, -5}, {0, 0, -1}}, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}));  // behind
}

}  // namespace
}  // namespace mm::gui
