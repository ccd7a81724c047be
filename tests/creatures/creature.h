// Procedural creatures for tests and benchmarks (issues 17 and 18): quadrupeds made of a body, four
// legs, a head, and by the seed a neck, a tail and ears, blended into one closed genus-0 surface, with
// the true part of every triangle. They stand in for the "plain meshes as people find them" that the
// automatic parts must cut, and give the ground truth the demo animals cannot (two animals only).
//
// The surface is the zero set of a smooth union of primitive distance fields (an ellipsoid, tapered
// capsules), meshed by CGAL's Delaunay surface mesher (make_surface_mesh, angles of at least 30
// degrees). A triangle belongs to the primitive nearest its centroid. The creature stands on y = 0
// around the origin, its head towards +x, its left side towards -z (left = up x front).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"

namespace mm::test {

struct Creature {
  std::shared_ptr<TriMesh> mesh;
  std::vector<std::string> parts;  // "body", "leg-front-left", ..., "neck", "head", "tail", "ear-left"
  std::vector<int> part_of_face;   // index into `parts`, per face
  std::string description;         // the seed and the proportions drawn, for messages
};

// The creature of `seed` (the same on every call) with about `triangles` triangles.
Creature make_creature(unsigned seed, int triangles = 6000);

// `creature` turned about `axis` by `degrees` about the origin (labels unchanged).
Creature turned(const Creature& creature, const Eigen::Vector3d& axis, double degrees);

// OBJ text: with `groups`, one group per part (the ground truth); without, one plain mesh.
std::string creature_obj(const Creature& creature, bool groups);

}  // namespace mm::test
