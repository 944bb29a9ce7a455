#pragma once
/// Off-screen renderer of a mechanism's link meshes plus static world
/// geometry, for one PinholeCamera per call: colour, link ids, depth
/// (camera-frame Z), link-local surface points and normals, full image or a
/// region of interest. Meshes are uploaded once (set_links /
/// add_static_mesh); any number of cameras and frames then render without
/// re-uploading.
///
/// Geometry: the projection is built from K (render/projection.hpp) so that a
/// vertex lands on the pixel cv::projectPoints gives; a pixel is covered when
/// its centre is inside the projected triangle (GL rule, vertices snapped to
/// the 1/2^GL_SUBPIXEL_BITS pixel grid by the rasteriser; llvmpipe: 1/256 px).
/// No multisampling. Back faces are culled only where that is exact (closed
/// outward meshes, RenderRequest::cull_back_faces); meshes with holes are
/// drawn two-sided and show their inside.
/// Buffers come back with row 0 at the top; nothing is left to flip.
///
/// Not thread-safe: one Renderer (and its context) per thread.
#include <memory>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/mechanism.hpp"
#include "core/mesh.hpp"
#include "core/types.hpp"
#include "render/gl_context.hpp"

namespace lct::render {

/// The visual of one link: its meshes in link-local coordinates (metres).
/// A texture is CV_8UC3 BGR, sRGB-encoded, row 0 the top, drawn with its
/// mesh's texcoords ((0,0) the image's top-left, (1,1) its bottom-right;
/// repeating outside [0, 1]) and multiplied by its base_color: albedo =
/// base_color × texture, in linear RGB.
struct LinkModel {
  std::vector<TriMesh> meshes;
  LinkRole role = LinkRole::kTracked;
  /// Empty (no textures), or one per mesh: an empty Mat for an untextured one.
  std::vector<cv::Mat> textures;
};

/// Lambertian + ambient shading of the colour buffer: c = albedo ·
/// (ambient + intensity · max(0, n·l)), computed in linear RGB from the mesh's
/// base_color (times its texture, decoded from sRGB, when it has one), then
/// sRGB-encoded to 8 bits.
struct Lighting {
  /// Direction the light travels, camera frame (default: a headlight).
  Vec3 direction_cam{0.0, 0.0, 1.0};
  /// When set, the light direction in world coordinates instead (the same
  /// light for every camera, as a stereo rig sees it).
  std::optional<Vec3> direction_world;
  double intensity = 0.8;  ///< diffuse factor, dimensionless
  double ambient = 0.2;    ///< ambient factor, dimensionless
};

/// What one render() call produces and how.
struct RenderRequest {
  bool color = true;     ///< CV_8UC3 BGR
  bool ids = true;       ///< CV_16UC1: 0 background, k + 1 for link k, label for static meshes
  bool depth = true;     ///< CV_32FC1 camera-frame Z, metres, 0 where nothing is drawn
  bool points = false;   ///< CV_32FC3 surface point in its mesh's frame, metres; 0 where ids is 0
  bool normals = false;  ///< CV_32FC3 unit normal, camera frame, facing the camera; 0 where nothing
  /// Tracker mode: static-occluder links and static meshes still hide what is
  /// behind them (colour, depth) but write id 0 (and point 0): ids show
  /// tracked links only. Synthesizer mode (false): every label is written.
  bool tracked_ids_only = false;
  bool draw_static_meshes = true;
  /// false: only links with role kTracked are drawn, static-occluder links
  /// are left out altogether (the tracker's silhouette of the tracked links
  /// alone, e.g. under an occluder).
  bool draw_untracked_links = true;
  /// >= 0: draw link `only_link` alone (its silhouette as if nothing else
  /// were there: no other link, no static mesh), with the roles' rules
  /// above; -1: every link. A value past the last link draws no link.
  int only_link = -1;
  /// Skip the back faces of closed, outward-oriented meshes (TriMesh winding,
  /// render/mesh_topology.hpp) under a proper rotation that lie wholly beyond
  /// the near plane; open, inverted, mirrored or near-clipped meshes are drawn
  /// two-sided. Fewer fragments are shaded. The ids are the same as with
  /// two-sided drawing; at a few edge pixels (0-3 per frame of the seed
  /// mechanisms), where two-sided drawing lets a back face win a depth tie by
  /// micrometres, colour, depth and points show the front face instead.
  bool cull_back_faces = true;
  /// Sub-rectangle of the image to render, pixels; empty = the whole image.
  /// Buffers then have the rect's size and equal the crop of a full render.
  cv::Rect roi;
  /// Depth range, metres; both <= 0: fitted to the bounding spheres drawn.
  double znear = 0.0;
  double zfar = 0.0;
  Lighting lighting;
  cv::Vec3b background_bgr{0, 0, 0};  ///< colour where nothing is drawn
};

/// Buffers of one render, owned by the caller; empty when not requested.
struct RenderOutput {
  cv::Mat color, ids, depth, points, normals;
  cv::Rect roi;            ///< image rectangle the buffers cover
  double znear = 0.0;      ///< depth range used, metres
  double zfar = 0.0;
  int draws = 0;           ///< meshes drawn
  int culled_draws = 0;    ///< of which with back faces culled (RenderRequest::cull_back_faces)
};

class Renderer {
 public:
  /// Takes ownership of a context (the thread calling render() must be the
  /// one that may make it current). Throws std::runtime_error when GL
  /// entry points are missing or the shaders do not compile.
  explicit Renderer(std::unique_ptr<GlContext> context);
  /// Convenience: an OSMesa context for images up to max_width × max_height.
  Renderer(int max_width, int max_height);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  Renderer(Renderer&&) noexcept;
  Renderer& operator=(Renderer&&) noexcept;

