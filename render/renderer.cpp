#include "render/renderer.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "render/gl_functions.hpp"
#include "render/mesh_topology.hpp"
#include "render/osmesa_context.hpp"
#include "render/projection.hpp"

namespace lct::render {
namespace {

constexpr const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 a_position;  // mesh frame, m
layout(location = 1) in vec3 a_normal;    // mesh frame
layout(location = 2) in vec2 a_uv;
uniform mat4 u_clip_from_mesh;
uniform mat4 u_cam_from_mesh;
out vec3 v_mesh;
out vec3 v_cam;
out vec3 v_normal_cam;
out vec2 v_uv;
void main() {
  v_mesh = a_position;
  v_cam = (u_cam_from_mesh * vec4(a_position, 1.0)).xyz;
  v_normal_cam = mat3(u_cam_from_mesh) * a_normal;
  v_uv = a_uv;
  gl_Position = u_clip_from_mesh * vec4(a_position, 1.0);
}
)";

constexpr const char* kFragmentShader = R"(#version 330 core
in vec3 v_mesh;
in vec3 v_cam;
in vec3 v_normal_cam;
in vec2 v_uv;
uniform vec3 u_albedo;         // linear RGB; with a texture, its factor
uniform uint u_id;
uniform int u_has_normals;
uniform int u_textured;
uniform sampler2D u_texture;   // sRGB texture, decoded to linear by GL
uniform vec3 u_to_light_cam;   // unit, from the surface towards the light
uniform float u_ambient;
uniform float u_intensity;
layout(location = 0) out vec4 o_color;
layout(location = 1) out uint o_id;
layout(location = 2) out float o_depth;
layout(location = 3) out float o_point_x;
layout(location = 4) out float o_point_y;
layout(location = 5) out float o_point_z;
layout(location = 6) out vec4 o_normal;
vec3 srgb_encode(vec3 c) {
  c = clamp(c, 0.0, 1.0);
  return mix(12.92 * c, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}
void main() {
  vec3 n = u_has_normals != 0 ? v_normal_cam : cross(dFdx(v_cam), dFdy(v_cam));
  float len = length(n);
  n = len > 0.0 ? n / len : vec3(0.0, 0.0, -1.0);
  if (dot(n, v_cam) > 0.0) n = -n;  // two-sided: the normal faces the camera
  vec3 albedo = u_textured != 0 ? u_albedo * texture(u_texture, v_uv).rgb : u_albedo;
  float diffuse = max(dot(n, u_to_light_cam), 0.0);
  o_color = vec4(srgb_encode(albedo * (u_ambient + u_intensity * diffuse)), 1.0);
  o_id = u_id;
  o_depth = v_cam.z;
  // The mesh-frame point where an id is written, one plane per coordinate.
  vec3 p = u_id != 0u ? v_mesh : vec3(0.0);
  o_point_x = p.x;
  o_point_y = p.y;
  o_point_z = p.z;
  o_normal = vec4(n, 0.0);
}
)";

// Colour, id, depth, point x, y, z, normal. The point is three single-float
// planes rather than one RGBA32F attachment because llvmpipe (Mesa 22)
// clears 4- and 8-byte texels with `rep stos` but 16-byte ones with a
// memcpy call per pixel: that clear alone took ~15 % of a 640x480 frame's
// perf samples (BENCHMARKS.md, render).
constexpr int kNumColorAttachments = 7;
constexpr int kPointAttachment = 3;  // x; y and z follow
constexpr int kNormalAttachment = 6;

/// A mesh on the GPU plus what the CPU needs to draw it.
struct GpuMesh {
  GLuint vao = 0;
  GLuint vbo = 0;
  GLuint ibo = 0;
  GLuint texture = 0;
  GLsizei index_count = 0;
  Eigen::Vector3f albedo{0.8f, 0.8f, 0.8f};
  bool has_normals = false;
  bool closed = false;              ///< is_closed_outward: back faces may be culled
  Vec3 center_mesh = Vec3::Zero();  ///< bounding sphere, mesh frame, m
  double radius = 0.0;              ///< m
};

struct GpuLink {
  std::vector<GpuMesh> meshes;
  LinkRole role = LinkRole::kTracked;
};

/// One draw of one render() call, with its camera-frame pose.
struct DrawItem {
  const GpuMesh* mesh;
  SE3 T_cam_mesh;
  unsigned int id;
  /// Back faces may be culled: a closed outward mesh (is_closed_outward)
  /// under a proper rotation (a mirroring pose would flip its winding).
  bool cullable;
  /// Camera-frame Z of the bounding sphere's nearest point, less a margin
  /// for the float vertex transform, m: culling needs all of it beyond znear.
  double z_front;
};

struct GpuStatic {
  GpuMesh mesh;
  SE3 T_world_mesh = SE3::Identity();
  int label = 0;
  bool visible = true;
};

void validate_mesh(const TriMesh& mesh, const std::string& what) {
  if (mesh.indices.size() % 3 != 0) {
    throw InputError("render: " + what + " has " + std::to_string(mesh.indices.size()) +
                     " indices, expected a multiple of 3");
  }
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size()) {
    throw InputError("render: " + what + " has " + std::to_string(mesh.normals.size()) +
                     " normals for " + std::to_string(mesh.positions.size()) +
                     " positions, expected as many or none");
  }
  for (std::uint32_t index : mesh.indices) {
    if (index >= mesh.positions.size()) {
      throw InputError("render: " + what + " has vertex index " + std::to_string(index) +
                       ", expected < " + std::to_string(mesh.positions.size()));
    }
  }
  for (const auto& p : mesh.positions) {
    if (!p.allFinite()) throw InputError("render: " + what + " has a non-finite vertex position");
  }
}

