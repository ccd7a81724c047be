// The morph as a glTF 2.0 binary (.glb) that Blender and three.js play (issue 10, "Export"), and
// reading one back (the tests' round trip and `metamorph-cli morph --format glb`'s check).
//
// Layout of the file (one scene, one node, one mesh):
//   - one vertex set for the whole meta-mesh: POSITION (float, frame 0), shared by every primitive;
//   - one primitive per meta-component (indices into that vertex set, one material with the
//     component's colour), so that the parts stay apart as material slots / child meshes;
//   - morph target k (k = 0 .. frames-2) is frame k+1 as a displacement from frame 0, shared by
//     every primitive; mesh.extras.targetNames names them ("frame_0001", ...), which is where
//     three.js and Blender read shape-key names from;
//   - one animation "morph" with a LINEAR weights channel on the node: at key time t_0 every weight
//     is 0, at t_k (k >= 1) weight k-1 is 1 and the others 0, so that between two keys the shape is
//     the linear blend of the two frames, and at each key exactly that frame (up to float rounding).
// Units are those of the meshes; times are seconds.
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "core/mesh/mesh.h"
#include "core/project/project.h"

namespace mm {

// Sampled frames of a morph on a fixed connectivity (the meta-mesh's).
struct MorphAnimation {
  std::vector<std::array<int, 3>> triangles;  // vertex indices, counter-clockwise seen from outside
  std::vector<int> face_group;                // per triangle: index into group_names
  std::vector<std::string> group_names;       // the meta-components ("left|left", ...)
  std::vector<Colour> group_colours;          // per group (linear RGB); empty: a neutral grey
  std::vector<std::vector<Eigen::Vector3d>> frames;  // positions per frame, by vertex index
  std::vector<double> times;                          // per frame, seconds, strictly increasing
  std::string name = "morph";
  size_t n_vertices() const { return frames.empty() ? 0 : frames.front().size(); }
};

// The .glb bytes. Throws mm::Error for an animation that cannot be written (fewer than 2 frames,
// frames of different sizes, a triangle naming a missing vertex, times not increasing).
std::string glb_bytes(const MorphAnimation& animation);
// Writes the .glb atomically (a failed write leaves no file, or the old one).
void write_glb(const std::filesystem::path& path, const MorphAnimation& animation);

// What a .glb holds, as read back: the structure and the frames reconstructed at each key time of
// the weights animation (base + sum of weight x displacement), as the viewers compute them.
struct GlbContents {
  int accessors = 0, buffer_views = 0, buffers = 0, meshes = 0, primitives = 0, materials = 0, animations = 0;
  int morph_targets = 0;  // per primitive (the same for every primitive, else the read fails)
  std::vector<std::string> target_names;
  MorphAnimation animation;  // triangles, face_group, group_names, frames at the key times, times
};
// Reads a .glb written by write_glb (or of the same layout) and validates it structurally: every
// accessor inside its buffer view and every view inside its buffer, component types and counts as
// their use requires, POSITION min/max present, indices in range, every primitive with the same
// morph targets, animation keys and weights of matching counts. Throws mm::Error naming the problem.
GlbContents read_glb(const std::filesystem::path& path);
GlbContents read_glb_bytes(const std::string& bytes, const std::string& what = "glb");

}  // namespace mm
