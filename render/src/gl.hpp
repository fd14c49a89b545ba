#pragma once
// RAII over the few GL/OSMesa objects the renderer uses. Internal to render/: the only
// place GL headers are included. Every object must die while its context is current, so
// the context is the first member of its owner (destroyed last).

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
// osmesa.h pulls in GL/gl.h; glext.h adds the 3.3 core entry points libOSMesa exports.
#include <GL/glext.h>

#include <string>
#include <utility>

#include "skyrelay/render/renderer.hpp"

namespace skyrelay::render::gl {

/// Move-only owner of one GLuint name with a deleter.
template <void (*Delete)(GLuint)>
class Name {
 public:
  Name() = default;
  explicit Name(GLuint id) : id_(id) {}
  ~Name() { reset(); }
  Name(Name&& o) noexcept : id_(std::exchange(o.id_, 0)) {}
  Name& operator=(Name&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = std::exchange(o.id_, 0);
    }
    return *this;
  }
  Name(const Name&) = delete;
  Name& operator=(const Name&) = delete;
  GLuint get() const { return id_; }
  void reset() {
    if (id_ != 0) Delete(id_);
    id_ = 0;
  }

 private:
  GLuint id_ = 0;
};

inline void delete_buffer(GLuint id) {
  glDeleteBuffers(1, &id);
}
inline void delete_vertex_array(GLuint id) {
  glDeleteVertexArrays(1, &id);
}
inline void delete_texture(GLuint id) {
  glDeleteTextures(1, &id);
}
inline void delete_framebuffer(GLuint id) {
  glDeleteFramebuffers(1, &id);
}
inline void delete_renderbuffer(GLuint id) {
  glDeleteRenderbuffers(1, &id);
}
inline void delete_program(GLuint id) {
  glDeleteProgram(id);
}
inline void delete_shader(GLuint id) {
  glDeleteShader(id);
}

using Buffer = Name<delete_buffer>;
using VertexArray = Name<delete_vertex_array>;
using Texture = Name<delete_texture>;
using Framebuffer = Name<delete_framebuffer>;
using Renderbuffer = Name<delete_renderbuffer>;
using Program = Name<delete_program>;
using Shader = Name<delete_shader>;

inline Buffer make_buffer() {
  GLuint id = 0;
  glGenBuffers(1, &id);
  return Buffer(id);
}
inline VertexArray make_vertex_array() {
  GLuint id = 0;
  glGenVertexArrays(1, &id);
  return VertexArray(id);
}
inline Texture make_texture() {
  GLuint id = 0;
  glGenTextures(1, &id);
  return Texture(id);
}
inline Framebuffer make_framebuffer() {
  GLuint id = 0;
  glGenFramebuffers(1, &id);
  return Framebuffer(id);
}
inline Renderbuffer make_renderbuffer() {
  GLuint id = 0;
  glGenRenderbuffers(1, &id);
  return Renderbuffer(id);
}

/// The OSMesa context: a 3.3 core profile on llvmpipe.
class Context {
 public:
  Context() = default;
  explicit Context(OSMesaContext c) : ctx_(c) {}
  ~Context() {
    if (ctx_ != nullptr) OSMesaDestroyContext(ctx_);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;
  OSMesaContext get() const { return ctx_; }
  void reset(OSMesaContext c) {
    if (ctx_ != nullptr) OSMesaDestroyContext(ctx_);
    ctx_ = c;
  }

 private:
  OSMesaContext ctx_ = nullptr;
};

/// Compiles and links; throws RenderError with the info log.
Program make_program(const char* name, const char* vertex_src, const char* geometry_src,
                     const char* fragment_src);

}  // namespace skyrelay::render::gl