/// A texture for `mesh`: a non-empty CV_8UC3 image, and one texture
/// coordinate per vertex.
void validate_texture(const TriMesh& mesh, const cv::Mat& image, const std::string& what) {
  if (image.type() != CV_8UC3) {
    throw InputError("render: " + what + " texture must be a non-empty CV_8UC3 BGR image");
  }
  if (mesh.texcoords.size() != mesh.positions.size()) {
    throw InputError("render: " + what + " has " + std::to_string(mesh.texcoords.size()) +
                     " texture coordinates for " + std::to_string(mesh.positions.size()) +
                     " vertices, expected one per vertex with a texture");
  }
  for (const auto& t : mesh.texcoords) {
    if (!t.allFinite()) throw InputError("render: " + what + " has a non-finite texture coordinate");
  }
}

void validate_camera(const PinholeCamera& camera, int max_width, int max_height) {
  const Mat3& K = camera.K;
  if (camera.width < 1 || camera.height < 1 || camera.width > max_width ||
      camera.height > max_height) {
    throw InputError("render: camera size " + std::to_string(camera.width) + "x" +
                     std::to_string(camera.height) + " is invalid: expected 1.." +
                     std::to_string(max_width) + " x 1.." + std::to_string(max_height) +
                     " pixels (the renderer's context size)");
  }
  if (!K.allFinite() || !(K(0, 0) > 0.0) || !(K(1, 1) > 0.0) || K(1, 0) != 0.0 ||
      K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    throw InputError(
        "render: camera K is invalid: expected [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  }
  if (!camera.T_cam_world.matrix().allFinite()) {
    throw InputError("render: camera T_cam_world is not finite");
  }
}

Eigen::Matrix4f to_float(const Mat4& m) { return m.cast<float>(); }

}  // namespace

struct Renderer::Impl {
  std::unique_ptr<GlContext> context;
  GlFunctions gl;
  GLuint program = 0;
  struct Uniforms {
    GLint clip_from_mesh, cam_from_mesh, albedo, id, has_normals, textured, texture, to_light_cam,
        ambient, intensity;
  } u{};
  GLuint fbo = 0;
  std::array<GLuint, kNumColorAttachments> color_rbo{};
  GLuint depth_rbo = 0;
  int fbo_width = 0;
  int fbo_height = 0;
  std::vector<GpuLink> links;
  std::vector<GpuStatic> statics;
  std::vector<DrawItem> items;
  cv::Mat scratch_u8;                   ///< RGBA8 read-back, reused across calls
  cv::Mat scratch_f32;                  ///< RGBA32F read-back, reused across calls
  std::array<cv::Mat, 3> scratch_point;  ///< point x, y, z planes, reused across calls

  explicit Impl(std::unique_ptr<GlContext> ctx) : context(std::move(ctx)) {
    if (!context) throw InputError("render: Renderer needs a GL context, got none");
    context->make_current();
    gl.load(*context);
    GLint max_draw_buffers = 0, max_color_attachments = 0;
    gl.glGetIntegerv(GL_MAX_DRAW_BUFFERS, &max_draw_buffers);
    gl.glGetIntegerv(GL_MAX_COLOR_ATTACHMENTS, &max_color_attachments);
    if (std::min(max_draw_buffers, max_color_attachments) < kNumColorAttachments) {
      throw std::runtime_error(
          "render: the GL context offers " + std::to_string(max_draw_buffers) + " draw buffers and " +
          std::to_string(max_color_attachments) + " colour attachments, the renderer needs " +
          std::to_string(kNumColorAttachments));
    }
    build_program();
    gl.glGenFramebuffers(1, &fbo);
    gl.glGenRenderbuffers(kNumColorAttachments, color_rbo.data());
    gl.glGenRenderbuffers(1, &depth_rbo);
    check_error("creating the framebuffer object");
  }

  ~Impl() {
    if (!context) return;
    try {
      context->make_current();
    } catch (const std::exception&) {
      return;  // the context's destructor frees everything with it
    }
    for (auto& link : links) {
      for (auto& mesh : link.meshes) release(mesh);
    }
    for (auto& s : statics) release(s.mesh);
    gl.glDeleteRenderbuffers(kNumColorAttachments, color_rbo.data());
    gl.glDeleteRenderbuffers(1, &depth_rbo);
    gl.glDeleteFramebuffers(1, &fbo);
    gl.glDeleteProgram(program);
  }

  void check_error(const std::string& doing) const {
    const GLenum error = gl.glGetError();
    if (error != GL_NO_ERROR) {
      throw std::runtime_error("render: GL error 0x" + [&] {
        char buf[16];
        std::snprintf(buf, sizeof(buf), "%04X", error);
        return std::string(buf);
      }() + " while " + doing);
    }
  }

  GLuint compile(GLenum type, const char* source) {
    const GLuint shader = gl.glCreateShader(type);
    gl.glShaderSource(shader, 1, &source, nullptr);
    gl.glCompileShader(shader);
    GLint ok = 0;
    gl.glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    if (!ok) {
      std::array<char, 4096> log{};
      gl.glGetShaderInfoLog(shader, static_cast<GLsizei>(log.size()), nullptr, log.data());
      gl.glDeleteShader(shader);
      throw std::runtime_error(std::string("render: shader compilation failed: ") + log.data());
    }
    return shader;
  }

  void build_program() {
    const GLuint vs = compile(GL_VERTEX_SHADER, kVertexShader);
    const GLuint fs = compile(GL_FRAGMENT_SHADER, kFragmentShader);
    program = gl.glCreateProgram();
    gl.glAttachShader(program, vs);
    gl.glAttachShader(program, fs);
    gl.glLinkProgram(program);
    gl.glDeleteShader(vs);
    gl.glDeleteShader(fs);
    GLint ok = 0;
    gl.glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
      std::array<char, 4096> log{};
      gl.glGetProgramInfoLog(program, static_cast<GLsizei>(log.size()), nullptr, log.data());
      throw std::runtime_error(std::string("render: shader link failed: ") + log.data());
    }
    u.clip_from_mesh = gl.glGetUniformLocation(program, "u_clip_from_mesh");
    u.cam_from_mesh = gl.glGetUniformLocation(program, "u_cam_from_mesh");
    u.albedo = gl.glGetUniformLocation(program, "u_albedo");
    u.id = gl.glGetUniformLocation(program, "u_id");
    u.has_normals = gl.glGetUniformLocation(program, "u_has_normals");
    u.textured = gl.glGetUniformLocation(program, "u_textured");
    u.texture = gl.glGetUniformLocation(program, "u_texture");
    u.to_light_cam = gl.glGetUniformLocation(program, "u_to_light_cam");
    u.ambient = gl.glGetUniformLocation(program, "u_ambient");
    u.intensity = gl.glGetUniformLocation(program, "u_intensity");
    gl.glUseProgram(program);
    gl.glUniform1i(u.texture, 0);
    check_error("building the shader program");
  }

  void release(GpuMesh& mesh) {
    gl.glDeleteVertexArrays(1, &mesh.vao);
    gl.glDeleteBuffers(1, &mesh.vbo);
    gl.glDeleteBuffers(1, &mesh.ibo);
    if (mesh.texture != 0) gl.glDeleteTextures(1, &mesh.texture);
    mesh = GpuMesh{};
  }

  /// The mesh's vertices and indices; its texcoords only when `textured`.
  GpuMesh upload(const TriMesh& mesh, bool textured) {
    GpuMesh gpu;
    gpu.albedo = mesh.base_color;
    gpu.has_normals = !mesh.normals.empty();
    gpu.closed = is_closed_outward(mesh);
    gpu.index_count = static_cast<GLsizei>(mesh.indices.size());
    // Bounding sphere of all positions around their bounding box's centre.
    if (!mesh.positions.empty()) {
      Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
      Eigen::Vector3d hi = -lo;
      for (const auto& p : mesh.positions) {
        lo = lo.cwiseMin(p.cast<double>());
        hi = hi.cwiseMax(p.cast<double>());
      }
      gpu.center_mesh = 0.5 * (lo + hi);
      for (const auto& p : mesh.positions) {
        gpu.radius = std::max(gpu.radius, (p.cast<double>() - gpu.center_mesh).norm());
      }
      gpu.radius = gpu.radius * (1.0 + 1e-6) + 1e-9;
    }
    // Interleaved position (3), normal (3), uv (2) floats.
    constexpr int kStride = 8;
    std::vector<float> vertices(mesh.positions.size() * kStride, 0.0f);
    for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
      float* v = &vertices[i * kStride];
      v[0] = mesh.positions[i].x();
      v[1] = mesh.positions[i].y();
      v[2] = mesh.positions[i].z();
      if (gpu.has_normals) {
        v[3] = mesh.normals[i].x();
        v[4] = mesh.normals[i].y();
        v[5] = mesh.normals[i].z();
      }
      if (textured) {
        v[6] = mesh.texcoords[i].x();
        v[7] = mesh.texcoords[i].y();
      }
    }
    gl.glGenVertexArrays(1, &gpu.vao);
    gl.glGenBuffers(1, &gpu.vbo);
    gl.glGenBuffers(1, &gpu.ibo);
    gl.glBindVertexArray(gpu.vao);
    gl.glBindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
    gl.glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(vertices.size() * sizeof(float)),
                    vertices.data(), GL_STATIC_DRAW);
    gl.glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.ibo);
    gl.glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                    static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
                    mesh.indices.data(), GL_STATIC_DRAW);
    const GLsizei stride = kStride * sizeof(float);
    gl.glEnableVertexAttribArray(0);
    gl.glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    gl.glEnableVertexAttribArray(1);
    gl.glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(3 * sizeof(float)));
    gl.glEnableVertexAttribArray(2);
    gl.glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                             reinterpret_cast<const void*>(6 * sizeof(float)));
    gl.glBindVertexArray(0);
    check_error("uploading a mesh");
    return gpu;
  }

  /// `wrap`: GL_REPEAT (glTF's default, link meshes) or GL_CLAMP_TO_EDGE.
  void upload_texture(GpuMesh& gpu, const cv::Mat& image, GLint wrap) {
    const cv::Mat continuous = image.isContinuous() ? image : image.clone();
    gl.glGenTextures(1, &gpu.texture);
    gl.glActiveTexture(GL_TEXTURE0);
    gl.glBindTexture(GL_TEXTURE_2D, gpu.texture);
    gl.glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    // Image row 0 is texture row t = 0, so uv (0, 0) is the image's top-left.
    gl.glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8, continuous.cols, continuous.rows, 0, GL_BGR,
                    GL_UNSIGNED_BYTE, continuous.data);
    gl.glGenerateMipmap(GL_TEXTURE_2D);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
    gl.glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
    gl.glBindTexture(GL_TEXTURE_2D, 0);
    check_error("uploading a texture");
  }

  /// Grows the FBO to at least width × height; never shrinks.
  void ensure_fbo(int width, int height) {
    if (width <= fbo_width && height <= fbo_height) return;
    fbo_width = std::max(width, fbo_width);
    fbo_height = std::max(height, fbo_height);
    constexpr std::array<GLenum, kNumColorAttachments> kFormats{
        GL_RGBA8, GL_R16UI, GL_R32F, GL_R32F, GL_R32F, GL_R32F, GL_RGBA32F};
    gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    for (int i = 0; i < kNumColorAttachments; ++i) {
      gl.glBindRenderbuffer(GL_RENDERBUFFER, color_rbo[i]);
      gl.glRenderbufferStorage(GL_RENDERBUFFER, kFormats[i], fbo_width, fbo_height);
      gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0 + i, GL_RENDERBUFFER,
                                   color_rbo[i]);
    }
    gl.glBindRenderbuffer(GL_RENDERBUFFER, depth_rbo);
    gl.glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT32F, fbo_width, fbo_height);
    gl.glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rbo);
    const GLenum status = gl.glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
      throw std::runtime_error("render: framebuffer object of " + std::to_string(fbo_width) + "x" +
                               std::to_string(fbo_height) + " is incomplete (status " +
                               std::to_string(status) + ")");
    }
    check_error("allocating the framebuffer object");
  }

  void draw(const GpuMesh& mesh, const Mat4& clip_from_cam, const SE3& T_cam_mesh,
            unsigned int id) {
    const Eigen::Matrix4f clip_from_mesh = to_float(clip_from_cam * T_cam_mesh.matrix());
    const Eigen::Matrix4f cam_from_mesh = to_float(T_cam_mesh.matrix());
    gl.glUniformMatrix4fv(u.clip_from_mesh, 1, GL_FALSE, clip_from_mesh.data());
    gl.glUniformMatrix4fv(u.cam_from_mesh, 1, GL_FALSE, cam_from_mesh.data());
    gl.glUniform3f(u.albedo, mesh.albedo.x(), mesh.albedo.y(), mesh.albedo.z());
    gl.glUniform1ui(u.id, id);
    gl.glUniform1i(u.has_normals, mesh.has_normals ? 1 : 0);
    gl.glUniform1i(u.textured, mesh.texture != 0 ? 1 : 0);
    if (mesh.texture != 0) {
      gl.glActiveTexture(GL_TEXTURE0);
      gl.glBindTexture(GL_TEXTURE_2D, mesh.texture);
    }
    gl.glBindVertexArray(mesh.vao);
    gl.glDrawElements(GL_TRIANGLES, mesh.index_count, GL_UNSIGNED_INT, nullptr);
    if (mesh.texture != 0) gl.glBindTexture(GL_TEXTURE_2D, 0);
  }

  /// Reads an attachment in its own format (Mesa's memcpy path: any
  /// conversion inside glReadPixels goes through a temporary image allocated
  /// per call) into `dst`, which must be continuous and of the right size.
  void read_native(int attachment, int width, int height, GLenum format, GLenum type,
                   cv::Mat& dst) {
    gl.glReadBuffer(GL_COLOR_ATTACHMENT0 + attachment);
    gl.glReadPixels(0, 0, width, height, format, type, dst.data);
  }

  /// Reads an RGBA attachment into the reused scratch image and converts it
  /// with cv::cvtColor `code` (SIMD; cv::mixChannels is a strided scalar copy).
  void read_rgba(int attachment, int width, int height, GLenum type, int scratch_type,
                 cv::Mat& out, int code) {
    cv::Mat& scratch = scratch_type == CV_8UC4 ? scratch_u8 : scratch_f32;
    scratch.create(height, width, scratch_type);
    read_native(attachment, width, height, GL_RGBA, type, scratch);
    cv::cvtColor(scratch, out, code);
  }

  void render(const PinholeCamera& camera, const std::vector<SE3>& T_world_link,
              const RenderRequest& request, RenderOutput& out);
};

