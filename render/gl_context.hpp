#pragma once
/// An off-screen OpenGL context behind a three-method interface, after
/// bop_renderer (init, makeCurrent, deinit): the constructor of a backend
/// creates the context, make_current() binds it to the calling thread and the
/// destructor tears it down. Rendering always goes into framebuffer objects;
/// a backend's own window buffer is never read. OSMesa is the backend today
/// (render/osmesa_context.hpp); an EGL surfaceless one can be added behind
/// the same interface (OSMesa is gone from Mesa 25.1 on).
///
/// One context per thread: a context may only be current on one thread at a
/// time, and every object using it (render::Renderer) inherits that rule.
#include <string>

namespace lct::render {

class GlContext {
 public:
  /// A GL entry point as the platform returns it; cast to its PFNGL...PROC.
  using ProcAddress = void (*)();

  GlContext() = default;
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;
  /// Tears the context down (the "deinit" of the interface).
  virtual ~GlContext() = default;

  /// Binds the context to the calling thread. Throws std::runtime_error when
  /// the platform refuses.
  virtual void make_current() = 0;
  /// True when this context is the calling thread's current one.
  virtual bool is_current() const = 0;
  /// The address of a GL function of this context, nullptr when unknown.
  virtual ProcAddress get_proc_address(const char* name) const = 0;

  /// Largest framebuffer object this context was created for, pixels.
  virtual int max_width() const = 0;
  virtual int max_height() const = 0;
  /// GL_VERSION and GL_RENDERER of the created context, e.g.
  /// "4.5 (Core Profile) Mesa 22.3.6 / llvmpipe (LLVM 15.0.6, 256 bits)".
  virtual std::string description() const = 0;
};

}  // namespace lct::render
