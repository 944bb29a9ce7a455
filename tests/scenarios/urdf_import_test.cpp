#include "scenarios/urdf_import.hpp"

#include <catch2/catch.hpp>
#include <random>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/se3.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/scan_formats.hpp"
#include "tests/scenarios/test_util.hpp"

using namespace lct;
using Catch::Matchers::Contains;
namespace fs = std::filesystem;

namespace {

fs::path piston_package() { return test::source_dir() / "scenarios/urdf/lctrack_piston"; }

MechanismModel import_piston(const fs::path& dir, UrdfConversion* conversion = nullptr) {
  UrdfImportOptions options;
  options.extras = piston_package() / "urdf/piston.extras.json";
  const UrdfConversion c = import_urdf(piston_package() / "urdf/piston.urdf", dir / "piston.json", options);
  if (conversion) *conversion = c;
  return load_mechanism(dir / "piston.json");
}

/// The corners of every triangle of every link in the world, at `theta` (the
/// PLY reader joins identical vertices, so vertex lists may differ; the
/// triangles, in file order, do not).
std::vector<Vec3> world_vertices(const MechanismModel& m, const VecX& theta) {
  ChainData data = make_chain_data(m.mechanism);
  State s;
  s.theta = theta;
  forward_kinematics(m.mechanism, s, data);
  std::vector<Vec3> out;
  for (int k = 0; k < m.mechanism.num_links(); ++k) {
    const TriMesh& mesh = m.link_meshes[static_cast<std::size_t>(k)];
    for (const std::uint32_t i : mesh.indices) out.push_back(data.T_world_link[static_cast<std::size_t>(k)] * mesh.positions[i].cast<double>());
  }
  return out;
}

std::string import_error(const std::string& urdf_text, const std::string& extras_text = "") {
  const fs::path dir = test::scratch("urdf_bad");
  test::write_file(dir / "robot.urdf", urdf_text);
  UrdfImportOptions options;
  if (!extras_text.empty()) {
    options.extras = dir / "robot.extras.json";
    test::write_file(options.extras, extras_text);
  }
  try {
    import_urdf(dir / "robot.urdf", dir / "out/robot.json", options);
  } catch (const InputError& e) {
    CHECK_FALSE(fs::exists(dir / "out/robot.json"));
    CHECK_FALSE(fs::exists(dir / "out/robot_meshes"));
    return e.what();
  }
  FAIL("import_urdf accepted the input");
  return {};
}

const char* kTwoLinks = R"(<robot name="r">
  <link name="base"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
  <link name="arm"><visual><geometry><box size="0.2 0.02 0.02"/></geometry></visual></link>
  <joint name="shoulder" type="%TYPE%"><parent link="base"/><child link="arm"/>%EXTRA%</joint>
</robot>)";

std::string two_links(const std::string& type, const std::string& extra = "") {
  std::string s = kTwoLinks;
  s.replace(s.find("%TYPE%"), 6, type);
  s.replace(s.find("%EXTRA%"), 7, extra);
  return s;
}

}  // namespace

