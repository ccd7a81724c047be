// The hand-over from local correspondence (4.2.1-4.2.3) to automatic patch partitioning (4.2.4).
#pragma once

#include "core/local/correspondence.h"
#include "core/patches/layout.h"

namespace mm::local {

// The LayoutInput of one non-null component pair: its faces on each side (its components and the
// null components merged back into it) and all its feature pairs (user, implied and assumed), each
// a feature on the parent meshes of `doc`. Satisfies what build_compatible_layouts requires: every
// boundary loop of each side is a loop feature; every loop carries at least one vertex pair (two
// where the rules of 4.2.3 could place them); no vertex is paired twice; the vertex pairs on a
// boundary shared with a neighbouring pair are the same in both pairs.
//
// Throws mm::Error naming the pair when the pair cannot be partitioned yet:
//  - a boundary is still unpaired (a PotentialFeature with blocks_layout), or
//  - the pair holds a mixed pair (Fig 4.22), whose slit (docs/local.md) is made by the meta-mesh
//    stage, not here.
// The returned input points into `doc`'s meshes: keep `doc` alive while it is used.
// The project's layout links (Project::layout_links) of the pair become LayoutInput::links, optional
// (a link made stale by a later change is skipped and reported, never blocking the pipeline).
LayoutInput to_layout_input(const Document& doc, const PairFeatures& pair);

// Throws mm::Error ("layout link N: ...") unless `link`, added after the project's links, can be
// honoured by the layout of its component pair with the layouts staying compatible (thesis 4.2.4,
// the user's layout adjustments): the vertices exist, the pair exists, `from` and `to` are feature
// vertices of the pair, and the link can be traced through its via vertices on both sides between
// the same neighbouring sides. For AddLayoutLinkCommand.
void check_layout_link(const Document& doc, const LayoutLinkSpec& link);

}  // namespace mm::local
