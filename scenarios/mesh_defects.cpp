#include "scenarios/mesh_defects.hpp"

#include <cmath>
#include <array>
#include <map>
#include <random>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/gltf_io.hpp"

namespace lct {
namespace {

/// Uniform in [0, 1) from the 53 high bits (portable, unlike std distributions).
double uniform(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// Standard normal by Box-Muller.
double normal(std::mt19937_64& rng) {
  const double u1 = 1.0 - uniform(rng);  // (0, 1]
  const double u2 = uniform(rng);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

Eigen::Vector3f centroid(const TriMesh& m, std::size_t t) {
  return (m.positions[m.indices[3 * t]] + m.positions[m.indices[3 * t + 1]] + m.positions[m.indices[3 * t + 2]]) / 3.0f;
}

/// Bisects the longest edge of every triangle until no edge is longer than
/// `max_edge` (m), so that holes of that radius can be cut from coarse meshes.
TriMesh subdivide(const TriMesh& mesh, float max_edge) {
  TriMesh out;
  out.base_color = mesh.base_color;
  out.positions = mesh.positions;
  out.texcoords = mesh.texcoords;
  std::vector<std::array<std::uint32_t, 3>> stack;
  for (std::size_t t = 0; t < mesh.num_triangles(); ++t) stack.push_back({mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]});
  while (!stack.empty()) {
    const std::array<std::uint32_t, 3> tri = stack.back();
    stack.pop_back();
    int longest = 0;
    float len = 0.0f;
    for (int e = 0; e < 3; ++e) {
      const float l = (out.positions[tri[static_cast<std::size_t>((e + 1) % 3)]] - out.positions[tri[static_cast<std::size_t>(e)]]).norm();
      if (l > len) {
        len = l;
        longest = e;
      }
    }
    if (len <= max_edge) {
      out.indices.insert(out.indices.end(), tri.begin(), tri.end());
      continue;
    }
    const std::uint32_t a = tri[static_cast<std::size_t>(longest)], b = tri[static_cast<std::size_t>((longest + 1) % 3)],
                        c = tri[static_cast<std::size_t>((longest + 2) % 3)];
    out.positions.push_back(0.5f * (out.positions[a] + out.positions[b]));
    if (!out.texcoords.empty()) out.texcoords.push_back(0.5f * (out.texcoords[a] + out.texcoords[b]));
    const auto m = static_cast<std::uint32_t>(out.positions.size() - 1);
    stack.push_back({a, m, c});
    stack.push_back({m, b, c});
  }
  return out;
}

}  // namespace

TriMesh apply_mesh_defects(const TriMesh& clean, const MeshDefectOptions& o, std::uint64_t stream_seed, MeshDefectReport* report) {
  if (o.holes < 0 || o.holes > limits::kMaxMeshHoles || !(o.hole_radius_m >= 0) || !(o.noise_sigma_m >= 0) ||
      !std::isfinite(o.hole_radius_m) || !std::isfinite(o.noise_sigma_m)) {
    throw InputError("mesh defects: expected holes in 0.." + std::to_string(limits::kMaxMeshHoles) +
                     ", hole radius >= 0 m and noise sigma >= 0 m (finite), got " + std::to_string(o.holes) + " holes");
  }
  check_mesh(clean, "mesh defects input");
  std::mt19937_64 rng(stream_seed);
  // Holes need triangles no larger than the hole; the edge is bounded below by
  // 1/200 of the mesh's size to keep the triangle count moderate.
  Eigen::Vector3f lo = clean.positions[0], hi = clean.positions[0];
  for (const auto& p : clean.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const float max_edge = std::max(static_cast<float>(o.hole_radius_m), (hi - lo).norm() / 200.0f);
  const TriMesh mesh = (o.holes > 0 && o.hole_radius_m > 0) ? subdivide(clean, max_edge) : clean;
  const std::size_t nt = mesh.num_triangles();
  // Area-weighted sampling of hole centres.
  std::vector<double> cumulative(nt);
  double total = 0.0;
  for (std::size_t t = 0; t < nt; ++t) {
    const Eigen::Vector3d a = mesh.positions[mesh.indices[3 * t]].cast<double>();
    const Eigen::Vector3d b = mesh.positions[mesh.indices[3 * t + 1]].cast<double>();
    const Eigen::Vector3d c = mesh.positions[mesh.indices[3 * t + 2]].cast<double>();
    total += 0.5 * (b - a).cross(c - a).norm();
    cumulative[t] = total;
  }
  std::vector<Eigen::Vector3f> centers;
  for (int h = 0; h < o.holes && total > 0; ++h) {
    const double pick = uniform(rng) * total;
    const std::size_t t = static_cast<std::size_t>(std::lower_bound(cumulative.begin(), cumulative.end(), pick) - cumulative.begin());
    double u = uniform(rng), v = uniform(rng);
    if (u + v > 1.0) {
      u = 1.0 - u;
      v = 1.0 - v;
    }
    const std::size_t tt = std::min(t, nt - 1);
    const Eigen::Vector3f a = mesh.positions[mesh.indices[3 * tt]], b = mesh.positions[mesh.indices[3 * tt + 1]],
                          c = mesh.positions[mesh.indices[3 * tt + 2]];
    centers.push_back(a + static_cast<float>(u) * (b - a) + static_cast<float>(v) * (c - a));
  }
  const auto min_distance = [&](std::size_t t) {
    float best = std::numeric_limits<float>::infinity();
    for (const auto& p : centers) best = std::min(best, (centroid(mesh, t) - p).norm());
    return best;
  };
  std::vector<std::size_t> kept;
  std::size_t farthest = 0;
  float farthest_d = -1.0f;
  for (std::size_t t = 0; t < nt; ++t) {
    const float d = min_distance(t);
    if (d >= o.hole_radius_m) kept.push_back(t);
    if (d > farthest_d) {
      farthest_d = d;
      farthest = t;
    }
  }
  if (kept.empty()) kept.push_back(farthest);

  // Compact the kept triangles; one noise draw per distinct position.
  TriMesh out;
  out.base_color = mesh.base_color;
  std::vector<std::int64_t> remap(mesh.positions.size(), -1);
  for (std::size_t t : kept)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t i = mesh.indices[3 * t + static_cast<std::size_t>(k)];
      if (remap[i] < 0) {
        remap[i] = static_cast<std::int64_t>(out.positions.size());
        out.positions.push_back(mesh.positions[i]);
        if (!mesh.texcoords.empty()) out.texcoords.push_back(mesh.texcoords[i]);
      }
      out.indices.push_back(static_cast<std::uint32_t>(remap[i]));
    }
  const auto key = [](const Eigen::Vector3f& p) { return std::array<float, 3>{p.x(), p.y(), p.z()}; };
  std::map<std::array<float, 3>, Eigen::Vector3f> offsets;  // ordered: deterministic draw order
  for (const auto& p : out.positions) offsets.emplace(key(p), Eigen::Vector3f::Zero());
  for (auto& [k, off] : offsets) {
    off = Eigen::Vector3f(static_cast<float>(normal(rng)), static_cast<float>(normal(rng)), static_cast<float>(normal(rng))) *
          static_cast<float>(o.noise_sigma_m);
  }
  for (auto& p : out.positions) p += offsets.at(key(p));
  compute_vertex_normals(out);
  if (report) {
    report->hole_centers = centers;
    report->triangles_before = clean.num_triangles();
    report->triangles_subdivided = nt;
    report->triangles_after = out.num_triangles();
  }
  return out;
}

std::vector<MeshDefectReport> write_mesh_defects_variant(const MechanismModel& model, const std::filesystem::path& out,
                                                         const MeshDefectOptions& options) {
  MechanismModel variant = model;
  variant.mechanism.name = model.mechanism.name;
  const std::filesystem::path dir = std::filesystem::absolute(out).parent_path();
  const std::filesystem::path mesh_dir = dir / (out.stem().string() + "_meshes");
  std::vector<MeshDefectReport> reports(model.link_meshes.size());
  std::vector<std::size_t> changed;
  // Every mesh is made (and validated) before the first file is written.
  for (std::size_t k = 0; k < model.link_meshes.size(); ++k) {
    if (model.mechanism.links[k].role != LinkRole::kTracked || model.link_meshes[k].empty()) continue;
    variant.link_meshes[k] = apply_mesh_defects(model.link_meshes[k], options, options.seed + k, &reports[k]);
    changed.push_back(k);
  }
  for (std::size_t k : changed) {
    const std::filesystem::path file = mesh_dir / (model.mechanism.links[k].name + ".glb");
    save_mesh_glb(variant.link_meshes[k], file, k < model.link_textures.size() ? model.link_textures[k] : cv::Mat());
    variant.link_mesh_files[k] = file;
    // The mesh written is in the link frame already: no transform on reading it back.
    if (k < variant.link_mesh_transforms.size()) variant.link_mesh_transforms[k] = MeshTransform{};
  }
  save_mechanism(variant, out);
  return reports;
}

}  // namespace lct
