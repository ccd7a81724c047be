#include "gui/gl.h"

#include <glm/gtc/type_ptr.hpp>
#include <set>

#include "core/base/error.h"

namespace mm::gui {
const std::vector<std::pair<std::string_view, std::string_view>>& embedded_shaders();
}

namespace mm::gui::gl {

void delete_buffer(GLuint id) {
  glDeleteBuffers(1, &id);
}
void delete_vertex_array(GLuint id) {
  glDeleteVertexArrays(1, &id);
}
void delete_texture(GLuint id) {
  glDeleteTextures(1, &id);
}
void delete_framebuffer(GLuint id) {
  glDeleteFramebuffers(1, &id);
}
void delete_renderbuffer(GLuint id) {
  glDeleteRenderbuffers(1, &id);
}
void delete_program(GLuint id) {
  glDeleteProgram(id);
}

Buffer make_buffer() {
  GLuint id = 0;
  glGenBuffers(1, &id);
  return Buffer(id);
}
VertexArray make_vertex_array() {
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  return VertexArray(id);
}
Texture make_texture() {
  GLuint id = 0;
  glGenTextures(1, &id);
  return Texture(id);
}
Framebuffer make_framebuffer() {
  GLuint id = 0;
  glGenFramebuffers(1, &id);
  return Framebuffer(id);
}
Renderbuffer make_renderbuffer() {
  GLuint id = 0;
  glGenRenderbuffers(1, &id);
  return Renderbuffer(id);
}

void BufferTexture::upload(const void* data, size_t bytes) {
  if (!buffer_) buffer_ = make_buffer();
  if (!texture_) texture_ = make_texture();
  glBindBuffer(GL_TEXTURE_BUFFER, buffer_.get());
  // An empty buffer texture is invalid; keep at least one element.
  static const char zeros[16] = {};
  glBufferData(GL_TEXTURE_BUFFER, static_cast<GLsizeiptr>(bytes ? bytes : sizeof(zeros)), bytes ? data : zeros,
               GL_DYNAMIC_DRAW);
  glBindTexture(GL_TEXTURE_BUFFER, texture_.get());
  glTexBuffer(GL_TEXTURE_BUFFER, format_, buffer_.get());
  glBindTexture(GL_TEXTURE_BUFFER, 0);
  glBindBuffer(GL_TEXTURE_BUFFER, 0);
}

void BufferTexture::bind(int unit) const {
  glActiveTexture(GL_TEXTURE0 + unit);
  glBindTexture(GL_TEXTURE_BUFFER, texture_.get());
  glActiveTexture(GL_TEXTURE0);
}

std::string_view shader_source(std::string_view file_name) {
  for (const auto& [name, source] : embedded_shaders())
    if (name == file_name) return source;
  throw Error(cat("no embedded shader called ", file_name, " (shaders/ is embedded at build time; rebuild)"));
}

namespace {

GLuint compile(const std::string& program, GLenum stage, std::string_view file) {
  const std::string_view source = shader_source(file);
  GLuint shader = glCreateShader(stage);
  const char* text = source.data();
  const GLint length = static_cast<GLint>(source.size());
  glShaderSource(shader, 1, &text, &length);
  glCompileShader(shader);
  GLint ok = 0;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    GLint log_length = 0;
    glGetShaderiv(shader, GL_INFO_LOG_LENGTH, &log_length);
    std::string log(static_cast<size_t>(std::max(log_length, 1)), '\0');
    glGetShaderInfoLog(shader, log_length, nullptr, log.data());
    glDeleteShader(shader);
    throw Error(cat("shader ", file, " of program `", program, "` does not compile:\n", log));
  }
  return shader;
}

}  // namespace