TEST_CASE("the hand-written piston URDF imports as the native piston's geometry and kinematics", "[urdf]") {
  const fs::path dir = test::scratch("urdf_piston");
  UrdfConversion c;
  const MechanismModel urdf = import_piston(dir, &c);
  const MechanismModel native = load_mechanism(test::scenario_path("piston"));
  CHECK(c.urdf_links == 6);
  CHECK(c.merged_links == 2);  // bore (on the block) and crank_web (on the crank)
  CHECK(c.joined_meshes.empty());  // every link has one mesh file, referenced in place
  CHECK(c.warnings.empty());
  REQUIRE(urdf.mechanism.num_links() == native.mechanism.num_links());
  REQUIRE(urdf.mechanism.num_joints() == native.mechanism.num_joints());
  for (int k = 0; k < native.mechanism.num_links(); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    CHECK(urdf.mechanism.links[ks].name == native.mechanism.links[ks].name);
    CHECK(urdf.mechanism.links[ks].parent == native.mechanism.links[ks].parent);
    CHECK(urdf.mechanism.links[ks].role == native.mechanism.links[ks].role);
    CHECK((urdf.link_meshes[ks].base_color - native.link_meshes[ks].base_color).norm() < 1e-7);
    CHECK(urdf.link_meshes[ks].num_triangles() == native.link_meshes[ks].num_triangles());
  }
  // The rotated URDF frames are not the native ones, yet the joints' twists are.
  CHECK_FALSE(urdf.mechanism.links[2].T_base_link_zero.isApprox(native.mechanism.links[2].T_base_link_zero, 1e-3));
  for (int j = 0; j < native.mechanism.num_joints(); ++j) {
    const auto js = static_cast<std::size_t>(j);
    CHECK(urdf.mechanism.joints[js].name == native.mechanism.joints[js].name);
    CHECK((urdf.mechanism.joints[js].xi - native.mechanism.joints[js].xi).norm() < 1e-12);
  }
  CHECK(urdf.assembly.driving_joints == native.assembly.driving_joints);
  CHECK((urdf.assembly.guess_gain - native.assembly.guess_gain).norm() == 0.0);
  // Every vertex of every link in the same place, at random configurations
  // (the PLYs are the .glb meshes in mm: float rounding only), and the same
  // constraint residuals (the bore's line, merged into the block, is the
  // native line; the crown carried into the piston's rotated frame).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  ChainData du = make_chain_data(urdf.mechanism), dn = make_chain_data(native.mechanism);
  for (int trial = 0; trial < 8; ++trial) {
    VecX theta(3);
    theta << angle(rng), angle(rng), angle(rng);
    const std::vector<Vec3> a = world_vertices(urdf, theta), b = world_vertices(native, theta);
    REQUIRE(a.size() == b.size());
    double worst = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, (a[i] - b[i]).norm());
    CHECK(worst < 1e-7);  // metres
    State s;
    s.theta = theta;
    forward_kinematics(urdf.mechanism, s, du);
    forward_kinematics(native.mechanism, s, dn);
    VecX ru(constraint_rows(urdf.mechanism)), rn(constraint_rows(native.mechanism));
    constraint_residual(urdf.mechanism, du, ru);
    constraint_residual(native.mechanism, dn, rn);
    CHECK((ru - rn).norm() < 1e-12);
  }
}

TEST_CASE("URDF package:// names are found by --package, ROS_PACKAGE_PATH or the folders above", "[urdf]") {
  const fs::path dir = test::scratch("urdf_packages");
  // A copy of the URDF far from its package, its rod ("../meshes/rod.ply",
  // relative to the URDF) beside it: only an explicit location finds the package.
  fs::create_directories(dir / "urdf");
  fs::create_directories(dir / "meshes");
  fs::copy_file(piston_package() / "urdf/piston.urdf", dir / "urdf/piston.urdf");
  fs::copy_file(piston_package() / "meshes/rod.ply", dir / "meshes/rod.ply");
  UrdfImportOptions options;
  options.extras = piston_package() / "urdf/piston.extras.json";
  try {
    convert_urdf(dir / "urdf/piston.urdf", dir / "out.json", options);
    FAIL("the package was found without being given");
  } catch (const InputError& e) {
    CHECK_THAT(e.what(), Contains("piston.urdf: link 'block': visual[0]: mesh: 'package://lctrack_piston/meshes/block.ply': "
                                  "package 'lctrack_piston' not found (expected --package lctrack_piston=DIR"));
  }
  options.packages["lctrack_piston"] = piston_package();
  CHECK(convert_urdf(dir / "urdf/piston.urdf", dir / "out.json", options).mechanism["links"].size() == 4);
  options.packages.clear();
  options.ros_package_path = "/nonexistent:" + (test::source_dir() / "scenarios/urdf").string();
  CHECK(convert_urdf(dir / "urdf/piston.urdf", dir / "out.json", options).mechanism["links"].size() == 4);
}

