// OpenGL 3.3 core helpers: RAII handles and shader programs that check their declared interface
// (STYLE.md §14). Every function here needs the window's context current on the calling thread.
#pragma once

#include <epoxy/gl.h>

#include <glm/glm.hpp>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mm::gui::gl {

// A move-only owner of one OpenGL object name; `Deleter` frees it.
template <void (*Deleter)(GLuint)>
class Handle {
 public:
  Handle() = default;
  explicit Handle(GLuint id) : id_(id) {}
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_) Deleter(id_);
    id_ = 0;
  }
  GLuint get() const { return id_; }
  explicit operator bool() const { return id_ != 0; }

 private:
  GLuint id_ = 0;
};

void delete_buffer(GLuint id);
void delete_vertex_array(GLuint id);
void delete_texture(GLuint id);
void delete_framebuffer(GLuint id);
void delete_renderbuffer(GLuint id);
void delete_program(GLuint id);

using Buffer = Handle<delete_buffer>;
using VertexArray = Handle<delete_vertex_array>;
using Texture = Handle<delete_texture>;
using Framebuffer = Handle<delete_framebuffer>;
using Renderbuffer = Handle<delete_renderbuffer>;

Buffer make_buffer();
VertexArray make_vertex_array();
Texture make_texture();
Framebuffer make_framebuffer();
Renderbuffer make_renderbuffer();

// A buffer texture (GL_TEXTURE_BUFFER) over its own buffer: per-face or per-component tables that
// shaders read with texelFetch.
class BufferTexture {
 public:
  // `format`: GL_R32I, GL_RGBA32F, ...
  explicit BufferTexture(GLenum format = GL_R32I) : format_(format) {}
  void upload(const void* data, size_t bytes);
  void bind(int unit) const;
  bool empty() const { return !texture_; }

 private:
  GLenum format_;
  Buffer buffer_;
  Texture texture_;
};

// The interface a program declares: vertex attributes with their locations, and the uniforms it
// uses. Linking checks that the active attributes and uniforms are exactly these, so that a renamed
// or misspelt uniform fails at start-up instead of silently drawing nothing.
struct ProgramInterface {
  std::vector<std::pair<std::string, GLuint>> attributes;
  std::vector<std::string> uniforms;
};

class Program {
 public:
  Program() = default;
  // Compiles and links the embedded shaders named (e.g. "mesh.vert.glsl"); empty `geometry` for
  // none. Throws mm::Error with the compiler's log, or naming the interface mismatch.
  Program(std::string name, std::string_view vertex, std::string_view geometry, std::string_view fragment,
          const ProgramInterface& interface);
  Program(Program&&) noexcept = default;
  Program& operator=(Program&&) noexcept = default;

  void use() const { glUseProgram(program_.get()); }
  const std::string& name() const { return name_; }
  // Setters for declared uniforms (the program must be in use). An undeclared name is a bug.
  void set(const char* uniform, int value) const;
  void set(const char* uniform, float value) const;
  void set(const char* uniform, const glm::vec2& value) const;
  void set(const char* uniform, const glm::vec3& value) const;
  void set(const char* uniform, const glm::vec4& value) const;
  void set(const char* uniform, const glm::mat4& value) const;

 private:
  GLint location(const char* uniform) const;
  std::string name_;
  Handle<delete_program> program_;
  std::map<std::string, GLint, std::less<>> uniforms_;
};

// The embedded source of a shader file of shaders/ (e.g. "mesh.vert.glsl"); throws mm::Error if
// there is none.
std::string_view shader_source(std::string_view file_name);

// Throws mm::Error naming `what` if OpenGL reports an error (drains the error queue).
void check_errors(const char* what);

}  // namespace mm::gui::gl
