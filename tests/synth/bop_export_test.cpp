// `export-bop` (synth/bop_export.hpp) checked independently of the code
// that wrote it: the exported PLY models (read by a PLY parser of this test),
// poses and cam_K are rasterised by a CPU z-buffer here, and its silhouettes,
// visible masks and pixel counts are compared with mask/, mask_visib/ and
// scene_gt_info.json; depth against the z-buffer's Z; models_info against a
// brute-force diameter; the articulation against gt.json; object ids across
// exports into one dataset.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/error.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"
#include "synth/bop_export.hpp"
#include "synth/synthesizer.hpp"
#include "tests/synth/synth_test_util.hpp"

namespace lct {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

json read_json(const fs::path& p) {
  std::ifstream in(p);
  REQUIRE(in.good());
  return json::parse(in);
}

/// A PLY model as this test reads it: positions in mm, faces.
struct Ply {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  std::vector<std::array<int, 3>> rgb;
  bool has_normals = false;
};

/// Binary little-endian PLY with float/uchar vertex properties and a
/// uchar-counted int face list: what BOP tools read.
Ply read_ply(const fs::path& p) {
  const std::string bytes = test::bytes_of(p);
  const std::size_t end = bytes.find("end_header\n");
  REQUIRE(end != std::string::npos);
  std::istringstream header(bytes.substr(0, end));
  std::string line, element;
  std::size_t nv = 0, nf = 0;
  std::vector<std::pair<std::string, std::string>> props;  // type, name
  REQUIRE(std::getline(header, line));
  REQUIRE(line == "ply");
  while (std::getline(header, line)) {
    std::istringstream w(line);
    std::string k;
    w >> k;
    if (k == "format") {
      std::string fmt;
      w >> fmt;
      REQUIRE(fmt == "binary_little_endian");
    } else if (k == "element") {
      std::size_t n;
      w >> element >> n;
      (element == "vertex" ? nv : nf) = n;
    } else if (k == "property" && element == "vertex") {
      std::string type, name;
      w >> type >> name;
      props.emplace_back(type, name);
    } else if (k == "property") {
      std::string list, ct, it, name;
      w >> list >> ct >> it >> name;
      REQUIRE((list == "list" && ct == "uchar" && it == "int" && name == "vertex_indices"));
    }
  }
  Ply ply;
  const char* q = bytes.data() + end + std::strlen("end_header\n");
  for (std::size_t i = 0; i < nv; ++i) {
    Eigen::Vector3d pos;
    std::array<int, 3> c{0, 0, 0};
    for (const auto& [type, name] : props) {
      double value = 0;
      if (type == "float") {
        float x;
        std::memcpy(&x, q, 4);
        q += 4;
        value = x;
      } else {
        REQUIRE(type == "uchar");
        value = static_cast<unsigned char>(*q++);
      }
      if (name == "x") pos.x() = value;
      if (name == "y") pos.y() = value;
      if (name == "z") pos.z() = value;
      if (name == "nx") ply.has_normals = true;
      if (name == "red") c[0] = static_cast<int>(value);
      if (name == "green") c[1] = static_cast<int>(value);
      if (name == "blue") c[2] = static_cast<int>(value);
    }
    ply.v.push_back(pos);
    ply.rgb.push_back(c);
  }
  for (std::size_t i = 0; i < nf; ++i) {
    REQUIRE(static_cast<unsigned char>(*q++) == 3);
    std::array<int, 3> t;
    std::memcpy(t.data(), q, 12);
    q += 12;
    ply.f.push_back(t);
  }
  REQUIRE(q == bytes.data() + bytes.size());
  return ply;
}

Eigen::Matrix3d mat3(const json& a) {
  Eigen::Matrix3d m;
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) = a[static_cast<std::size_t>(i)].get<double>();
  return m;
}
Eigen::Vector3d vec3(const json& a) { return {a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; }

/// One object rasterised over the BOP toolkit's 3W x 3H canvas: per pixel
/// its nearest Z (mm, 0 = not covered) and whether the pixel centre lies
/// within `kEdge` px of a triangle edge (the GPU's 1/256-pixel vertex snap
/// may decide such a pixel either way).
struct Raster {
  int W, H;
  cv::Mat z;          ///< CV_64F, 3H x 3W
  cv::Mat ambiguous;  ///< CV_8U: near an edge and not well inside another triangle
  /// CV_8U: a triangle whose edge passes within kEdge px of the centre lies
  /// nearer than every triangle that covers it for certain, so the GPU may
  /// show either (a crack where two triangles meet without sharing an edge).
  cv::Mat depth_ambiguous;
};
constexpr double kEdge = 0.02;

Raster rasterise(const Ply& ply, const Eigen::Matrix3d& K, const Eigen::Matrix3d& R, const Eigen::Vector3d& t, int W, int H) {
  Raster r{W, H, cv::Mat::zeros(3 * H, 3 * W, CV_64F), cv::Mat::zeros(3 * H, 3 * W, CV_8U), cv::Mat()};
  cv::Mat near = cv::Mat::zeros(3 * H, 3 * W, CV_8U), certain = cv::Mat::zeros(3 * H, 3 * W, CV_8U);
  const double inf = std::numeric_limits<double>::infinity();
  cv::Mat z_certain(3 * H, 3 * W, CV_64F, cv::Scalar(inf)), z_near(3 * H, 3 * W, CV_64F, cv::Scalar(inf));
  std::vector<Eigen::Vector3d> s(ply.v.size());  // u, v (canvas), z
  for (std::size_t i = 0; i < ply.v.size(); ++i) {
    const Eigen::Vector3d c = R * ply.v[i] + t;
    REQUIRE(c.z() > 0);
    s[i] = {K(0, 0) * c.x() / c.z() + K(0, 2) + W, K(1, 1) * c.y() / c.z() + K(1, 2) + H, c.z()};
  }
  for (const auto& f : ply.f) {
    const Eigen::Vector3d &a = s[static_cast<std::size_t>(f[0])], &b = s[static_cast<std::size_t>(f[1])],
                          &c = s[static_cast<std::size_t>(f[2])];
    const double area = (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))) - 1);
    const int x1 = std::min(3 * W - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))) + 1);
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))) - 1);
    const int y1 = std::min(3 * H - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))) + 1);
    const Eigen::Vector3d* p[3] = {&a, &b, &c};
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        double l[3], dist = std::numeric_limits<double>::infinity();
        for (int e = 0; e < 3; ++e) {
          const Eigen::Vector3d& p0 = *p[(e + 1) % 3];
          const Eigen::Vector3d& p1 = *p[(e + 2) % 3];
          const double ex = p1.x() - p0.x(), ey = p1.y() - p0.y();
          const double cross = ex * (y - p0.y()) - ey * (x - p0.x());
          l[e] = cross / area;
          dist = std::min(dist, std::abs(cross) / std::hypot(ex, ey));
        }
        const bool inside = l[0] >= 0 && l[1] >= 0 && l[2] >= 0;
        if (!inside && dist >= kEdge) continue;
        const double z = 1.0 / (l[0] / a.z() + l[1] / b.z() + l[2] / c.z());  // perspective-correct
        if (dist < kEdge) {
          near.at<std::uint8_t>(y, x) = 1;
          z_near.at<double>(y, x) = std::min(z_near.at<double>(y, x), z);
        }
        if (!inside) continue;
        if (dist >= kEdge) {
          certain.at<std::uint8_t>(y, x) = 1;
          z_certain.at<double>(y, x) = std::min(z_certain.at<double>(y, x), z);
        }
        double& zz = r.z.at<double>(y, x);
        if (zz == 0 || z < zz) zz = z;
      }
    }
  }
  r.ambiguous = near & (certain == 0);
  r.depth_ambiguous = (z_near < z_certain) & 1;
  return r;
}

