#include <catch2/catch.hpp>

#include "scenarios/gltf_io.hpp"
#include "scenarios/mesh_defects.hpp"
#include "scenarios/scenario.hpp"
#include "test_util.hpp"

using namespace lct;

TEST_CASE("mesh defects cut holes and are deterministic for a seed", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("piston"));
  const TriMesh& piston = s.link_meshes[3];
  MeshDefectOptions o;
  o.holes = 5;
  o.hole_radius_m = 0.005;
  o.noise_sigma_m = 0.0;
  o.seed = 42;
  MeshDefectReport report;
  const TriMesh a = apply_mesh_defects(piston, o, 42, &report);
  const TriMesh b = apply_mesh_defects(piston, o, 42);
  const TriMesh c = apply_mesh_defects(piston, o, 43);
  CHECK(a.positions == b.positions);
  CHECK(a.indices == b.indices);
  CHECK(a.positions != c.positions);
  REQUIRE(report.hole_centers.size() == 5);
  CHECK(report.triangles_after < report.triangles_subdivided);
  // No triangle is left within the hole radius of a centre.
  for (std::size_t t = 0; t < a.num_triangles(); ++t) {
    const Eigen::Vector3f g = (a.positions[a.indices[3 * t]] + a.positions[a.indices[3 * t + 1]] + a.positions[a.indices[3 * t + 2]]) / 3.0f;
    for (const auto& p : report.hole_centers) CHECK((g - p).norm() >= 0.005f);
  }
  // Every hole centre lies on the clean surface's bounding box.
  Eigen::Vector3f lo = piston.positions[0], hi = lo;
  for (const auto& p : piston.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  for (const auto& p : report.hole_centers) {
    CHECK((p.array() >= lo.array() - 1e-6f).all());
    CHECK((p.array() <= hi.array() + 1e-6f).all());
  }
}

TEST_CASE("mesh defect noise has the requested sigma and opens no cracks", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("piston"));
  const TriMesh& rod = s.link_meshes[2];
  MeshDefectOptions o;
  o.holes = 0;
  o.noise_sigma_m = 0.0003;
  const TriMesh noisy = apply_mesh_defects(rod, o, 7);
  REQUIRE(noisy.indices.size() == rod.indices.size());  // no holes: same triangles, same order
  double sum2 = 0.0;
  for (std::size_t i = 0; i < rod.indices.size(); ++i) {
    sum2 += (noisy.positions[noisy.indices[i]] - rod.positions[rod.indices[i]]).cast<double>().squaredNorm();
  }
  const double rms_per_axis = std::sqrt(sum2 / (3.0 * static_cast<double>(rod.indices.size())));
  CHECK(rms_per_axis == Approx(0.0003).epsilon(0.25));
  // Corners that coincided (vertices split for shading) still coincide.
  for (std::size_t i = 0; i < rod.indices.size(); i += 11)
    for (std::size_t j = 0; j < rod.indices.size(); ++j)
      if (rod.positions[rod.indices[i]] == rod.positions[rod.indices[j]]) {
        CHECK(noisy.positions[noisy.indices[i]] == noisy.positions[noisy.indices[j]]);
      }
}

TEST_CASE("the mesh-defects variant is a loadable mechanism with new meshes for the tracked links only", "[scenarios]") {
  const Scenario s = load_scenario(test::scenario_path("piston"));
  const auto dir = test::scratch("defects_variant");
  MeshDefectOptions o;
  o.seed = 3;
  write_mesh_defects_variant(s.mechanism_model(), dir / "scan.json", o);
  const MechanismModel m = load_mechanism(dir / "scan.json");
  CHECK(m.link_mesh_files[0] == s.link_mesh_files[0]);  // the static block keeps its mesh
  for (int k = 1; k < 4; ++k) {
    CHECK(m.link_mesh_files[static_cast<std::size_t>(k)].parent_path() == (dir / "scan_meshes").lexically_normal());
    CHECK(m.link_meshes[static_cast<std::size_t>(k)].num_triangles() > 0);
  }
  CHECK((m.mechanism.joints[1].xi - s.mechanism.joints[1].xi).norm() == 0.0);
  CHECK_THROWS_AS(apply_mesh_defects(s.link_meshes[1], MeshDefectOptions{-1, 0.0, 0.0, 1}, 1), std::invalid_argument);
}
