/// `lctrack mesh-convert IN OUT [--scale S]`: any mesh lctrack reads (.glb,
/// .gltf, .obj, .ply, .stl) written as .glb or binary .ply, optionally scaled
/// (e.g. --scale 1000 from metres to millimetres, 0.001 back).
#include <cmath>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <memory>

#include <opencv2/core.hpp>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/mesh_io.hpp"

namespace lct::app {
namespace {

struct MeshConvertArgs {
  std::string in;
  std::string out;
  double scale = 1.0;
};

int run_mesh_convert(const MeshConvertArgs& a) {
  if (!(a.scale > 0.0) || !std::isfinite(a.scale)) {
    std::ostringstream got;
    got << a.scale;
    throw InputError("--scale: expected a positive finite factor, got " + got.str());
  }
  const std::string ext = mesh_extension(a.out);
  check_writable_mesh_path(a.out);
  cv::Mat texture;
  TriMesh mesh = load_mesh(a.in, &texture);
  if (ext == ".ply" && !mesh.texcoords.empty()) {
    std::cerr << "lctrack mesh-convert: warning: " << a.in << ": its texture is not written to a PLY (write .glb to keep it)\n";
    mesh.texcoords.clear();
    texture.release();
  }
  if (a.scale != 1.0) {
    MeshTransform t;
    t.scale.setConstant(a.scale);
    apply_mesh_transform(t, mesh);
  }
  check_mesh(mesh, a.out);  // e.g. a scale that overflows float
  const std::filesystem::path out = std::filesystem::absolute(a.out);
  std::filesystem::create_directories(out.parent_path());
  save_mesh(mesh, out, texture);
  Eigen::Vector3f lo = mesh.positions.front(), hi = lo;
  for (const auto& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Eigen::Vector3f size = hi - lo;
  std::cout << "wrote " << a.out << ": " << mesh.positions.size() << " vertices, " << mesh.num_triangles() << " triangles, "
            << std::setprecision(4) << size.x() << " x " << size.y() << " x " << size.z() << " (the file's unit)\n";
  return kExitOk;
}

std::function<int()> setup_mesh_convert(CLI::App& app) {
  auto a = std::make_shared<MeshConvertArgs>();
  CLI::App* sub = app.add_subcommand("mesh-convert", "Convert (and scale) a mesh file to .glb or binary .ply");
  sub->add_option("in", a->in, "input mesh (.glb, .gltf, .obj, .ply, .stl)")->required();
  sub->add_option("out", a->out, "output mesh (.glb or .ply)")->required();
  sub->add_option("--scale", a->scale, "factor applied to every coordinate (1000: m to mm)")->capture_default_str();
  return [a] { return run_mesh_convert(*a); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("mesh-convert", lct::app::setup_mesh_convert);
