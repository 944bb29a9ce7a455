#include "render/osmesa_context.hpp"

#include <GL/osmesa.h>

#include <array>
#include <stdexcept>
#include <string>

#include "core/error.hpp"

namespace lct::render {
namespace {

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext(int width, int height) : width_(width), height_(height) {
    // Core profile, 4.5 first and 3.3 as the least the shaders need. No
    // depth/stencil/accum in the window buffer: rendering goes to FBOs.
    constexpr std::array<std::array<int, 2>, 2> kVersions{{{4, 5}, {3, 3}}};
    for (const auto& [major, minor] : kVersions) {
      const int attribs[] = {OSMESA_FORMAT,        OSMESA_RGBA,
                             OSMESA_DEPTH_BITS,    0,
                             OSMESA_STENCIL_BITS,  0,
                             OSMESA_ACCUM_BITS,    0,
                             OSMESA_PROFILE,       OSMESA_CORE_PROFILE,
                             OSMESA_CONTEXT_MAJOR_VERSION, major,
                             OSMESA_CONTEXT_MINOR_VERSION, minor,
                             0};
      context_ = OSMesaCreateContextAttribs(attribs, nullptr);
      if (context_ != nullptr) break;
    }
    if (context_ == nullptr) {
      throw std::runtime_error(
          "OSMesa: OSMesaCreateContextAttribs failed for a core profile context of version 4.5 "
          "and 3.3 (is libosmesa6 installed and built with llvmpipe?)");
    }
    make_current();
    using GetString = const unsigned char* (*)(unsigned int);
    const auto get_string = reinterpret_cast<GetString>(get_proc_address("glGetString"));
    if (get_string == nullptr) {
      OSMesaDestroyContext(context_);
      throw std::runtime_error("OSMesa: glGetString is not available in the created context");
    }
    constexpr unsigned int kGlVersion = 0x1F02;   // GL_VERSION
    constexpr unsigned int kGlRenderer = 0x1F01;  // GL_RENDERER
    const auto* version = get_string(kGlVersion);
    const auto* renderer = get_string(kGlRenderer);
    description_ = std::string(version ? reinterpret_cast<const char*>(version) : "?") + " / " +
                   (renderer ? reinterpret_cast<const char*>(renderer) : "?");
  }

  ~OsmesaContext() override {
    if (OSMesaGetCurrentContext() == context_) OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);
    OSMesaDestroyContext(context_);
  }

  void make_current() override {
    if (OSMesaGetCurrentContext() == context_) return;
    // OSMesaMakeCurrent needs a window buffer: 1×1, never drawn to or read.
    if (!OSMesaMakeCurrent(context_, window_buffer_.data(), GL_UNSIGNED_BYTE, 1, 1)) {
      throw std::runtime_error("OSMesa: OSMesaMakeCurrent failed");
    }
  }

  bool is_current() const override { return OSMesaGetCurrentContext() == context_; }

  ProcAddress get_proc_address(const char* name) const override {
    return reinterpret_cast<ProcAddress>(OSMesaGetProcAddress(name));
  }

  int max_width() const override { return width_; }
  int max_height() const override { return height_; }
  std::string description() const override { return description_; }

 private:
  OSMesaContext context_ = nullptr;
  std::array<unsigned char, 4> window_buffer_{};
  int width_;
  int height_;
  std::string description_;
};

}  // namespace

std::unique_ptr<GlContext> create_osmesa_context(int width, int height) {
  if (width < 1 || height < 1 || width > kMaxFramebufferSize || height > kMaxFramebufferSize) {
    throw InputError("render: OSMesa context size " + std::to_string(width) + "x" +
                     std::to_string(height) + " is invalid: expected width and height in [1, " +
                     std::to_string(kMaxFramebufferSize) + "] pixels");
  }
  return std::make_unique<OsmesaContext>(width, height);
}

}  // namespace lct::render
