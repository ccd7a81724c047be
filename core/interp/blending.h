// Boundary blending weights (thesis 5.4.4). Every meta-mesh vertex is driven by the meta-bone of its
// home meta-component; a vertex near a boundary with another meta-component is also driven by that
// component's bone, its partner, with the blending weight
//   w_b = 0.5 + 0.5 * u,  v(f) = w_b * v_home(f) + (1 - w_b) * v_partner(f),
// where u in [0, 1] grows from 0 on the boundary to 1 at the blending width and beyond. The partner
// is the component across the nearest boundary (the thesis's "largest weight among all boundaries
// nearby" read as the largest partner weight 1 - w_b: otherwise a vertex on one boundary but near
// another would not get w_b = 0.5 on the boundary it lies on).
//
// Home: a vertex inside a meta-component belongs to it; a vertex on a boundary belongs to the
// incident meta-component of smallest index and its partner is the next smallest (u = 0, so both
// bones drive it equally).
//
// Weight modes: by topology, u = min(1, hops / blend_hops) with hops the number of edges from the
// boundary inside the component (the same at every frame, computed once); by path distance,
// u_e = min(1, D_e / W_e) at frames e = 0 and 1 with D_e the shortest-path distance over the
// component's edges at that frame and W_e = blend_distance * sqrt(area of the component at that
// frame), and u(f) = (1 - f) u_0 + f u_1 (the distance at frame f approximated by the interpolated
// end distances, so that no path is recomputed per frame). Where a component has no area at one end
// (a null component collapsed there), that end takes the other end's u.
#pragma once

#include <vector>

#include "core/interp/settings.h"
#include "core/param/meta_mesh.h"

namespace mm {

struct BlendWeights {
  std::vector<int> home;     // per vertex: meta-component (G_st node index); -1 for an isolated vertex
  std::vector<int> partner;  // per vertex: the meta-component it blends with, or -1
  std::vector<double> u0, u1;  // per vertex: u at frames 0 and 1 (1 where partner is -1)
  double weight(size_t v, double f) const { return 0.5 + 0.5 * ((1.0 - f) * u0[v] + f * u1[v]); }
};

// `blend` kNone gives every vertex its home with no partner. `null_component` (empty, or one flag per
// meta-component) marks meta-components that are the null component on one side: such a component
// never drives a neighbour (its bone shrinks to a point, where its frames are borrowed, not seen), a
// vertex on its boundary belongs wholly to the neighbour, and its own vertices blend from the
// neighbour's bone alone on the boundary (w_b = u instead of 0.5 + 0.5 u) to their own bone.
BlendWeights blend_weights(const MetaMesh& mesh, BlendMode blend, int blend_hops, double blend_distance,
                           const std::vector<char>& null_component = {});

}  // namespace mm