/// The scenario of these tests: the seed piston at 320x240 on a plain
/// background without distractors or occluder, `frames` frames; camera 0's
/// principal point moved by `cx_shift` pixels (to cut the mechanism at the
/// image's edge).
Scenario test_scenario(int frames, double cx_shift) {
  Scenario sc = load_scenario(test::kPistonScenario);
  synth::SynthOverrides o;
  o.frames = frames;
  o.width = 320;
  o.height = 240;
  o.background = Background::kPlain;
  o.distractors = 0;
  o.occluder = false;
  synth::apply_overrides(sc, o);
  sc.cameras[0].camera.K(0, 2) += cx_shift;
  return sc;
}

fs::path write_sequence(const Scenario& sc, const std::string& name) {
  const fs::path dir = test::scratch("bop", name);
  synth::SynthOptions so;
  so.out = dir;
  synth::synthesize(sc, so);
  return dir;
}

/// The export options of these tests: `seq` into the dataset
/// LCTRACK_TEST_TMP/bop/<dataset> (emptied), scenes from `scene_id`.
synth::BopExportOptions export_options(const fs::path& seq, const std::string& dataset, int scene_id = 1) {
  synth::BopExportOptions opt;
  opt.sequence = seq;
  opt.dataset = test::scratch("bop", dataset);
  opt.scene_id = scene_id;
  opt.threads = 2;
  return opt;
}

