// Input limits (docs/limits.md): beyond these sizes Metamorph refuses the input with a message
// instead of exhausting memory or time. Each limit is checked before the memory it guards is
// allocated (a header that claims 20 M faces is refused before anything is read).
#pragma once

#include <cstdint>

namespace mm::limits {

// Bytes of a mesh file. A 1 GiB OBJ is ~30 M triangles; nothing larger is interactive.
inline constexpr std::uintmax_t kMaxMeshFileBytes = 1ull << 30;
// Vertices in a mesh file (used or not) and triangles after triangulation. The loader keeps about
// 0.5 KiB per triangle while it validates, so 10 M triangles need ~5 GiB; the morph stages are
// interactive only far below that. Decimate larger meshes first.
inline constexpr std::int64_t kMaxVertices = 10'000'000;
inline constexpr std::int64_t kMaxTriangles = 10'000'000;
// Corners of one polygon. tinyobjloader stores a face's corner count in one byte, so a longer OBJ
// face would silently wrap around (a 300-gon read as a 44-gon followed by garbage); the same limit
// holds for every format. Ear clipping is quadratic in the corners, so this is cheap too.
inline constexpr std::int64_t kMaxPolygonCorners = 255;
// Components of one mesh (OBJ groups at load time, parts of a split). Each edit recomputes the
// boundaries of every component, which costs components x triangles.
inline constexpr std::int64_t kMaxComponents = 1'000;

}  // namespace mm::limits
