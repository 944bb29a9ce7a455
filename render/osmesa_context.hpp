#pragma once
/// The OSMesa backend of GlContext (Debian's libosmesa6, software llvmpipe).
#include <memory>

#include "render/gl_context.hpp"

namespace lct::render {

/// Largest framebuffer side a context accepts, pixels.
inline constexpr int kMaxFramebufferSize = 4096;

/// Creates an OSMesa context with an explicitly requested core profile (4.5,
/// falling back to 3.3; Mesa 22 llvmpipe gives 4.5 core) for framebuffer
/// objects of up to width × height pixels. Throws lct::InputError when a size
/// is outside [1, 4096], std::runtime_error when OSMesa cannot create a core
/// context of at least 3.3. The context is current on the calling thread when
/// this returns.
std::unique_ptr<GlContext> create_osmesa_context(int width, int height);

}  // namespace lct::render
