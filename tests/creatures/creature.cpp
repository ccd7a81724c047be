#include "tests/creatures/creature.h"

// CGAL orders some of its work by address; the same arena as the automatic parts
// (core/parts/cgal_arena.h) makes the mesh the same on every call. Defined before any CGAL header.
#include "core/parts/cgal_arena.h"
#define CGAL_ALLOCATOR(T) mm::parts::ArenaAllocator<T>

#include <CGAL/Complex_2_in_triangulation_3.h>
#include <CGAL/IO/facets_in_complex_2_to_triangle_mesh.h>
#include <CGAL/Implicit_surface_3.h>
#include <CGAL/Random.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_default_triangulation_3.h>
#include <CGAL/make_surface_mesh.h>
#include <Eigen/Geometry>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <cmath>
#include <functional>
#include <random>
#include <thread>

#include "core/base/error.h"
#include "core/mesh/load.h"

namespace mm::test {

namespace {

std::string fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

using Tr = CGAL::Surface_mesh_default_triangulation_3;
using C2t3 = CGAL::Complex_2_in_triangulation_3<Tr>;
using GT = Tr::Geom_traits;
using Point = GT::Point_3;

// A primitive's distance field (negative inside; exact enough near the surface for meshing).
struct Primitive {
  enum class Kind { kEllipsoid, kCapsule } kind = Kind::kCapsule;
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();  // ellipsoid: centre, radii
  double ra = 0, rb = 0;                                                      // capsule: radius at a, at b
  int part = 0;