TEST_CASE("URDF primitives and several visuals are joined into one mesh written beside the mechanism", "[urdf]") {
  const fs::path dir = test::scratch("urdf_primitives");
  test::write_file(dir / "robot.urdf", R"(<robot name="prims">
    <material name="red"><color rgba="1 0 0 1"/></material>
    <link name="base"><visual><geometry><box size="0.2 0.1 0.05"/></geometry><material name="red"/></visual></link>
    <link name="slider">
      <visual><origin xyz="0 0 0.1"/><geometry><sphere radius="0.03"/></geometry></visual>
      <visual><geometry><cylinder radius="0.01" length="0.2"/></geometry></visual>
    </link>
    <joint name="slide" type="prismatic"><parent link="base"/><child link="slider"/>
      <origin xyz="0 0 0.05"/><axis xyz="1 0 0"/><limit lower="-0.1" upper="0.2" effort="1" velocity="1"/></joint>
  </robot>)");
  const UrdfConversion c = import_urdf(dir / "robot.urdf", dir / "out/robot.json", {});
  REQUIRE(c.joined_meshes.size() == 2);
  const MechanismModel m = load_mechanism(dir / "out/robot.json");
  REQUIRE(m.mechanism.num_joints() == 1);
  CHECK(m.mechanism.joints[0].type == JointType::kPrismatic);
  CHECK(m.mechanism.joints[0].lower == Approx(-0.1));
  CHECK(m.mechanism.joints[0].upper == Approx(0.2));
  CHECK(m.link_mesh_files[1] == fs::absolute(dir / "out/robot_meshes/slider.glb").lexically_normal());
  CHECK((m.link_meshes[0].base_color - Eigen::Vector3f(1, 0, 0)).norm() < 1e-6);
  // The box's extent, and the slider's: cylinder along z to +-0.1, the sphere's top at 0.13.
  const auto extent = [](const TriMesh& mesh) {
    Eigen::Vector3f lo = mesh.positions[0], hi = lo;
    for (const auto& p : mesh.positions) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    return std::make_pair(lo, hi);
  };
  const auto [blo, bhi] = extent(m.link_meshes[0]);
  CHECK(((bhi - blo) - Eigen::Vector3f(0.2f, 0.1f, 0.05f)).norm() < 1e-6);
  const auto [slo, shi] = extent(m.link_meshes[1]);
  CHECK(slo.z() == Approx(-0.1).margin(1e-6));
  CHECK(shi.z() == Approx(0.13).margin(1e-6));
  CHECK(shi.x() == Approx(0.03).margin(1e-6));
}

TEST_CASE("a PLY written by save_mesh_ply reads back exactly", "[urdf][mesh_io]") {
  const fs::path dir = test::scratch("ply_writer");
  const TriMesh crank = load_mesh(test::source_dir() / "scenarios/piston/meshes/crank.glb");
  save_mesh(crank, dir / "CRANK.PLY");
  const TriMesh back = load_mesh(dir / "CRANK.PLY");
  REQUIRE(back.positions.size() == crank.positions.size());
  REQUIRE(back.indices == crank.indices);
  for (std::size_t i = 0; i < crank.positions.size(); ++i) {
    CHECK(back.positions[i] == crank.positions[i]);
    CHECK(back.normals[i] == crank.normals[i]);
  }
  CHECK_THROWS_WITH(save_mesh(crank, dir / "crank.stl"), Contains("crank.stl: cannot write a mesh as '.stl' (expected .glb or .ply)"));
}

