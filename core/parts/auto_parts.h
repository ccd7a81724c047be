// Automatic parts (issue 18, item 2): one mesh cut into body, legs, neck, head, tail, horns and ears by the
// branches of its curve skeleton, for meshes as people find them (no OBJ groups). The thesis leaves
// decomposition to the user (3.1.2, the Appendix's tools); this makes the same cuts by itself, as
// plane cuts of Algorithm A.1 that the editor records as ordinary decomposition edits.
//
// The method:
//  1. The mean-curvature-flow skeleton of the closed mesh (CGAL's Mean_curvature_flow_skeletonization,
//     Tagliasacchi et al. 2012): a tree of curve points, each with the mesh vertices that contracted
//     onto it. Each skeleton point gets the surface area of its vertices and a radius, the mean
//     distance to them.
//  2. The body's centre is the skeleton point that splits the tree into the most even areas (the
//     tree's area centroid). Branches are the chains between points where the tree forks or ends.
//     Leaf branches with less than a third of `min_area` of the surface, or whose end reaches less
//     than `min_reach` of their own radius (of their outer half) beyond their fork's radius (bumps: a
//     rump, a teat), are folded back into their parent first, the smallest first and one at a time
//     (a spur inside a head goes before the head's branch is judged), until none is left.
//  3. Walking out from the centre, each branch's plane at each skeleton point (normal along the
//     branch) crosses the surface; the crossing nearest the point is a clean loop if it goes round the
//     point (no gap of more than a quarter turn) and no point of it is further than `round` times its
//     mean distance (its radius). Where a branch leaves its parent:
//     - a leaf branch at its first clean loop thinner than `continuation` of its parent's radius (of
//       the body: the loops next to its centre), moved on to a loop thinner by half again that
//       follows within its radius (the rump before a tail);
//     - a leaf branch of the body that narrows before that and widens again by 15 % over a length of
//       twice its narrowest radius (a head without a neck) at that narrowest loop; what of the branch
//       then gets thin again beyond the head's widest loop is the head's own part (an ear);
//     - a branch that forks again at its first thin loop as above, or where earlier at its narrowest
//       clean loop before it widens again by 10 %, if that is thinner than `neck` of its parent's; a
//       branch of the body that is mostly two branches of a size (a pelvis carrying the hind legs) is
//       not cut, its branches are;
//     - a part of the body whose loops stay thin for at least 1.2 of its cut's radius and then widen
//       by 40 % is a neck: its head is cut off where the widening starts.
//     Other branches are more of their parent (a thick chest between the forelegs, the rump). Parts
//     of parts (horns on a head) are found the same way inside their part, at 0.8 of `continuation`,
//     except the part's largest branch if it is at least twice the next, which is the rest of it (a
//     head's snout; two ears of a size are both parts); short branches that fork again at once are
//     looked through (also at the body).
//  4. Kinds, in the mesh's own frame. Legs: the largest set of body parts pointing within 40 degrees
//     of their mean; "down" is the normal of the plane through their tips (of the planes through three
//     tips, the one most tips lie on, within 15 % of a leg's length: a drooping tail's tip is not on
//     it); then every body part within 50 degrees of down that leaves the body below its centroid, at
//     about the legs' height (within the body's radius) and ends near their tips (within 35 %
//     of a leg's length) is a leg. Of the rest, the head is the largest (with the head a neck
//     carries), a long thin part (longer than three times its radius) counting for less in
//     proportion, if it is at least half a leg's area; the one pointing most away from the head is the
//     tail. Parts of the head are horns (round where cut, and at least 2.5 times as long as their
//     radius) or ears (flat where cut: long over short extent at least 1.6, or short). Everything else
//     is a limb. Names follow: leg-front-left ... (front is the head's side, left as seen from
//     behind), neck, head, tail, horn-left ...
// CGAL orders the flow's edge collapses by the addresses of its halfedges; its memory comes from an
// arena that hands out increasing addresses (core/parts/cgal_arena.h), so the skeleton, and the
// parts, are the same on every run, also in a long-lived editor. A cut that fails (a plane that would
// not separate two pieces, as on a handle) is skipped and named in `notes`. Meshes that are not
// closed or are in several pieces get no parts (a note says why).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/decomposition/decomposition.h"

namespace mm {

enum class PartKind { kBody, kLeg, kHead, kNeck, kTail, kHorn, kEar, kLimb };
const char* part_kind_name(PartKind kind);  // "body", "leg", ...

struct AutoPartsOptions {
  double min_area = 0.01;     // parts smaller than this share of the surface are not made (step 3)
  double min_reach = 1.0;     // a leaf branch must reach this many of its radii beyond its fork
  double continuation = 0.5;  // a branch at least this thick, relative to its parent, is more parent
  double neck = 0.8;          // a branch that forks again is a part if it narrows below this
  double round = 2.2;         // a clean loop's farthest point, relative to its mean distance
};

// One plane cut of Algorithm A.1, in the mesh's coordinates: `component` is cut by `plane`, the
// crossing strip through `seed` separating `above` (on the normal's side) from `below`.
struct PartCut {
  std::string component;
  Plane plane;
  Eigen::Vector3d seed = Eigen::Vector3d::Zero();
  std::string above, below;
};

struct AutoPart {
  std::string name;
  PartKind kind = PartKind::kBody;
  std::string parent;        // the part it was cut from (empty for the body)
  Eigen::Vector3d attach = Eigen::Vector3d::Zero();     // the centre of its cut (the body: its centre)
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  // unit, from the attach point out (zero: body)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();   // area-weighted
  double area = 0;           // share of the mesh's surface
  double length = 0;         // from the attach point to the tip, along `direction`
  double radius = 0;         // at its cut
  double flatness = 1;       // its cut's long over its short extent (1: round; an ear is flat)
  VertexHandle tip;          // the vertex furthest out along `direction` (invalid for the body)
};

struct AutoParts {
  std::vector<PartCut> cuts;    // in order; applied to the mesh's single component they give `parts`
  std::vector<AutoPart> parts;  // the body first
  Eigen::Vector3d down = Eigen::Vector3d::Zero();   // the legs' mean direction (zero: no legs found)
  Eigen::Vector3d front = Eigen::Vector3d::Zero();  // towards the head, across `down` (zero: no head)
  int skeleton_points = 0;
  std::vector<std::string> notes;  // what was skipped and why
};

// The parts of `decomposition`'s mesh, whose single component is `component`: the cuts are tried
// on a copy of `decomposition` (which is left as it is), and only those that succeed are returned.
// Throws mm::Error if `component` does not exist or is not the whole mesh.
AutoParts auto_parts(const Decomposition& decomposition, ComponentId component, const AutoPartsOptions& options = {});

}  // namespace mm
