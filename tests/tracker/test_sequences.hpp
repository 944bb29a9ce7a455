#pragma once
/// Test sequences for the tracker, rendered here from a scenario and its
/// ground truth (scenarios/ground_truth.hpp) in the contract's layout:
/// scenario.json, calib.yaml, init.json, cam0/, cam1/. The ground truth stays
/// in memory (returned to the test); DIR/gt.json is made a directory and
/// mask0/ holds unreadable PNGs, so a tracker that opened either would fail.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "core/kinematics.hpp"
#include "render/link_models.hpp"
#include "render/renderer.hpp"
#include "scenarios/calib_io.hpp"
#include "scenarios/ground_truth.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"
#include "synth/synthesizer.hpp"
#include "tracker/modality.hpp"
#include "tracker/sequence.hpp"

namespace lct::test {

inline std::filesystem::path scratch(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(LCTRACK_TRACKER_TMP) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p;
}

/// The options of a test's Sequence: DIR, its model (empty: DIR/scenario.json),
/// `threads` decoding threads and two frames ahead; the rest at its defaults.
inline SequenceOptions sequence_options(const std::filesystem::path& dir, int threads = 1,
                                        const std::filesystem::path& model = {}) {
  SequenceOptions o;
  o.dir = dir;
  o.model = model;
  o.prefetch_threads = threads;
  o.prefetch_depth = 2;
  return o;
}

inline Scenario piston_scenario(int width, int height) {
  Scenario sc = load_scenario(std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios/piston/scenario.json");
  for (CameraSpec& c : sc.cameras) {
    const double s = static_cast<double>(width) / c.camera.width;
    c.camera.K(0, 0) *= s;
    c.camera.K(1, 1) *= s;
    c.camera.K(0, 2) = (c.camera.K(0, 2) + 0.5) * s - 0.5;
    c.camera.K(1, 2) = (c.camera.K(1, 2) + 0.5) * s - 0.5;
    c.camera.width = width;
    c.camera.height = height;
  }
  return sc;
}

/// A seed scenario dressed as the benches dress it (clutter, 2 distractors,
/// noise 3: bench/init_from_far.sh) for synth, with `frames` frames of
/// width x height and, when given, the seed.
inline Scenario clutter_scenario(const std::string& name, int frames, int width, int height,
                                 std::optional<std::uint64_t> seed = std::nullopt) {
  Scenario sc = load_scenario(std::filesystem::path(LCTRACK_SOURCE_DIR) / "scenarios" / name / "scenario.json");
  synth::SynthOverrides o;
  o.frames = frames;
  o.width = width;
  o.height = height;
  o.seed = seed;
  o.background = Background::kClutter;
  o.distractors = 2;
  o.noise_sigma = 3.0;
  synth::apply_overrides(sc, o);
  return sc;
}

struct SequenceSpec {
  int frames = 30;
  double noise_sigma = 3.0;  ///< 8-bit grey levels
  /// The state of frame f rendered into the images (default: the ground truth).
  std::function<State(const Scenario&, int)> image_state;
  /// The frame-0 state written to init.json (default: image_state(0)).
  std::function<State(const Scenario&)> init_state;
};

/// `frames` frames of the truth, init.json with the crank `deg` off by hand
/// (the rest of the chain left where it was: the constraints violated).
inline SequenceSpec crank_off_spec(int frames, double deg) {
  SequenceSpec spec;
  spec.frames = frames;
  spec.init_state = [deg](const Scenario& s) {
    State st = ground_truth_state(s, 0);
    st.theta[s.mechanism_model().joint_index("crank")] += deg * M_PI / 180.0;
    return st;
  };
  return spec;
}

/// `frames` frames of the truth whose base, from frame 2 on, moves 2 cm
/// (~12 px at 320×240) per frame to the side: out of view within the run.
inline SequenceSpec leaving_spec(int frames) {
  SequenceSpec spec;
  spec.frames = frames;
  spec.image_state = [](const Scenario& s, int f) {
    State st = ground_truth_state(s, f);
    if (f >= 2) st.T_world_base.translation().x() += 0.02 * (f - 1);
    return st;
  };
  return spec;
}

/// The colour render of the test sequences: a plain background, one light
/// from above the rig.
inline render::RenderRequest colour_request() {
  render::RenderRequest req;
  req.color = true;
  req.ids = false;
  req.depth = false;
  req.background_bgr = cv::Vec3b(150, 135, 120);
  req.lighting.direction_world = Vec3(0.4, 0.8, -0.45).normalized();
  req.lighting.ambient = 0.3;
  return req;
}

/// The geometry buffers the modalities read (link ids, depth, link-local
/// points), no colour, over `roi`.
inline render::RenderRequest geometry_request(const cv::Rect& roi) {
  render::RenderRequest req;
  req.color = false;
  req.ids = true;
  req.depth = true;
  req.points = true;
  req.roi = roi;
  return req;
}

/// `sc`'s link meshes posed at one state, rendered on request into its
/// cameras (the modality tests' geometry buffers).
struct ModelAt {
  ModelAt(const Scenario& sc, const State& state)
      : data(make_chain_data(sc.mechanism)),
        renderer(sc.cameras.at(0).camera.width, sc.cameras.at(0).camera.height) {
    renderer.set_links(render::link_models(sc.mechanism, sc.link_meshes));
    forward_kinematics(sc.mechanism, state, data);
    for (const CameraSpec& c : sc.cameras) cams.push_back(c.camera);
  }
  render::RenderOutput render(int camera, const render::RenderRequest& request) {
    return renderer.render(cams.at(camera), data.T_world_link, request);
  }
  /// What a modality's prepare() and observe() get: `camera` seeing
  /// `image` (and `depth`, if not null), with `r` this state's render.
  CameraView view(int camera, const cv::Mat& image, const render::RenderOutput& r,
                  const cv::Mat* depth = nullptr) const {
    CameraView v;
    v.camera = camera;
    v.pinhole = &cams.at(camera);
    v.image = &image;
    v.depth = depth;
    v.render = &r;
    v.T_world_link = &data.T_world_link;
    return v;
  }

  ChainData data;                    ///< the state's forward kinematics (T_world_link)
  std::vector<PinholeCamera> cams;   ///< the scenario's cameras
  render::Renderer renderer;
};

/// Renders the sequence into dir; returns the states the images show.
inline std::vector<State> write_sequence(const std::filesystem::path& dir, const Scenario& sc,
                                         const SequenceSpec& spec) {
  namespace fs = std::filesystem;
  auto image_state = spec.image_state ? spec.image_state : [](const Scenario& s, int f) { return ground_truth_state(s, f); };
  render::Renderer renderer(sc.cameras[0].camera.width, sc.cameras[0].camera.height);
  renderer.set_links(render::link_models(sc.mechanism, sc.link_meshes));
  const render::RenderRequest req = colour_request();
  std::vector<State> states;
  ChainData data = make_chain_data(sc.mechanism);
  cv::RNG rng(12345);
  for (std::size_t c = 0; c < sc.cameras.size(); ++c) fs::create_directories(dir / ("cam" + std::to_string(c)));
  for (int f = 0; f < spec.frames; ++f) {
    const State s = image_state(sc, f);
    states.push_back(s);
    forward_kinematics(sc.mechanism, s, data);
    for (std::size_t c = 0; c < sc.cameras.size(); ++c) {
      const render::RenderOutput out = renderer.render(sc.cameras[c].camera, data.T_world_link, req);
      cv::Mat noisy;
      out.color.convertTo(noisy, CV_16SC3);
      cv::Mat n(noisy.size(), CV_16SC3);
      rng.fill(n, cv::RNG::NORMAL, 0.0, spec.noise_sigma);
      noisy += n;
      noisy.convertTo(noisy, CV_8UC3);
      char name[32];
      std::snprintf(name, sizeof(name), "%06d.png", f);
      cv::imwrite((dir / ("cam" + std::to_string(c)) / name).string(), noisy);
    }
  }
  write_calib_yaml(calibration_from_scenario(sc), dir / "calib.yaml");
  save_scenario(sc, dir / "scenario.json");
  StateFile init = make_state_file(sc.mechanism);
  init.frames.push_back(make_state_frame(sc.mechanism, spec.init_state ? spec.init_state(sc) : states[0], 0));
  write_state_file(init, dir / "init.json");
  // Ground truth the tracker must not open.
  fs::create_directories(dir / "gt.json");
  fs::create_directories(dir / "mask0");
  std::ofstream(dir / "mask0" / "000000.png") << "not a png";
  return states;
}

inline double wrap_deg(double rad) {
  double d = std::remainder(rad, 2.0 * M_PI) * 180.0 / M_PI;
  return d;
}

}  // namespace lct::test
