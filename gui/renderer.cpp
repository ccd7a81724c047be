#include "gui/renderer.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>

#include <Eigen/Geometry>

#include "core/base/error.h"

namespace mm::gui {

void PointBuffer::upload(const std::vector<glm::vec3>& points) {
  if (!vao_) {
    vao_ = gl::make_vertex_array();
    vbo_ = gl::make_buffer();
    glBindVertexArray(vao_.get());
    glBindBuffer(GL_ARRAY_BUFFER, vbo_.get());
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glBindVertexArray(0);
  }
  glBindBuffer(GL_ARRAY_BUFFER, vbo_.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(points.size() * sizeof(glm::vec3)),
               points.empty() ? nullptr : points.data(), GL_DYNAMIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  count_ = static_cast<int>(points.size());
}

void PointBuffer::draw(GLenum mode) const {
  if (count_ == 0) return;
  glBindVertexArray(vao_.get());
  glDrawArrays(mode, 0, count_);
  glBindVertexArray(0);
}

std::vector<glm::vec3> corner_normals(std::span<const Eigen::Vector3d> positions, const std::vector<std::array<int, 3>>& faces,
                                      double crease_degrees) {
  const size_t n_faces = faces.size();
  // Per face: twice the area times the unit normal, and the unit normal.
  std::vector<Eigen::Vector3d> weighted(n_faces), unit(n_faces);
  for (size_t f = 0; f < n_faces; ++f) {
    const auto& t = faces[f];
    weighted[f] = (positions[t[1]] - positions[t[0]]).cross(positions[t[2]] - positions[t[0]]);
    const double length = weighted[f].norm();
    unit[f] = length > 0 ? Eigen::Vector3d(weighted[f] / length) : Eigen::Vector3d::Zero();
  }
  // The faces around each vertex (counting sort of the corners).
  std::vector<int> start(positions.size() + 1, 0);
  for (const auto& t : faces)
    for (int v : t) ++start[v + 1];
  for (size_t v = 0; v < positions.size(); ++v) start[v + 1] += start[v];
  std::vector<int> around(3 * n_faces);
  {
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (size_t f = 0; f < n_faces; ++f)
      for (int v : faces[f]) around[fill[v]++] = static_cast<int>(f);
  }
  const double min_cos = std::cos(crease_degrees * M_PI / 180.0);
  std::vector<glm::vec3> out;
  out.reserve(3 * n_faces);
  for (size_t f = 0; f < n_faces; ++f)
    for (int v : faces[f]) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), all = Eigen::Vector3d::Zero();
      for (int i = start[v]; i < start[v + 1]; ++i) {
        const int g = around[i];
        all += weighted[g];
        if (unit[g].dot(unit[f]) >= min_cos) sum += weighted[g];
      }
      // A face without a direction (zero area) takes the plain smooth normal; a vertex of zero-area
      // faces only (nothing of it is drawn) some unit normal.
      const Eigen::Vector3d n = sum.squaredNorm() > 0 ? sum.normalized()
                                : all.squaredNorm() > 0 ? all.normalized()
                                                        : Eigen::Vector3d::UnitZ();
      out.emplace_back(n.x(), n.y(), n.z());
    }
  return out;
}

void MeshGpu::upload_geometry(const TriMesh& mesh) {
  std::vector<Eigen::Vector3d> points(mesh.n_vertices());
  for (auto v : mesh.vertices()) points[v.idx()] = to_eigen(mesh.point(v));
  upload_corners(corners(mesh, points), GL_STATIC_DRAW);
}

MeshGpu::Corners MeshGpu::corners(const TriMesh& mesh, std::span<const Eigen::Vector3d> positions) {
  MM_ASSERT(positions.size() == mesh.n_vertices());
  const std::vector<std::array<int, 3>> faces = triangle_indices(mesh);
  Corners out;
  out.normals = corner_normals(positions, faces, kCreaseDegrees);
  out.positions.reserve(faces.size() * 3);
  for (const auto& t : faces)
    for (int v : t) out.positions.emplace_back(positions[v].x(), positions[v].y(), positions[v].z());
  return out;
}

void MeshGpu::upload_corners(const Corners& corners, GLenum usage) {
  MM_ASSERT(corners.positions.size() == corners.normals.size() && corners.positions.size() % 3 == 0);
  if (!vao_) {
    vao_ = gl::make_vertex_array();
    positions_ = gl::make_buffer();
    normals_ = gl::make_buffer();
    glBindVertexArray(vao_.get());
    glBindBuffer(GL_ARRAY_BUFFER, positions_.get());
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, normals_.get());
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glBindVertexArray(0);
  }
  glBindBuffer(GL_ARRAY_BUFFER, positions_.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(corners.positions.size() * sizeof(glm::vec3)),
               corners.positions.data(), usage);
  glBindBuffer(GL_ARRAY_BUFFER, normals_.get());
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(corners.normals.size() * sizeof(glm::vec3)),
               corners.normals.data(), usage);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  faces_ = static_cast<int>(corners.positions.size() / 3);
  ++geometry_version_;
}