  /// Uploads the meshes of a mechanism's links (replacing earlier ones); link
  /// k is drawn with T_world_link[k] and id k + 1. Throws lct::InputError on
  /// malformed meshes (index out of range, normals size, index count % 3) or
  /// textures (not CV_8UC3, not one per mesh, texcoords not one per vertex).
  void set_links(const std::vector<LinkModel>& links);
  int num_links() const;

  /// Adds geometry fixed in the world (backgrounds, occluders): a mesh in its
  /// own frame placed at T_world_mesh, written into ids as `label`
  /// (0..65535), optionally textured (as a link mesh, LinkModel, but clamped
  /// to the edge outside [0, 1]; empty: untextured). Returns a handle for the
  /// setters below. Throws lct::InputError on a malformed mesh or a texture
  /// that is not CV_8UC3 or without one texture coordinate per vertex.
  int add_static_mesh(const TriMesh& mesh, const SE3& T_world_mesh, int label,
                      const cv::Mat& texture = cv::Mat());
  void set_static_mesh_pose(int handle, const SE3& T_world_mesh);
  void set_static_mesh_visible(int handle, bool visible);
  void clear_static_meshes();

  /// Renders the links at the poses T_world_link (one per link, hidden links
  /// included but not drawn) and the visible static meshes for one camera.
  /// Throws std::logic_error on a pose count mismatch (a bug), lct::InputError
  /// on a camera larger than the context or with a bad K, or a roi outside
  /// the image.
  RenderOutput render(const PinholeCamera& camera, const std::vector<SE3>& T_world_link,
                      const RenderRequest& request = {});
  /// The same into `out`, reusing its buffers when their size and type fit
  /// (cv::Mat::create): a caller rendering every frame into one RenderOutput
  /// avoids fresh allocations and their page faults. Buffers not requested
  /// are released. Anything sharing out's data (shallow copies) is
  /// overwritten: clone what must outlive the next call.
  void render(const PinholeCamera& camera, const std::vector<SE3>& T_world_link,
              const RenderRequest& request, RenderOutput& out);

  /// The context's GL version and renderer.
  std::string description() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lct::render