TEST_CASE("export-bop: masks, visibility and counts agree with a CPU z-buffer over the exported models", "[bop]") {
  // Camera 0 sees the mechanism cut by the image's right edge (truncated
  // silhouettes), camera 1 whole.
  const Scenario sc = test_scenario(3, 140.0);
  const fs::path seq = write_sequence(sc, "seq_a");
  const synth::BopExportOptions opt = export_options(seq, "ds_a", 5);
  const fs::path ds = opt.dataset;
  const synth::BopExportSummary sum = synth::export_bop(opt);
  CHECK(sum.scenes == 2);
  CHECK(sum.obj_ids == std::vector<int>{1, 2, 3, 4});
  CHECK(sum.depth_rendered);

  // Models: ids, PLY contents, models_info against brute force.
  const json info = read_json(ds / "models/models_info.json");
  std::map<int, Ply> models;
  for (int id : sum.obj_ids) {
    char name[32];
    std::snprintf(name, sizeof name, "obj_%06d.ply", id);
    models[id] = read_ply(ds / "models" / name);
    const Ply& m = models[id];
    CHECK(m.has_normals);
    double d = 0;
    Eigen::Vector3d lo = m.v[0], hi = m.v[0];
    for (std::size_t i = 0; i < m.v.size(); ++i) {
      lo = lo.cwiseMin(m.v[i]);
      hi = hi.cwiseMax(m.v[i]);
      for (std::size_t j = i + 1; j < m.v.size(); ++j) d = std::max(d, (m.v[i] - m.v[j]).norm());
    }
    const json& e = info[std::to_string(id)];
    CHECK(e["diameter"].get<double>() == Approx(d).epsilon(1e-12));
    CHECK(e["min_x"].get<double>() == Approx(lo.x()).margin(1e-9));
    CHECK(e["size_z"].get<double>() == Approx(hi.z() - lo.z()).margin(1e-9));
    // BOP's convention: the model's origin is its bounding box's centre.
    CHECK((lo + hi).norm() < 1e-3);
  }

  const StateFile gt = read_state_file(seq / "gt.json");
  std::int64_t checked_pixels = 0, ambiguous_mismatch = 0, truncated = 0, visible_pixels = 0, depth_checked = 0;
  for (int c = 0; c < 2; ++c) {
    char scene_name[16];
    std::snprintf(scene_name, sizeof scene_name, "%06d", 5 + c);
    const fs::path scene = ds / "test" / scene_name;
    const json cam = read_json(scene / "scene_camera.json");
    const json sgt = read_json(scene / "scene_gt.json");
    const json sinfo = read_json(scene / "scene_gt_info.json");
    const json joints = read_json(scene / "scene_joints.json");
    const int W = sc.cameras[static_cast<std::size_t>(c)].camera.width, H = sc.cameras[static_cast<std::size_t>(c)].camera.height;
    for (int f = 0; f < 3; ++f) {
      const std::string key = std::to_string(f);
      const Eigen::Matrix3d K = mat3(cam[key]["cam_K"]);
      CHECK((K - sc.cameras[static_cast<std::size_t>(c)].camera.K).norm() < 1e-12);
      const double depth_scale = cam[key]["depth_scale"].get<double>();
      // World-to-camera pose in mm.
      const SE3& Tcw = sc.cameras[static_cast<std::size_t>(c)].camera.T_cam_world;
      CHECK((mat3(cam[key]["cam_R_w2c"]) - Tcw.linear()).norm() < 1e-12);
      CHECK((vec3(cam[key]["cam_t_w2c"]) - 1000.0 * Tcw.translation()).norm() < 1e-9);
      // rgb is camN/ as synth wrote it.
      char im[16];
      std::snprintf(im, sizeof im, "%06d.png", f);
      CHECK(test::bytes_of(scene / "rgb" / im) == test::bytes_of(seq / ("cam" + std::to_string(c)) / im));
      const cv::Mat depth = cv::imread((scene / "depth" / im).string(), cv::IMREAD_UNCHANGED);
      REQUIRE(depth.type() == CV_16UC1);

      // Articulation: the frame's joints as gt.json has them.
      const json& jf = joints["images"][key];
      for (std::size_t q = 0; q < gt.joints.size(); ++q)
        CHECK(jf["joints"][q].get<double>() == gt.frames[static_cast<std::size_t>(f)].joints[static_cast<Eigen::Index>(q)]);

      std::vector<Raster> rasters;
      const std::size_t n = sgt[key].size();
      REQUIRE(n == 4);
      for (std::size_t g = 0; g < n; ++g) {
        const json& inst = sgt[key][g];
        rasters.push_back(rasterise(models[inst["obj_id"].get<int>()], K, mat3(inst["cam_R_m2c"]), vec3(inst["cam_t_m2c"]), W, H));
      }
      for (std::size_t g = 0; g < n; ++g) {
        const Raster& r = rasters[g];
        char mname[32];
        std::snprintf(mname, sizeof mname, "%06d_%06zu.png", f, g);
        const cv::Mat mask = cv::imread((scene / "mask" / mname).string(), cv::IMREAD_UNCHANGED);
        const cv::Mat visib = cv::imread((scene / "mask_visib" / mname).string(), cv::IMREAD_UNCHANGED);
        REQUIRE(mask.type() == CV_8UC1);
        REQUIRE(visib.type() == CV_8UC1);
        std::int64_t all = 0, amb_all = 0;
        for (int y = 0; y < 3 * H; ++y)
          for (int x = 0; x < 3 * W; ++x) {
            const bool cov = r.z.at<double>(y, x) > 0;
            all += cov;
            amb_all += r.ambiguous.at<std::uint8_t>(y, x);
            if (cov && (x < W || x >= 2 * W || y < H || y >= 2 * H)) ++truncated;
          }
        std::int64_t visib_count = 0, valid = 0;
        for (int y = 0; y < H; ++y) {
          for (int x = 0; x < W; ++x) {
            const double z = r.z.at<double>(y + H, x + W);
            const bool amb = r.ambiguous.at<std::uint8_t>(y + H, x + W) != 0;
            // Visible: nearest of all objects (a depth tie within 0.01 mm is ambiguous).
            bool nearest = z > 0, tie = false;
            for (std::size_t h = 0; h < n && z > 0; ++h) {
              if (h == g) continue;
              const double zh = rasters[h].z.at<double>(y + H, x + W);
              if (zh > 0 && zh < z - 0.01) nearest = false;
              if (zh > 0 && std::abs(zh - z) <= 0.01) tie = true;
              if (rasters[h].ambiguous.at<std::uint8_t>(y + H, x + W)) tie = true;  // h may cover it, or not
            }
            const bool m = mask.at<std::uint8_t>(y, x) == 255, v = visib.at<std::uint8_t>(y, x) == 255;
            REQUIRE((mask.at<std::uint8_t>(y, x) == 0 || m));
            visib_count += v;
            valid += m && depth.at<std::uint16_t>(y, x) > 0;
            ++checked_pixels;
            if (m != (z > 0)) {
              ++ambiguous_mismatch;
              REQUIRE(amb);  // only where the edge is within kEdge px
            }
            if (v != nearest && !amb && !tie) {
              FAIL("mask_visib " << mname << " (" << x << ", " << y << "): export " << v << ", z-buffer " << nearest);
            }
            // Depth: the nearest surface's Z, quantised to depth_scale.
            visible_pixels += v;
            if (v && !amb && !tie && !r.depth_ambiguous.at<std::uint8_t>(y + H, x + W)) {
              ++depth_checked;
              INFO("depth " << im << " camera " << c << " (" << x << ", " << y << ") object " << g << " export " << depth.at<std::uint16_t>(y, x) * depth_scale << " cpu " << z);
              CHECK(std::abs(depth.at<std::uint16_t>(y, x) * depth_scale - z) <= 0.5 * depth_scale + 1e-3);
            }
          }
        }
        const json& e = sinfo[key][g];
        CHECK(e["px_count_visib"].get<std::int64_t>() == visib_count);
        CHECK(e["px_count_valid"].get<std::int64_t>() == valid);
        CHECK(std::abs(e["px_count_all"].get<std::int64_t>() - all) <= amb_all);
        CHECK(e["visib_fract"].get<double>() ==
              Approx(static_cast<double>(visib_count) / static_cast<double>(e["px_count_all"].get<std::int64_t>())));
        if (visib_count > 0) {
          const cv::Rect b = cv::boundingRect(visib);
          CHECK(e["bbox_visib"] == json::array({b.x, b.y, b.width - 1, b.height - 1}));
        } else {
          CHECK(e["bbox_visib"] == json::array({-1, -1, -1, -1}));
        }
      }
    }
  }
  // The test saw truncated silhouettes (camera 0) and compared every pixel.
  CHECK(truncated > 100);
  CHECK(checked_pixels == 2 * 3 * 4 * 320 * 240);
  INFO("silhouette pixels decided by the edge snap: " << ambiguous_mismatch);
  CHECK(ambiguous_mismatch < checked_pixels / 10000);
  // Depth was compared at most visible pixels: not where an edge, a crack
  // (two triangles meeting without sharing an edge) or a touching link
  // (within 0.01 mm) may decide the pixel either way (93 % compared here).
  INFO("visible pixels " << visible_pixels << ", depth compared at " << depth_checked);
  CHECK(depth_checked > visible_pixels * 9 / 10);
}

