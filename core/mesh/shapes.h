// Procedural shapes: the thesis's T and U (Fig 4.20, 4.23, 6.8), which the demo assets
// assets/T.obj and assets/U.obj are generated from (`metamorph-cli demo-assets`), and simple
// closed surfaces for tests.
#pragma once

#include <string>

namespace mm {

// The letter T as a closed prism, 20 vertices and 36 triangles (the thesis's T has 36), with groups
// `left` (left half of the bar), `central` (middle of the bar and the stem) and `right`. The bar spans
// x in [-1.5, 1.5], y in [2, 3]; the stem x in [-0.5, 0.5], y in [0, 2]; z in [-0.5, 0.5].
std::string t_shape_obj();

// The letter U as a closed, bent prism of the same size as the T: two vertical arms joined by a
// half ring (outer radius 1.5, inner 0.5, centre (0, 1.5)), with groups `left` and `right` meeting at
// the bottom (x = 0). 8 * (2 * arm_segments + arc_segments) + 4 triangles: 324 with the defaults
// (the thesis's U has 328). `arc_segments` must be even.
std::string u_shape_obj(int arm_segments = 8, int arc_segments = 24);

// A UV sphere of radius `radius` around the origin with `rings` >= 2 latitude bands and
// `segments` >= 3 longitudes, one group `sphere`.
std::string sphere_obj(int rings, int segments, double radius = 1.0);

// A closed cylinder along z (capped with fans), height `height`, `stacks` >= 1 bands, `segments` >= 3
// around; one group `cylinder`.
std::string cylinder_obj(int stacks, int segments, double radius = 1.0, double height = 2.0);

// A torus around the z axis: ring radius `major`, tube radius `minor`, `rings` >= 3 segments around
// the ring and `sides` >= 3 around the tube; one group `torus`. Genus 1.
std::string torus_obj(int rings, int sides, double major = 3.0, double minor = 1.0);

}  // namespace mm