void Renderer::Impl::render(const PinholeCamera& camera, const std::vector<SE3>& T_world_link,
                            const RenderRequest& request, RenderOutput& out) {
  validate_camera(camera, context->max_width(), context->max_height());
  if (T_world_link.size() != links.size()) {
    throw std::logic_error("render: got " + std::to_string(T_world_link.size()) +
                     " link poses, expected one per link (" + std::to_string(links.size()) + ")");
  }
  const cv::Rect image_rect(0, 0, camera.width, camera.height);
  const cv::Rect roi = request.roi.empty() ? image_rect : request.roi;
  if ((roi & image_rect) != roi) {
    throw InputError("render: roi (" + std::to_string(roi.x) + ", " + std::to_string(roi.y) +
                     ", " + std::to_string(roi.width) + "x" + std::to_string(roi.height) +
                     ") is not inside the " + std::to_string(camera.width) + "x" +
                     std::to_string(camera.height) + " image");
  }

  Vec3 to_light_cam = request.lighting.direction_world
                          ? Vec3(-(camera.T_cam_world.linear() * *request.lighting.direction_world))
                          : Vec3(-request.lighting.direction_cam);
  if (!(to_light_cam.norm() > 0.0) || !to_light_cam.allFinite()) {
    throw InputError("render: lighting direction must be a finite non-zero vector");
  }
  to_light_cam.normalize();

  items.clear();  // reused: no per-call allocation once grown
  double zmin = std::numeric_limits<double>::infinity();
  double zmax = -std::numeric_limits<double>::infinity();
  auto add = [&](const GpuMesh& mesh, const SE3& T_world_mesh, unsigned int id) {
    if (mesh.index_count == 0) return;
    const SE3 T_cam_mesh = camera.T_cam_world * T_world_mesh;
    const Vec3 center_cam = T_cam_mesh * mesh.center_mesh;
    const double z = center_cam.z();
    zmin = std::min(zmin, z - mesh.radius);
    zmax = std::max(zmax, z + mesh.radius);
    const bool cullable = mesh.closed && T_cam_mesh.linear().determinant() > 0.0;
    const double float_margin = 1e-5 * (center_cam.norm() + mesh.radius);
    items.push_back({&mesh, T_cam_mesh, id, cullable, z - mesh.radius - float_margin});
  };
  for (std::size_t k = 0; k < links.size(); ++k) {
    const GpuLink& link = links[k];
    if (link.role == LinkRole::kHidden) continue;
    if (!request.draw_untracked_links && link.role != LinkRole::kTracked) continue;
    if (request.only_link >= 0 && static_cast<std::size_t>(request.only_link) != k) continue;
    const bool write_id = link.role == LinkRole::kTracked || !request.tracked_ids_only;
    const unsigned int id = write_id ? static_cast<unsigned int>(k + 1) : 0u;
    for (const GpuMesh& mesh : link.meshes) add(mesh, T_world_link[k], id);
  }
  if (request.draw_static_meshes && request.only_link < 0) {
    for (const GpuStatic& s : statics) {
      if (!s.visible) continue;
      add(s.mesh, s.T_world_mesh, request.tracked_ids_only ? 0u : static_cast<unsigned>(s.label));
    }
  }

  DepthRange range{request.znear, request.zfar};
  if (!(range.znear > 0.0) || !(range.zfar > 0.0)) {
    range = fit_depth_range(zmin, zmax);
  } else if (!(range.zfar > range.znear)) {
    throw InputError("render: request zfar " + std::to_string(range.zfar) +
                     " m must exceed znear " + std::to_string(range.znear) + " m");
  }
  const Mat4 clip_from_cam =
      gl_projection_from_K(camera.K, camera.width, camera.height, range.znear, range.zfar);

  context->make_current();
  ensure_fbo(roi.width, roi.height);
  gl.glBindFramebuffer(GL_FRAMEBUFFER, fbo);
  const std::array<bool, kNumColorAttachments> wanted{
      request.color,  request.ids,    request.depth,  request.points,
      request.points, request.points, request.normals};
  std::array<GLenum, kNumColorAttachments> draw_buffers{};
  for (int i = 0; i < kNumColorAttachments; ++i) {
    draw_buffers[i] = wanted[i] ? GL_COLOR_ATTACHMENT0 + i : GL_NONE;
  }
  gl.glDrawBuffers(kNumColorAttachments, draw_buffers.data());

  // The full image's viewport shifted so that the roi starts at FBO pixel (0, 0).
  gl.glViewport(-roi.x, -roi.y, camera.width, camera.height);
  gl.glEnable(GL_SCISSOR_TEST);
  gl.glScissor(0, 0, roi.width, roi.height);
  // A face counter-clockwise seen from outside (TriMesh) is clockwise in
  // window coordinates, whose y axis points down the image (projection.hpp).
  gl.glFrontFace(GL_CW);
  gl.glCullFace(GL_BACK);
  gl.glDisable(GL_CULL_FACE);
  bool culling = false;
  out.draws = static_cast<int>(items.size());
  out.culled_draws = 0;
  gl.glDisable(GL_BLEND);
  gl.glDisable(GL_MULTISAMPLE);
  gl.glEnable(GL_DEPTH_TEST);
  gl.glDepthFunc(GL_LESS);
  gl.glDepthMask(GL_TRUE);

  const cv::Vec3b& bg = request.background_bgr;
  const std::array<GLfloat, 4> clear_color{bg[2] / 255.0f, bg[1] / 255.0f, bg[0] / 255.0f, 1.0f};
  const std::array<GLuint, 4> clear_id{0, 0, 0, 0};
  const std::array<GLfloat, 4> clear_zero{0.0f, 0.0f, 0.0f, 0.0f};
  const GLfloat clear_depth = 1.0f;
  if (request.color) gl.glClearBufferfv(GL_COLOR, 0, clear_color.data());
  if (request.ids) gl.glClearBufferuiv(GL_COLOR, 1, clear_id.data());
  for (int i = 2; i < kNumColorAttachments; ++i) {
    if (wanted[i]) gl.glClearBufferfv(GL_COLOR, i, clear_zero.data());
  }
  gl.glClearBufferfv(GL_DEPTH, 0, &clear_depth);

  // The colour background is sRGB-encoded already; shading works in linear RGB.
  gl.glUseProgram(program);
  gl.glUniform3f(u.to_light_cam, static_cast<float>(to_light_cam.x()),
                 static_cast<float>(to_light_cam.y()), static_cast<float>(to_light_cam.z()));
  gl.glUniform1f(u.ambient, static_cast<float>(request.lighting.ambient));
  gl.glUniform1f(u.intensity, static_cast<float>(request.lighting.intensity));
  for (const DrawItem& item : items) {
    // Exact only for closed outward meshes, properly rotated, wholly beyond
    // the near plane (mesh_topology.hpp); anything else is drawn two-sided.
    const bool cull = request.cull_back_faces && item.cullable && item.z_front > range.znear;
    out.culled_draws += cull ? 1 : 0;
    if (cull != culling) {
      cull ? gl.glEnable(GL_CULL_FACE) : gl.glDisable(GL_CULL_FACE);
      culling = cull;
    }
    draw(*item.mesh, clip_from_cam, item.T_cam_mesh, item.id);
  }
  gl.glDisable(GL_CULL_FACE);
  gl.glBindVertexArray(0);

  out.roi = roi;
  out.znear = range.znear;
  out.zfar = range.zfar;
  gl.glPixelStorei(GL_PACK_ALIGNMENT, 1);
  gl.glPixelStorei(GL_PACK_ROW_LENGTH, 0);
  const int w = roi.width;
  const int h = roi.height;
  auto prepare = [&](cv::Mat& m, bool wanted_buffer, int type) {
    if (!wanted_buffer) {
      m.release();
      return;
    }
    if (!m.isContinuous()) m.release();  // glReadPixels writes rows back to back
    m.create(h, w, type);                // no-op when the caller's buffer already fits
  };
  prepare(out.ids, request.ids, CV_16UC1);
  prepare(out.depth, request.depth, CV_32FC1);
  // cv::merge and cv::cvtColor below write into the caller's buffers when
  // they fit, views included; glReadPixels needs rows back to back.
  if (!request.points) out.points.release();
  if (request.color) {
    read_rgba(0, w, h, GL_UNSIGNED_BYTE, CV_8UC4, out.color, cv::COLOR_RGBA2BGR);
  } else {
    out.color.release();
  }
  if (request.ids) read_native(1, w, h, GL_RED_INTEGER, GL_UNSIGNED_SHORT, out.ids);
  if (request.depth) read_native(2, w, h, GL_RED, GL_FLOAT, out.depth);
  if (request.points) {
    for (int c = 0; c < 3; ++c) {
      scratch_point[c].create(h, w, CV_32FC1);
      read_native(kPointAttachment + c, w, h, GL_RED, GL_FLOAT, scratch_point[c]);
    }
    cv::merge(scratch_point.data(), 3, out.points);
  }
  if (request.normals) {
    read_rgba(kNormalAttachment, w, h, GL_FLOAT, CV_32FC4, out.normals, cv::COLOR_RGBA2RGB);
  } else {
    out.normals.release();
  }
  gl.glDisable(GL_SCISSOR_TEST);
  check_error("rendering");
}