void MeshGpu::upload_face_slots(const std::vector<int>& slot_of_face) {
  face_slots_.upload(slot_of_face.data(), slot_of_face.size() * sizeof(int));
}

void MeshGpu::upload_styles(const std::vector<glm::vec4>& styles) {
  styles_.upload(styles.data(), styles.size() * sizeof(glm::vec4));
}

void MeshGpu::bind_tables(int face_unit, int style_unit) const {
  face_slots_.bind(face_unit);
  styles_.bind(style_unit);
}

void MeshGpu::draw() const {
  if (faces_ == 0) return;
  glBindVertexArray(vao_.get());
  glDrawArrays(GL_TRIANGLES, 0, faces_ * 3);
  glBindVertexArray(0);
}

// Every program with its declared interface (STYLE.md §14).
struct Renderer::Programs {
  gl::Program mesh{
      "mesh",
      "mesh.vert.glsl",
      "",
      "mesh.frag.glsl",
      {{{"a_position", 0}, {"a_normal", 1}},
       {"u_view", "u_projection", "u_face_slot", "u_slot_style", "u_flat", "u_wireframe", "u_pixel_scale"}}};
  gl::Program ids{"ids", "mesh.vert.glsl", "", "id.frag.glsl", {{{"a_position", 0}}, {"u_view", "u_projection"}}};
  gl::Program lines{
      "lines",
      "lines.vert.glsl",
      "lines.geom.glsl",
      "lines.frag.glsl",
      {{{"a_position", 0}}, {"u_view", "u_projection", "u_viewport_size", "u_width", "u_depth_bias", "u_colour"}}};
  gl::Program dots{
      "dots",
      "lines.vert.glsl",
      "points.geom.glsl",
      "points.frag.glsl",
      {{{"a_position", 0}}, {"u_view", "u_projection", "u_viewport_size", "u_size", "u_depth_bias", "u_colour"}}};
  gl::Program background{"background", "background.vert.glsl", "", "background.frag.glsl", {{}, {"u_top", "u_bottom"}}};
};

Renderer::Renderer() : programs_(std::make_unique<Programs>()) {
  empty_vao_ = gl::make_vertex_array();
  gl::check_errors("creating the renderer");
}

Renderer::~Renderer() = default;

void Renderer::begin_frame(Size framebuffer, const glm::vec3& clear_colour) {
  framebuffer.width = std::max(framebuffer.width, 1);
  framebuffer.height = std::max(framebuffer.height, 1);
  if (!frame_fbo_ || framebuffer.width != frame_size_.width || framebuffer.height != frame_size_.height) {
    frame_fbo_ = gl::make_framebuffer();
    frame_colour_ = gl::make_texture();
    frame_depth_ = gl::make_renderbuffer();
    glBindTexture(GL_TEXTURE_2D, frame_colour_.get());
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, framebuffer.width, framebuffer.height, 0, GL_RGBA, GL_UNSIGNED_BYTE,
                 nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindRenderbuffer(GL_RENDERBUFFER, frame_depth_.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, framebuffer.width, framebuffer.height);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo_.get());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, frame_colour_.get(), 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, frame_depth_.get());
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("cannot create the offscreen frame buffer (incomplete framebuffer)");
    frame_size_ = framebuffer;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, frame_fbo_.get());
  glViewport(0, 0, frame_size_.width, frame_size_.height);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(clear_colour.r, clear_colour.g, clear_colour.b, 1);
  glClearDepth(1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

void Renderer::draw_viewport(const PixelRect& rect, const ArcballCamera& camera, const MeshGpu* mesh,
                             const SurfaceStyle& style, float pixel_scale, const std::vector<Overlay>& overlays) {
  if (rect.empty()) return;
  const int gl_y = frame_size_.height - rect.y - rect.height;  // OpenGL's origin is the bottom left
  glViewport(rect.x, gl_y, rect.width, rect.height);
  glEnable(GL_SCISSOR_TEST);
  glScissor(rect.x, gl_y, rect.width, rect.height);
  glClear(GL_DEPTH_BUFFER_BIT);
  glDisable(GL_BLEND);
  glDisable(GL_CULL_FACE);

  glDisable(GL_DEPTH_TEST);
  glBindVertexArray(empty_vao_.get());
  programs_->background.use();
  programs_->background.set("u_top", glm::vec3(0.30f, 0.33f, 0.38f));
  programs_->background.set("u_bottom", glm::vec3(0.12f, 0.13f, 0.15f));
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);

  const glm::mat4 view(camera.view());
  const glm::mat4 projection(camera.projection(double(rect.width) / rect.height));
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  if (mesh && mesh->faces() > 0) {
    const auto& p = programs_->mesh;
    p.use();
    p.set("u_view", view);
    p.set("u_projection", projection);
    mesh->bind_tables(0, 1);
    p.set("u_face_slot", 0);
    p.set("u_slot_style", 1);
    p.set("u_flat", style.flat ? 1 : 0);
    p.set("u_wireframe", style.wireframe ? 1 : 0);
    p.set("u_pixel_scale", pixel_scale);
    mesh->draw();
  }
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  const glm::vec2 size(rect.width, rect.height);
  for (const auto& o : overlays) {
    if (!o.points || o.points->count() == 0) continue;
    const auto& p = o.dots ? programs_->dots : programs_->lines;
    p.use();
    p.set("u_view", view);
    p.set("u_projection", projection);
    p.set("u_viewport_size", size);
    p.set(o.dots ? "u_size" : "u_width", o.width);
    p.set("u_depth_bias", o.depth_bias);
    p.set("u_colour", o.colour);
    o.points->draw(o.dots ? GL_POINTS : GL_LINES);
  }
  glUseProgram(0);
  glDisable(GL_BLEND);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, frame_size_.width, frame_size_.height);
}