TEST_CASE("export-bop: the mechanism in scene_joints.json loads, and its meshes are the links' own", "[bop]") {
  const Scenario sc = test_scenario(2, 0.0);
  const synth::BopExportOptions opt = export_options(write_sequence(sc, "seq_mech"), "ds_mech");
  const fs::path ds = opt.dataset;
  synth::export_bop(opt);
  const fs::path scene = ds / "test" / "000001";
  const json joints = read_json(scene / "scene_joints.json");
  std::ofstream(scene / "mechanism.json") << joints["mechanism"].dump();
  const MechanismModel m = load_mechanism(scene / "mechanism.json");
  REQUIRE(m.link_meshes.size() == sc.link_meshes.size());
  for (std::size_t k = 0; k < m.link_meshes.size(); ++k) {
    // Triangle by triangle (the reader joins identical vertices, so the
    // vertex lists differ in length).
    const TriMesh &a = m.link_meshes[k], &b = sc.link_meshes[k];
    REQUIRE(a.indices.size() == b.indices.size());
    double err = 0;
    for (std::size_t i = 0; i < a.indices.size(); ++i)
      err = std::max(err, static_cast<double>((a.positions[a.indices[i]] - b.positions[b.indices[i]]).norm()));
    CHECK(err < 1e-6);  // metres: the float mm of the PLY
    // T_link_model is the model origin: the mesh's bounding-box centre.
    CHECK(joints["links"][k]["obj_id"].get<int>() == static_cast<int>(k) + 1);
  }
}

