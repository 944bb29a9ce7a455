#pragma once
/// "Laser scan" defects for tracking models (paper fig. 8): holes (the
/// triangles within a radius of random surface points removed) and Gaussian
/// vertex noise. Deterministic for a seed (on one machine and build).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "core/mesh.hpp"
#include "scenarios/mechanism_io.hpp"

namespace lct {

struct MeshDefectOptions {
  int holes = 6;                  ///< hole centres per tracked mesh, sampled uniformly over the surface area
  double hole_radius_m = 0.004;   ///< a triangle whose centroid is closer than this to a centre is removed
  double noise_sigma_m = 0.0002;  ///< σ of the Gaussian displacement of each vertex position, per axis
  std::uint64_t seed = 1;
};

struct MeshDefectReport {
  std::vector<Eigen::Vector3f> hole_centers;  ///< in the mesh frame, m
  std::size_t triangles_before = 0;      ///< of the clean mesh
  std::size_t triangles_subdivided = 0;  ///< after subdividing to edges no longer than the hole radius
  std::size_t triangles_after = 0;
};

/// Applies holes then noise to one mesh, drawing from `stream_seed`. Coarse
/// triangles are first bisected down to edges of about the hole radius so the
/// holes are round. Vertices
/// at the same position (split for flat shading) move together, so noise
/// opens no cracks; normals are recomputed. Throws InputError on negative
/// options; never returns an empty mesh (when the holes would remove every
/// triangle, the one farthest from all centres is kept).
TriMesh apply_mesh_defects(const TriMesh& mesh, const MeshDefectOptions& options, std::uint64_t stream_seed,
                           MeshDefectReport* report = nullptr);

/// The variant of a mechanism whose TRACKED links' meshes have defects, written
/// as a mechanism file at `out` with the new meshes in "<out stem>_meshes/"
/// beside it (other links keep their mesh files). Link k uses the stream
/// seed + k. Returns the per-link reports (empty reports for untouched links).
std::vector<MeshDefectReport> write_mesh_defects_variant(const MechanismModel& model, const std::filesystem::path& out,
                                                         const MeshDefectOptions& options);

}  // namespace lct