  double distance(const Eigen::Vector3d& p) const {
    if (kind == Kind::kEllipsoid) {
      const Eigen::Vector3d q = (p - a).cwiseQuotient(b);
      return (q.norm() - 1) * b.minCoeff();
    }
    const Eigen::Vector3d ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    return (p - (a + t * ab)).norm() - (ra + t * (rb - ra));
  }
};

// Polynomial smooth minimum: the primitives meet in fillets about `k` wide.
double smooth_min(double x, double y, double k) {
  const double h = std::max(k - std::abs(x - y), 0.0) / k;
  return std::min(x, y) - h * h * k * 0.25;
}

struct Field {
  const std::vector<Primitive>* primitives;
  double blend;
  GT::FT operator()(const Point& p) const {
    const Eigen::Vector3d q(p.x(), p.y(), p.z());
    double d = (*primitives)[0].distance(q);
    for (size_t i = 1; i < primitives->size(); ++i) d = smooth_min(d, (*primitives)[i].distance(q), blend);
    return d;
  }
};

// Meshes the zero set of `field` with Delaunay balls of at most `radius`.
CGAL::Surface_mesh<Point> mesh_field(const Field& field, const Point& inside, double bound, double radius) {
  CGAL::Surface_mesh<Point> out;
  std::thread([&] {
    parts::ArenaScope arena;
    CGAL::get_default_random() = CGAL::Random(7);
    Tr tr;
    C2t3 c2t3(tr);
    CGAL::Implicit_surface_3<GT, std::function<GT::FT(Point)>> surface(
        std::function<GT::FT(Point)>(field), GT::Sphere_3(inside, bound * bound), 1e-6);
    CGAL::Surface_mesh_default_criteria_3<Tr> criteria(30.0, radius, radius / 8);
    CGAL::make_surface_mesh(c2t3, surface, criteria, CGAL::Manifold_tag());
    CGAL::facets_in_complex_2_to_triangle_mesh(c2t3, out);
  }).join();
  return out;
}

}  // namespace

Creature make_creature(unsigned seed, int triangles) {
  std::mt19937 random(seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(random); };
  auto chance = [&](double p) { return uniform(0, 1) < p; };
  Creature c;
  std::vector<Primitive> prims;
  auto part = [&](const std::string& name) {
    c.parts.push_back(name);
    return static_cast<int>(c.parts.size()) - 1;
  };
  // Proportions.
  const double body_length = uniform(1.6, 2.4), body_radius = uniform(0.45, 0.65) * body_length / 2;
  const double leg_length = uniform(0.9, 1.6) * body_radius * 2, leg_radius = uniform(0.22, 0.32) * body_radius;
  const double body_y = leg_length + 0.55 * body_radius;
  const Eigen::Vector3d body_radii(body_length / 2, body_radius, body_radius * uniform(0.8, 1.0));
  {
    Primitive body;
    body.kind = Primitive::Kind::kEllipsoid;
    body.a = {0, body_y, 0};
    body.b = body_radii;
    body.part = part("body");
    prims.push_back(body);
  }
  const double spread = uniform(0.55, 0.72) * body_radii.x(), side = 0.55 * body_radii.z();
  for (const char* fb : {"front", "back"})
    for (const char* lr : {"left", "right"}) {
      Primitive leg;
      const double x = (fb[0] == 'f' ? 1 : -1) * spread, z = (lr[0] == 'l' ? -1 : 1) * side;
      leg.a = {x, body_y - 0.3 * body_radius, z};
      leg.b = {x + uniform(-0.05, 0.05), leg_radius * 0.9, z * 1.1};
      leg.ra = leg_radius;
      leg.rb = leg_radius * uniform(0.7, 0.9);
      leg.part = part(std::string("leg-") + fb + "-" + lr);
      prims.push_back(leg);
    }
  const bool neck = chance(0.6), tail = chance(0.75), ears = chance(0.5);
  const double head_radius = uniform(0.5, 0.75) * body_radius;
  Eigen::Vector3d head_at;
  {
    const Eigen::Vector3d shoulder(0.8 * body_radii.x(), body_y + 0.35 * body_radius, 0);
    if (neck) {
      const double neck_length = uniform(1.0, 1.8) * body_radius, rise = uniform(35, 65) * M_PI / 180;
      Primitive n;
      n.a = shoulder;
      n.b = shoulder + neck_length * Eigen::Vector3d(std::cos(rise), std::sin(rise), 0);
      n.ra = uniform(0.35, 0.45) * body_radius;
      n.rb = uniform(0.6, 0.75) * n.ra;
      n.part = part("neck");
      prims.push_back(n);
      head_at = n.b + 0.7 * head_radius * Eigen::Vector3d(1, 0.2, 0).normalized();
    } else {
      head_at = shoulder + Eigen::Vector3d(0.2 * body_radius + 0.8 * head_radius, 0.2 * head_radius, 0);
    }
    Primitive head;
    head.kind = Primitive::Kind::kEllipsoid;
    head.a = head_at;
    head.b = Eigen::Vector3d(uniform(1.2, 1.5), 1.0, uniform(0.8, 0.95)) * head_radius;
    head.part = part("head");
    prims.push_back(head);
  }
  if (tail) {
    double tail_length = uniform(0.6, 1.2) * body_length;
    const double droop = uniform(10, 50) * M_PI / 180;
    Primitive t;
    t.a = {-0.85 * body_radii.x(), body_y + 0.2 * body_radius, 0};
    // Its tip stays above the ground, at a third of the body's height at least.
    tail_length = std::min(tail_length, (t.a.y() - body_y / 3) / std::sin(droop));
    t.b = t.a + tail_length * Eigen::Vector3d(-std::cos(droop), -std::sin(droop), 0);
    t.ra = uniform(0.16, 0.24) * body_radius;
    t.rb = 0.5 * t.ra;
    t.part = part("tail");
    prims.push_back(t);
  }
  if (ears) {
    // Flat and upright: thin from front to back, wider across.
    const Eigen::Vector3d radii = Eigen::Vector3d(0.14, uniform(0.45, 0.6), 0.3) * head_radius;
    for (const char* lr : {"left", "right"}) {
      Primitive e;
      e.kind = Primitive::Kind::kEllipsoid;
      const double z = (lr[0] == 'l' ? -1 : 1);
      e.a = head_at + head_radius * Eigen::Vector3d(-0.25, 0.8, 0.5 * z) + Eigen::Vector3d(0, 0.9 * radii.y(), 0);
      e.b = radii;
      e.part = part(std::string("ear-") + lr);
      prims.push_back(e);
    }
  }
  c.description = cat("creature ", seed, " (body ", fixed(body_length, 2), " x ", fixed(body_radius, 2),
                      ", legs ", fixed(leg_length, 2), neck ? ", neck" : "", tail ? ", tail" : "",
                      ears ? ", ears" : "", ")");

  const Field field{&prims, 0.12 * body_radius};
  const Point inside(0, body_y, 0);
  const double bound = 2 * (body_length + leg_length + 2 * head_radius);
  // A coarse pass measures the area; the fine pass's bound r on the Delaunay balls gives about
  // `triangles` triangles: they average 0.67 r^2 (measured; an equilateral triangle of circumradius r
  // would have 1.3 r^2).
  const auto coarse = mesh_field(field, inside, bound, 0.08 * body_length);
  double area = 0;
  for (auto f : coarse.faces()) {
    auto h = coarse.halfedge(f);
    const auto& p = coarse.point(coarse.source(h));
    const auto& q = coarse.point(coarse.target(h));
    const auto& r = coarse.point(coarse.target(coarse.next(h)));
    area += std::sqrt(CGAL::squared_area(p, q, r));
  }
  const auto fine = mesh_field(field, inside, bound, std::sqrt(area / (0.67 * std::max(triangles, 100))));

  auto mesh = std::make_shared<TriMesh>();
  std::vector<VertexHandle> handle(fine.number_of_vertices());
  for (auto v : fine.vertices()) {
    const auto& p = fine.point(v);
    handle[v.idx()] = mesh->add_vertex(TriMesh::Point(p.x(), p.y(), p.z()));
  }
  for (auto f : fine.faces()) {
    std::vector<VertexHandle> corners;
    for (auto v : CGAL::vertices_around_face(fine.halfedge(f), fine)) corners.push_back(handle[v.idx()]);
    if (!mesh->add_face(corners).is_valid()) throw InternalError(cat(c.description, ": the surface mesher gave a non-manifold face"));
  }
  // Outward normals: a positive enclosed volume.
  if (signed_volume(*mesh) < 0) {
    auto flipped = std::make_shared<TriMesh>();
    for (auto v : mesh->vertices()) flipped->add_vertex(mesh->point(v));
    for (auto f : mesh->faces()) {
      std::vector<VertexHandle> corners;
      for (auto v : mesh->fv_range(f)) corners.push_back(v);
      std::reverse(corners.begin(), corners.end());
      flipped->add_face(corners);
    }
    mesh = flipped;
  }
  c.part_of_face.resize(mesh->n_faces());
  for (auto f : mesh->faces()) {
    const Eigen::Vector3d centre = face_centroid(*mesh, f);
    int best = 0;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& p : prims)
      if (const double d = p.distance(centre); d < nearest) nearest = d, best = p.part;
    c.part_of_face[f.idx()] = best;
  }
  c.mesh = mesh;
  return c;
}

Creature turned(const Creature& creature, const Eigen::Vector3d& axis, double degrees) {
  Creature out = creature;
  out.mesh = std::make_shared<TriMesh>(*creature.mesh);
  const Eigen::Matrix3d turn = Eigen::AngleAxisd(degrees * M_PI / 180, axis.normalized()).toRotationMatrix();
  for (auto v : out.mesh->vertices()) out.mesh->set_point(v, to_om(turn * to_eigen(out.mesh->point(v))));
  out.description += cat(", turned by ", fixed(degrees, 0), " degrees");
  return out;
}

std::string creature_obj(const Creature& creature, bool groups) {
  if (groups) return obj_text(*creature.mesh, creature.parts, creature.part_of_face, creature.description);
  return obj_text(*creature.mesh, {"creature"}, std::vector<int>(creature.mesh->n_faces(), 0), creature.description);
}

}  // namespace mm::test