void Renderer::present_frame() {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, frame_fbo_.get());
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, frame_size_.width, frame_size_.height, 0, 0, frame_size_.width, frame_size_.height,
                    GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

Image Renderer::read_frame() const {
  Image image;
  if (!frame_fbo_) return image;
  image.width = frame_size_.width;
  image.height = frame_size_.height;
  image.rgba.resize(static_cast<size_t>(image.width) * image.height * 4);
  GLint previous = 0;
  glGetIntegerv(GL_READ_FRAMEBUFFER_BINDING, &previous);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, frame_fbo_.get());
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, image.width, image.height, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba.data());
  glBindFramebuffer(GL_READ_FRAMEBUFFER, static_cast<GLuint>(previous));
  // OpenGL rows run bottom to top.
  const size_t row = static_cast<size_t>(image.width) * 4;
  std::vector<std::uint8_t> swap(row);
  for (int y = 0; y < image.height / 2; ++y) {
    auto* a = image.rgba.data() + y * row;
    auto* b = image.rgba.data() + (image.height - 1 - y) * row;
    std::memcpy(swap.data(), a, row);
    std::memcpy(a, b, row);
    std::memcpy(b, swap.data(), row);
  }
  return image;
}

void Renderer::render_ids(Size size, const ArcballCamera& camera, const MeshGpu& mesh,
                          std::vector<std::uint32_t>& ids) {
  size.width = std::max(size.width, 1);
  size.height = std::max(size.height, 1);
  GLint previous = 0;
  glGetIntegerv(GL_FRAMEBUFFER_BINDING, &previous);
  GLint previous_viewport[4];
  glGetIntegerv(GL_VIEWPORT, previous_viewport);
  if (!id_fbo_ || size.width != id_size_.width || size.height != id_size_.height) {
    id_fbo_ = gl::make_framebuffer();
    id_colour_ = gl::make_texture();
    id_depth_ = gl::make_renderbuffer();
    glBindTexture(GL_TEXTURE_2D, id_colour_.get());
    glTexImage2D(GL_TEXTURE_2D, 0, GL_R32UI, size.width, size.height, 0, GL_RED_INTEGER, GL_UNSIGNED_INT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindTexture(GL_TEXTURE_2D, 0);
    glBindRenderbuffer(GL_RENDERBUFFER, id_depth_.get());
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, size.width, size.height);
    glBindRenderbuffer(GL_RENDERBUFFER, 0);
    glBindFramebuffer(GL_FRAMEBUFFER, id_fbo_.get());
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, id_colour_.get(), 0);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, id_depth_.get());
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw Error("cannot create the picking buffer (incomplete framebuffer)");
    id_size_ = size;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, id_fbo_.get());
  glViewport(0, 0, size.width, size.height);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  const GLuint zero[4] = {0, 0, 0, 0};
  glClearBufferuiv(GL_COLOR, 0, zero);
  glClearDepth(1);
  glClear(GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  const auto& p = programs_->ids;
  p.use();
  p.set("u_view", glm::mat4(camera.view()));
  p.set("u_projection", glm::mat4(camera.projection(double(size.width) / size.height)));
  mesh.draw();
  glUseProgram(0);
  glDisable(GL_DEPTH_TEST);
  std::vector<std::uint32_t> flipped(static_cast<size_t>(size.width) * size.height);
  glPixelStorei(GL_PACK_ALIGNMENT, 4);
  glReadPixels(0, 0, size.width, size.height, GL_RED_INTEGER, GL_UNSIGNED_INT, flipped.data());
  ids.resize(flipped.size());
  for (int y = 0; y < size.height; ++y)
    std::memcpy(ids.data() + static_cast<size_t>(y) * size.width,
                flipped.data() + static_cast<size_t>(size.height - 1 - y) * size.width,
                size.width * sizeof(std::uint32_t));
  glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(previous));
  glViewport(previous_viewport[0], previous_viewport[1], previous_viewport[2], previous_viewport[3]);
  gl::check_errors("rendering the picking buffer");
}

void FaceIdImage::update(Renderer& renderer, Size size, const ArcballCamera& camera, const MeshGpu& mesh) {
  if (valid_ && size_.width == size.width && size_.height == size.height && camera_.same_view(camera) &&
      geometry_ == mesh.geometry_version())
    return;
  renderer.render_ids(size, camera, mesh, ids_);
  size_ = size;
  camera_ = camera;
  geometry_ = mesh.geometry_version();
  valid_ = true;
}

}  // namespace mm::gui