Renderer::Renderer(std::unique_ptr<GlContext> context)
    : impl_(std::make_unique<Impl>(std::move(context))) {}

Renderer::Renderer(int max_width, int max_height)
    : Renderer(create_osmesa_context(max_width, max_height)) {}

Renderer::~Renderer() = default;
Renderer::Renderer(Renderer&&) noexcept = default;
Renderer& Renderer::operator=(Renderer&&) noexcept = default;

void Renderer::set_links(const std::vector<LinkModel>& links) {
  for (std::size_t k = 0; k < links.size(); ++k) {
    const LinkModel& model = links[k];
    if (!model.textures.empty() && model.textures.size() != model.meshes.size()) {
      throw InputError("render: link " + std::to_string(k) + " has " + std::to_string(model.textures.size()) +
                       " textures for " + std::to_string(model.meshes.size()) + " meshes, expected one per mesh or none");
    }
    for (std::size_t m = 0; m < model.meshes.size(); ++m) {
      const std::string what = "link " + std::to_string(k) + " mesh " + std::to_string(m);
      validate_mesh(model.meshes[m], what);
      if (!model.textures.empty() && !model.textures[m].empty()) validate_texture(model.meshes[m], model.textures[m], what);
    }
  }
  impl_->context->make_current();
  for (auto& link : impl_->links) {
    for (auto& mesh : link.meshes) impl_->release(mesh);
  }
  impl_->links.clear();
  // Each mesh goes into impl_->links as soon as it exists on the GPU, so a
  // later upload's failure (a GL error) leaves nothing unreleased.
  for (const LinkModel& model : links) {
    impl_->links.emplace_back();
    GpuLink& link = impl_->links.back();
    link.role = model.role;
    for (std::size_t m = 0; m < model.meshes.size(); ++m) {
      const bool textured = !model.textures.empty() && !model.textures[m].empty();
      link.meshes.push_back(impl_->upload(model.meshes[m], textured));
      if (textured) impl_->upload_texture(link.meshes.back(), model.textures[m], GL_REPEAT);
    }
  }
}