TEST_CASE("bad URDFs and extras are refused with the file, the element and what was expected", "[urdf][bad_input]") {
  CHECK_THAT(import_error("<robot name='r'><link name='a'/><joint name='j' type='revolute'/></robot>"),
             Contains("robot.urdf: not a loadable URDF: "));
  CHECK_THAT(import_error("not xml at all"), Contains("robot.urdf: not a loadable URDF: "));
  CHECK_THAT(import_error(two_links("floating")),
             Contains("robot.urdf: joint 'shoulder': type floating (expected revolute, continuous, prismatic or fixed"));
  CHECK_THAT(import_error(two_links("continuous", "<axis xyz='0 0 0'/>")), Contains("robot.urdf: joint 'shoulder': axis: expected a non-zero finite xyz"));
  CHECK_THAT(import_error(R"(<robot name="r"><link name="a"><visual><geometry><mesh filename="missing.stl"/></geometry></visual></link></robot>)"),
             Contains("robot.urdf: link 'a': visual[0]: mesh 'missing.stl': "));
  CHECK_THAT(import_error(R"(<robot name="r"><link name="a"><visual><geometry><mesh filename="http://x/y.stl"/></geometry></visual></link></robot>)"),
             Contains("'http://x/y.stl': unsupported URI scheme (expected package://, file:// or a path relative to the URDF)"));
  CHECK_THAT(import_error(two_links("continuous"), R"({"format": "lctrack-urdf-extras/1", "links": {"elbow": {"role": "hidden"}}})"),
             Contains("robot.extras.json: links.elbow: no link 'elbow' in "));
  CHECK_THAT(import_error(two_links("continuous"), R"({"format": "lctrack-urdf-extras/1", "links": {"arm": {"role": "occluder"}}})"),
             Contains("robot.extras.json: links.arm.role: expected \"tracked\", \"static_occluder\" or \"hidden\", got \"occluder\""));
  CHECK_THAT(import_error(two_links("fixed"), R"({"format": "lctrack-urdf-extras/1", "links": {"arm": {"role": "hidden"}}})"),
             Contains("robot.extras.json: links.arm: link 'arm' is merged into 'base' by a fixed joint (expected its settings on 'base')"));
  CHECK_THAT(import_error(two_links("continuous"), R"({"links": {}})"),
             Contains("robot.extras.json: format: missing required field (expected \"lctrack-urdf-extras/1\")"));
  // Shapes no recursive parser should see: refused by a scan first.
  std::string deep = "<robot name='r'>";
  for (int i = 0; i < 100; ++i) deep += "<a x='>' y=\"<b>\">";
  CHECK_THAT(import_error(deep), Contains("robot.urdf: XML nested more than 64 elements deep"));
  std::string many = "<robot name='r'><!-- <a><a><a> --><![CDATA[<a><a>]]>";
  for (int i = 0; i < 5000; ++i) many += "<link name='l" + std::to_string(i) + "'/>";
  CHECK_THAT(import_error(many + "</robot>"), Contains("robot.urdf: more than 4096 <link> elements"));
  std::string joints = "<robot name='r'><link name='a'/>";
  for (int i = 0; i < 5000; ++i) joints += "<joint name='j" + std::to_string(i) + "' type='fixed'><parent link='p" + std::to_string(i) + "'/><child link='c" + std::to_string(i) + "'/></joint>";
  CHECK_THAT(import_error(joints + "</robot>"), Contains("robot.urdf: more than 4096 <joint> elements"));
  std::string flat = "<?xml version='1.0'?><robot name='r'>";  // many siblings are no depth
  for (int i = 0; i < 200; ++i) flat += "<material name='m" + std::to_string(i) + "'><color rgba='1 0 0 1'/></material>";
  CHECK_THAT(import_error(flat + "</robot>"), Contains("robot.urdf: not a loadable URDF: "));
  // TinyXML walks past the end of text that stops inside a UTF-8 sequence (fuzz_urdf): UTF-8 only.
  CHECK_THAT(import_error("<robot name='r'><link name=\"a\xf2"), Contains("robot.urdf: byte 29: not UTF-8 text (expected a URDF in UTF-8, without NUL bytes)"));
  CHECK_THAT(import_error(std::string("<robot name='r'>\0</robot>", 25)), Contains("robot.urdf: byte 16: not UTF-8 text"));
  // A processing instruction ends at its first '>' (as TinyXML ends it): no hiding tags behind "?>".
  std::string hidden = "<robot name='r'><?x>";
  for (int i = 0; i < 100; ++i) hidden += "<a>";
  CHECK_THAT(import_error(hidden + "?></robot>"), Contains("robot.urdf: XML nested more than 64 elements deep"));
  // Trees only: urdfdom accepts a link under two joints, or under itself.
  CHECK_THAT(import_error(R"(<robot name="r"><link name="r"/><link name="b"/><link name="c"/>
    <joint name="j0" type="fixed"><parent link="r"/><child link="c"/></joint>
    <joint name="j1" type="fixed"><parent link="r"/><child link="b"/></joint>
    <joint name="j2" type="continuous"><parent link="c"/><child link="b"/></joint></robot>)"),
             Contains("robot.urdf: link 'b' is the child of joints 'j1' and 'j2' (expected one tree of links"));
  CHECK_THAT(import_error(R"(<robot name="r"><link name="r"/><link name="b"/>
    <joint name="j1" type="fixed"><parent link="r"/><child link="b"/></joint>
    <joint name="j2" type="fixed"><parent link="b"/><child link="b"/></joint></robot>)"),
             Contains("robot.urdf: joint 'j2': link 'b' is its own parent"));
  CHECK_THAT(import_error(R"(<robot name="r"><link name="r"/><link name="a"/><link name="b"/>
    <joint name="j1" type="continuous"><parent link="a"/><child link="b"/></joint>
    <joint name="j2" type="continuous"><parent link="b"/><child link="a"/></joint></robot>)"),
             Contains("robot.urdf: the joints above link 'a' form a loop"));
  // Origins finite one by one, their product not.
  CHECK_THAT(import_error(R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="j1" type="fixed"><parent link="a"/><child link="b"/><origin xyz="1e308 0 0"/></joint>
    <joint name="j2" type="continuous"><parent link="b"/><child link="c"/><origin xyz="1e308 0 0"/></joint></robot>)"),
             Contains("robot.urdf: joint 'j2': origin: the link's pose in the root's frame overflows"));
  // Constraint errors come from the mechanism parser, named as in the extras file.
  CHECK_THAT(import_error(two_links("continuous"), R"({"format": "lctrack-urdf-extras/1", "constraints": [
               {"type": "point_on_point", "link": "arm", "point_m": [0, 0, 0], "other": {"link": "hand", "point_m": [0, 0, 0]}}]})"),
             Contains("robot.extras.json: constraints[0].other.link: unknown link 'hand' (expected one of: base, arm)"));
  CHECK_THAT(import_error(two_links("continuous"), R"({"format": "lctrack-urdf-extras/1", "assembly": {"driving_joints": ["elbow"]}})"),
             Contains("robot.extras.json: assembly.driving_joints[0]: unknown joint 'elbow' (expected one of: shoulder)"));
}