TEST_CASE("export-bop: object ids stay across exports, scenes are not overwritten, another model is refused", "[bop]") {
  const Scenario sc = test_scenario(2, 0.0);
  synth::BopExportOptions opt = export_options(write_sequence(sc, "seq_ids"), "ds_ids");
  const fs::path ds = opt.dataset;
  CHECK(synth::export_bop(opt).new_objects == 4);
  const std::string scene_gt = test::bytes_of(ds / "test/000001/scene_gt.json");
  // The same scene again: refused, and left as it was.
  CHECK_THROWS_WITH(synth::export_bop(opt), Catch::Contains("000001: exists") && Catch::Contains("--force"));
  CHECK(test::bytes_of(ds / "test/000001/scene_gt.json") == scene_gt);
  // Another sequence of the mechanism (another seed) into scenes 3, 4: the same ids, no new model.
  Scenario sc2 = sc;
  sc2.scene.seed = 7;
  opt.sequence = write_sequence(sc2, "seq_ids2");
  opt.scene_id = 3;
  const synth::BopExportSummary second = synth::export_bop(opt);
  CHECK(second.new_objects == 0);
  CHECK(second.obj_ids == std::vector<int>{1, 2, 3, 4});
  CHECK(fs::is_directory(ds / "test/000004/mask_visib"));
  // --force replaces a scene.
  opt.scene_id = 1;
  opt.force = true;
  CHECK_NOTHROW(synth::export_bop(opt));
  // The same mechanism name with another colour: another model, refused by
  // name. Link 0 is renamed, a new object ahead of the refused one: the
  // refusal comes before any model is written, so no obj_000005.ply.
  Scenario sc3 = sc;
  sc3.link_meshes[1].base_color = {0.9f, 0.1f, 0.1f};
  sc3.link_color_given[1] = true;
  sc3.mechanism.links[0].name += "_v2";
  opt.sequence = write_sequence(sc3, "seq_ids3");
  opt.scene_id = 10;
  opt.force = false;
  CHECK_THROWS_WITH(synth::export_bop(opt), Catch::Contains("lctrack_objects.json") && Catch::Contains("link 'crank'"));
  CHECK_FALSE(fs::exists(ds / "test/000010"));
  CHECK_FALSE(fs::exists(ds / "models/obj_000005.ply"));
  CHECK(read_json(ds / "lctrack_objects.json")["objects"].size() == 4);
  // Nothing half-written is left: no temporary scene folder.
  for (const auto& e : fs::directory_iterator(ds / "test")) CHECK(e.path().filename().string()[0] != '.');
}