int Renderer::num_links() const { return static_cast<int>(impl_->links.size()); }

int Renderer::add_static_mesh(const TriMesh& mesh, const SE3& T_world_mesh, int label,
                              const cv::Mat& texture) {
  const std::string what = "static mesh " + std::to_string(impl_->statics.size());
  validate_mesh(mesh, what);
  if (label < 0 || label > 65535) {
    throw InputError("render: " + what + " label " + std::to_string(label) +
                     " is outside [0, 65535]");
  }
  if (!texture.empty()) validate_texture(mesh, texture, what);
  impl_->context->make_current();
  GpuStatic s;
  s.mesh = impl_->upload(mesh, !texture.empty());
  try {
    if (!texture.empty()) impl_->upload_texture(s.mesh, texture, GL_CLAMP_TO_EDGE);
  } catch (...) {
    impl_->release(s.mesh);
    throw;
  }
  s.T_world_mesh = T_world_mesh;
  s.label = label;
  impl_->statics.push_back(s);
  return static_cast<int>(impl_->statics.size()) - 1;
}

void Renderer::set_static_mesh_pose(int handle, const SE3& T_world_mesh) {
  if (handle < 0 || handle >= static_cast<int>(impl_->statics.size())) {
    throw std::logic_error("render: unknown static mesh handle " + std::to_string(handle));
  }
  impl_->statics[handle].T_world_mesh = T_world_mesh;
}

void Renderer::set_static_mesh_visible(int handle, bool visible) {
  if (handle < 0 || handle >= static_cast<int>(impl_->statics.size())) {
    throw std::logic_error("render: unknown static mesh handle " + std::to_string(handle));
  }
  impl_->statics[handle].visible = visible;
}

void Renderer::clear_static_meshes() {
  impl_->context->make_current();
  for (auto& s : impl_->statics) impl_->release(s.mesh);
  impl_->statics.clear();
}

RenderOutput Renderer::render(const PinholeCamera& camera, const std::vector<SE3>& T_world_link,
                              const RenderRequest& request) {
  RenderOutput out;
  impl_->render(camera, T_world_link, request, out);
  return out;
}

void Renderer::render(const PinholeCamera& camera, const std::vector<SE3>& T_world_link,
                      const RenderRequest& request, RenderOutput& out) {
  impl_->render(camera, T_world_link, request, out);
}

std::string Renderer::description() const { return impl_->context->description(); }

}  // namespace lct::render