TEST_CASE("URDF import warns about what it cannot carry over", "[urdf]") {
  const fs::path dir = test::scratch("urdf_warnings");
  test::write_file(dir / "robot.urdf", R"(<robot name="r">
    <link name="base"><visual><geometry><box size="0.1 0.1 0.1"/></geometry></visual></link>
    <link name="arm/1"><visual><geometry><box size="0.2 0.02 0.02"/></geometry></visual></link>
    <link name="arm2"><visual><geometry><box size="0.2 0.02 0.02"/></geometry></visual></link>
    <joint name="a" type="revolute"><parent link="base"/><child link="arm/1"/><limit effort="1" velocity="1"/></joint>
    <joint name="b" type="revolute"><parent link="base"/><child link="arm2"/><limit effort="1" velocity="1"/>
      <mimic joint="a" multiplier="2"/></joint>
  </robot>)");
  const UrdfConversion c = import_urdf(dir / "robot.urdf", dir / "robot.json", {});
  std::string all;
  for (const auto& w : c.warnings) all += w + "\n";
  CHECK_THAT(all, Contains("robot.urdf: link 'arm/1' is named 'arm_1' in the mechanism"));
  CHECK_THAT(all, Contains("robot.urdf: joint 'a': limit lower = upper = 0 (not given?): imported without limits"));
  CHECK_THAT(all, Contains("robot.urdf: joint 'b': mimics 'a': imported as an independent joint"));
  const MechanismModel m = load_mechanism(dir / "robot.json");
  CHECK(m.link_index("arm_1") == 1);
  CHECK(m.link_index("arm2") == 2);  // file order kept
}

TEST_CASE("a failed re-import leaves the earlier import's mechanism and joined meshes as they were", "[urdf]") {
  const fs::path dir = test::scratch("urdf_reimport");
  test::write_file(dir / "robot.urdf", two_links("continuous"));
  import_urdf(dir / "robot.urdf", dir / "out/robot.json", {});
  const std::string before = test::read_file(dir / "out/robot.json");
  const std::string mesh_before = test::read_file(dir / "out/robot_meshes/arm.glb");
  UrdfImportOptions options;
  options.extras = dir / "bad.extras.json";
  test::write_file(options.extras, R"({"format": "lctrack-urdf-extras/1", "constraints": [
    {"type": "point_on_point", "link": "arm", "point_m": [0, 0, 0], "other": {"link": "hand", "point_m": [0, 0, 0]}}]})");
  // A different box, so that a write of the new mesh would show.
  std::string bigger = two_links("continuous");
  bigger.replace(bigger.find("0.2 0.02 0.02"), 13, "0.4 0.04 0.04");
  test::write_file(dir / "robot.urdf", bigger);
  CHECK_THROWS_WITH(import_urdf(dir / "robot.urdf", dir / "out/robot.json", options), Contains("unknown link 'hand'"));
  CHECK(test::read_file(dir / "out/robot.json") == before);
  CHECK(test::read_file(dir / "out/robot_meshes/arm.glb") == mesh_before);
  std::size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir / "out")) ++entries;
  CHECK(entries == 2);  // robot.json and robot_meshes/: no staging folder left
  const MechanismModel m = load_mechanism(dir / "out/robot.json");
  CHECK(m.mechanism.num_links() == 2);
}
