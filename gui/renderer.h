// The OpenGL 3.3 core renderer: meshes with per-component colours, thick lines and dots, the ID
// buffer for picking, and the frame itself, which is drawn into an offscreen framebuffer (so that
// screenshots and tests read exactly what was shown) and then copied to the window.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <glm/glm.hpp>

#include "core/mesh/mesh.h"
#include "gui/camera.h"
#include "gui/gl.h"
#include "gui/image.h"
#include "gui/platform.h"

namespace mm::gui {

// A rectangle of the framebuffer in device pixels, origin at the top left (window convention).
struct PixelRect {
  int x = 0, y = 0, width = 0, height = 0;
  bool empty() const { return width <= 0 || height <= 0; }
};

// World-space points on the GPU: pairs of segment ends (lines) or single points.
class PointBuffer {
 public:
  void upload(const std::vector<glm::vec3>& points);
  void draw(GLenum mode) const;
  int count() const { return count_; }

 private:
  gl::VertexArray vao_;
  gl::Buffer vbo_;
  int count_ = 0;
};

// A normal per triangle corner (3 per face, in face order): the area-weighted normals of the faces
// around the corner's vertex that turn by at most `crease_degrees` from the corner's own face. Smooth
// across gentle edges, sharp at creases: a meta-mesh's long thin triangles would otherwise carry the
// averaged normal of a box edge far into the flat faces beside it (the shading streaks on T-U,
// issue 16). A face of zero area takes the plain smooth normal; every normal has unit length.
std::vector<glm::vec3> corner_normals(std::span<const Eigen::Vector3d> positions, const std::vector<std::array<int, 3>>& faces,
                                      double crease_degrees);

// One mesh on the GPU: three vertices per face in face order (so gl_PrimitiveID is the face index),
// a face -> slot table and a per-slot style table (colour and flags, see mesh.frag.glsl).
class MeshGpu {
 public:
  // Flags of a slot style (alpha channel).
  static constexpr int kNull = 1, kDimmed = 2;

  // Faces that turn by more than this from each other are shaded as meeting at a crease.
  static constexpr double kCreaseDegrees = 45;

  void upload_geometry(const TriMesh& mesh);
  // The same for `mesh`'s connectivity with other vertex positions (by vertex index), in two steps so
  // that the arrays can be built off the UI thread (the frame view's frames): three corners per face
  // in face order, with crease-aware normals (corner_normals).
  struct Corners {
    std::vector<glm::vec3> positions, normals;
  };
  static Corners corners(const TriMesh& mesh, std::span<const Eigen::Vector3d> positions);
  void upload_corners(const Corners& corners, GLenum usage = GL_STREAM_DRAW);
  void upload_face_slots(const std::vector<int>& slot_of_face);
  void upload_styles(const std::vector<glm::vec4>& styles);
  int faces() const { return faces_; }
  void draw() const;
  // Bumped by upload_geometry: picking buffers depend on it.
  std::uint64_t geometry_version() const { return geometry_version_; }
  void bind_tables(int face_unit, int style_unit) const;

 private:
  gl::VertexArray vao_;
  gl::Buffer positions_, normals_;
  gl::BufferTexture face_slots_{GL_R32I}, styles_{GL_RGBA32F};
  int faces_ = 0;
  std::uint64_t geometry_version_ = 0;
};

struct SurfaceStyle {
  bool flat = false;
  bool wireframe = false;
};

// Lines or dots drawn over a mesh (boundaries, paths, picked vertices), in framebuffer pixels.
struct Overlay {
  const PointBuffer* points = nullptr;
  bool dots = false;  // false: segments (pairs of points)
  glm::vec4 colour{0, 0, 0, 1};
  float width = 2;           // line width or dot diameter, framebuffer pixels
  float depth_bias = 4e-4f;  // NDC depth towards the viewer; large values draw on top of everything
};

class Renderer {
 public:
  // Compiles and checks every program (mm::Error on failure). Needs the context current.
  Renderer();
  ~Renderer();

  // Starts a frame of the given framebuffer size: binds and clears the offscreen frame buffer.
  void begin_frame(Size framebuffer, const glm::vec3& clear_colour);
  // Draws one viewport's background and mesh with its overlays.
  void draw_viewport(const PixelRect& rect, const ArcballCamera& camera, const MeshGpu* mesh, const SurfaceStyle& style,
                     float pixel_scale, const std::vector<Overlay>& overlays);
  // Copies the frame to the window (the UI must have been drawn into it before).
  void present_frame();
  // The last frame as an image (rows top to bottom).
  Image read_frame() const;
  Size frame_size() const { return frame_size_; }

  // Renders the face ids of `mesh` as seen by `camera` in a viewport of `size` device pixels:
  // ids[y * width + x] = face index + 1, 0 for background, row 0 at the top. Restores the frame
  // buffer binding.
  void render_ids(Size size, const ArcballCamera& camera, const MeshGpu& mesh, std::vector<std::uint32_t>& ids);

 private:
  struct Programs;
  std::unique_ptr<Programs> programs_;
  gl::Framebuffer frame_fbo_;
  gl::Texture frame_colour_;
  gl::Renderbuffer frame_depth_;
  Size frame_size_;
  gl::Framebuffer id_fbo_;
  gl::Texture id_colour_;
  gl::Renderbuffer id_depth_;
  Size id_size_;
  gl::VertexArray empty_vao_;
};

// The face-id image of one viewport, for picking: rendered again only when the viewport's size, the
// camera or the mesh's geometry has changed since the last time.
class FaceIdImage {
 public:
  // Brings the image up to date for `camera` and `mesh` in a viewport of `size` device pixels.
  void update(Renderer& renderer, Size size, const ArcballCamera& camera, const MeshGpu& mesh);
  void invalidate() { valid_ = false; }
  bool valid() const { return valid_; }
  Size size() const { return size_; }
  // Face index + 1 at device pixel (x, y) (row 0 at the top); 0 for the background, outside the
  // image, or before the first update.
  std::uint32_t at(int x, int y) const {
    if (!valid_ || x < 0 || y < 0 || x >= size_.width || y >= size_.height) return 0;
    return ids_[static_cast<size_t>(y) * size_.width + x];
  }

 private:
  std::vector<std::uint32_t> ids_;
  Size size_;
  ArcballCamera camera_;
  std::uint64_t geometry_ = ~std::uint64_t{0};
  bool valid_ = false;
};

}  // namespace mm::gui