TEST_CASE("export-bop: a sequence BOP cannot hold is refused naming why", "[bop]") {
  Scenario sc = test_scenario(1, 0.0);
  sc.cameras[1].distortion = {-0.1, 0.0, 0.0, 0.0, 0.0};
  const fs::path seq = write_sequence(sc, "seq_dist");
  synth::BopExportOptions opt = export_options(seq, "ds_bad");
  CHECK_THROWS_AS(synth::export_bop(opt), InputError);
  CHECK_THROWS_WITH(synth::export_bop(opt), Catch::Contains("cameras[1].distortion") && Catch::Contains("pinholes"));
  opt.split = "models_x";
  CHECK_THROWS_WITH(synth::export_bop(opt), Catch::Contains("--split"));
  CHECK_FALSE(fs::exists(opt.dataset));
  opt.split = "test";
  // A frame missing from a sequence without a manifest: exit 2 naming the
  // file, before the dataset is made.
  sc.cameras[1].distortion = {0.0, 0.0, 0.0, 0.0, 0.0};
  const fs::path seq2 = write_sequence(sc, "seq_missing");
  fs::remove(seq2 / "manifest.json");
  fs::remove(seq2 / "cam1" / "000000.png");
  opt.sequence = seq2;
  CHECK_THROWS_AS(synth::export_bop(opt), InputError);
  CHECK_THROWS_WITH(synth::export_bop(opt), Catch::Contains("cam1/000000.png: missing"));
  CHECK_FALSE(fs::exists(opt.dataset));
  fs::remove(seq / "gt.json");
  opt.sequence = seq;
  CHECK_THROWS_WITH(synth::export_bop(opt), Catch::Contains("no gt.json"));
}

}  // namespace
}  // namespace lct
