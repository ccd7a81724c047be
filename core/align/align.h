// Automatic alignment of the target mesh onto the source (issue 18, item 1): the similarity
// (rotation, uniform scale, translation) that lays the target over the source, for two meshes as
// people find them (other units, another up axis, turned).
//
// The method:
//  1. Both surfaces are sampled by area (`AlignOptions::samples` points each, stratified, with a fixed
//     seed, so the result is the same on every run).
//  2. The scale is the square root of the ratio of the surface areas, so that both have the same area;
//     it is not refined, since ICP on two different shapes tends to shrink one into the other.
//  3. Starts: the principal axes of the target's samples onto the source's, in every order and every
//     sign that makes a rotation (24), and the rotation the files have (the identity), each with the
//     centroids laid over each other.
//  4. Each start is refined by symmetric ICP: every sample of either surface is matched to its nearest
//     sample of the other, matches further than three times their median are dropped, and the best
//     rotation and translation of the rest (Kabsch, core/interp/fit.h) is taken, until it settles.
//  5. The result is the refined start with the smallest symmetric distance: the mean, over the samples
//     of both surfaces, of the distance to the nearest sample of the other, as a fraction of the
//     source's bounding-box diagonal. Three rules keep what the files say where the shapes alone do
//     not decide: the files as they lie (the target not moved at all) win unless the best start is
//     closer by more than 15 %; else the refined start from the files' own orientation wins on the
//     same terms (meshes people find mostly share their up axis, and two different shapes, a T and a
//     U, often fit a little better lying across each other); and starts within 1 % of the best are
//     ties that go by the smallest rotation, so a symmetric shape is not turned round.
#pragma once

#include <vector>

#include "core/mesh/mesh.h"
#include "core/mesh/placement.h"

namespace mm {

struct AlignOptions {
  int samples = 3000;     // per surface
  int iterations = 60;    // ICP iterations per start at most
  // Starts whose symmetric distance is within this fraction of the best one's are ties (step 5).
  double tie = 0.01;
  // The files as they lie, else their orientation, are kept unless a move brings the surfaces closer
  // by more than this fraction (step 5).
  double keep_files = 0.15;
};

// A landmark pair the user gave (a feature-vertex pair): its point on the source, and on the target
// where the target's points are now.
struct Landmark {
  Eigen::Vector3d source, target;
};

struct Alignment {
  Placement placement;  // the target's, from its file's coordinates onto the source's
  int landmarks = 0;    // landmark pairs it was fitted to (0: the surfaces alone decided)
  // The symmetric distance (step 5) before (the files as they are, the target not moved), where
  // `target_now` has the target, and after.
  double distance_before = 0, distance_now = 0, distance_after = 0;
  double rotation_degrees = 0;  // the angle of placement.rotation
  int starts = 0;               // how many starts were refined
};

// Throws mm::Error when either mesh has no area. `source` is taken as it is; `target`'s points are
// where `target_now` put them (the identity: as in its file), and the result places the target's
// file coordinates. With three or more `landmarks` that span a plane on both meshes, the user's pairs
// decide instead of steps 3-5: the rotation and translation that lay them best over each other
// (Kabsch), at the area scale of step 2.
Alignment align_meshes(const TriMesh& source, const TriMesh& target, const Placement& target_now = {},
                       const AlignOptions& options = {}, const std::vector<Landmark>& landmarks = {});

}  // namespace mm