Program::Program(std::string name, std::string_view vertex, std::string_view geometry, std::string_view fragment,
                 const ProgramInterface& interface)
    : name_(std::move(name)) {
  GLuint id = glCreateProgram();
  program_ = Handle<delete_program>(id);
  std::vector<GLuint> shaders;
  try {
    shaders.push_back(compile(name_, GL_VERTEX_SHADER, vertex));
    if (!geometry.empty()) shaders.push_back(compile(name_, GL_GEOMETRY_SHADER, geometry));
    shaders.push_back(compile(name_, GL_FRAGMENT_SHADER, fragment));
  } catch (...) {
    for (GLuint s : shaders) glDeleteShader(s);
    throw;
  }
  for (GLuint s : shaders) glAttachShader(id, s);
  for (const auto& [attribute, location] : interface.attributes) glBindAttribLocation(id, location, attribute.c_str());
  glBindFragDataLocation(id, 0, "o_colour");
  glLinkProgram(id);
  for (GLuint s : shaders) {
    glDetachShader(id, s);
    glDeleteShader(s);
  }
  GLint ok = 0;
  glGetProgramiv(id, GL_LINK_STATUS, &ok);
  if (!ok) {
    GLint log_length = 0;
    glGetProgramiv(id, GL_INFO_LOG_LENGTH, &log_length);
    std::string log(static_cast<size_t>(std::max(log_length, 1)), '\0');
    glGetProgramInfoLog(id, log_length, nullptr, log.data());
    throw Error(cat("program `", name_, "` does not link:\n", log));
  }

  // The active interface must be exactly the declared one.
  auto active_names = [&](GLenum which, GLenum max_length_query) {
    GLint count = 0, max_length = 0;
    glGetProgramiv(id, which, &count);
    glGetProgramiv(id, max_length_query, &max_length);
    std::set<std::string> names;
    std::string buffer(static_cast<size_t>(std::max(max_length, 1)), '\0');
    for (GLint i = 0; i < count; ++i) {
      GLsizei length = 0;
      GLint size = 0;
      GLenum type = 0;
      if (which == GL_ACTIVE_UNIFORMS)
        glGetActiveUniform(id, static_cast<GLuint>(i), max_length, &length, &size, &type, buffer.data());
      else
        glGetActiveAttrib(id, static_cast<GLuint>(i), max_length, &length, &size, &type, buffer.data());
      std::string n(buffer.data(), static_cast<size_t>(length));
      if (n.rfind("gl_", 0) != 0) names.insert(n);
    }
    return names;
  };
  std::set<std::string> declared_uniforms(interface.uniforms.begin(), interface.uniforms.end());
  std::set<std::string> declared_attributes;
  for (const auto& a : interface.attributes) declared_attributes.insert(a.first);
  auto mismatch = [&](const char* kind, const std::set<std::string>& declared, const std::set<std::string>& active) {
    if (declared == active) return;
    std::string missing, extra;
    for (const auto& d : declared)
      if (!active.count(d)) missing += " " + d;
    for (const auto& a : active)
      if (!declared.count(a)) extra += " " + a;
    throw Error(cat("program `", name_, "`: its ", kind, " differ from the declared interface;",
                    missing.empty() ? "" : " declared but not active:", missing,
                    extra.empty() ? "" : "; active but not declared:", extra));
  };
  mismatch("uniforms", declared_uniforms, active_names(GL_ACTIVE_UNIFORMS, GL_ACTIVE_UNIFORM_MAX_LENGTH));
  mismatch("attributes", declared_attributes, active_names(GL_ACTIVE_ATTRIBUTES, GL_ACTIVE_ATTRIBUTE_MAX_LENGTH));
  for (const auto& [attribute, location] : interface.attributes) {
    const GLint actual = glGetAttribLocation(id, attribute.c_str());
    if (actual != static_cast<GLint>(location))
      throw Error(
          cat("program `", name_, "`: attribute ", attribute, " is at location ", actual, ", declared ", location));
  }
  for (const auto& u : interface.uniforms) uniforms_[u] = glGetUniformLocation(id, u.c_str());
}

GLint Program::location(const char* uniform) const {
  auto it = uniforms_.find(std::string_view(uniform));
  if (it == uniforms_.end()) throw InternalError(cat("program `", name_, "` declares no uniform ", uniform));
  return it->second;
}

void Program::set(const char* uniform, int value) const {
  glUniform1i(location(uniform), value);
}
void Program::set(const char* uniform, float value) const {
  glUniform1f(location(uniform), value);
}
void Program::set(const char* uniform, const glm::vec2& value) const {
  glUniform2fv(location(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::vec3& value) const {
  glUniform3fv(location(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::vec4& value) const {
  glUniform4fv(location(uniform), 1, glm::value_ptr(value));
}
void Program::set(const char* uniform, const glm::mat4& value) const {
  glUniformMatrix4fv(location(uniform), 1, GL_FALSE, glm::value_ptr(value));
}

void check_errors(const char* what) {
  GLenum error = glGetError();
  if (error == GL_NO_ERROR) return;
  std::string codes;
  for (int i = 0; error != GL_NO_ERROR && i < 16; ++i, error = glGetError()) codes += cat(" 0x", std::hex, error);
  throw Error(cat("OpenGL error while ", what, ":", codes));
}

}  // namespace mm::gui::gl
