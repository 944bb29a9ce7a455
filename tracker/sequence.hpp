#pragma once
/// Sequence reader of the tracker: a sequence directory (DESIGN.md
/// "Contract": calib.yaml or OpenCV stereo_calib intrinsics.yml +
/// extrinsics.yml, init.json, scenario.json or a `--model` file, one image
/// folder per camera) opened and validated up front, and the frames decoded
/// ahead of the tracking thread by a bounded prefetch on a ThreadPool.
///
/// The reader never opens gt.json nor mask*/: the tracker must not see ground
/// truth. Bad input throws lct::InputError naming the file (exit code 2).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "core/camera.hpp"
#include "core/mechanism.hpp"
#include "core/mesh.hpp"
#include "core/thread_pool.hpp"
#include "scenarios/calib_io.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/state_io.hpp"

namespace lct {

struct SequenceOptions {
  std::filesystem::path dir;    ///< the sequence directory
  /// Optional tracking model: a mechanism file ("lctrack-mechanism/1"), a
  /// tracking model ("lctrack-model/1": mechanism + tracker options) or a
  /// scenario file; empty = DIR/scenario.json.
  std::filesystem::path model;
  /// Optional frame-0 start (either init.json format) read instead of
  /// DIR/init.json, e.g. a rough start of a synthesised sequence (whose own
  /// init.json its manifest keeps as synth wrote it); empty = DIR/init.json.
  std::filesystem::path init;
  int prefetch_threads = 1;     ///< decoding threads, ≥ 1
  int prefetch_depth = 4;       ///< frames decoded ahead of the consumer, ≥ 1
  /// The unit of a stereo_calib extrinsics.yml's T; unset: metres. Given
  /// with a calib.yaml (metres by contract) it is an error.
  std::optional<CalibUnit> calib_unit;
};

/// One decoded frame: the raw (still distorted) BGR image of every camera.
struct SequenceFrame {
  int index = -1;
  std::vector<cv::Mat> images;  ///< CV_8UC3, one per camera
  /// The raw depth images, CV_16UC1, one per camera (empty for a camera
  /// without depth; none at all when the sequence has no depth, or after
  /// Sequence::set_read_depth(false)).
  std::vector<cv::Mat> depth;
  double decode_ms = 0.0;       ///< wall-clock decode time of all cameras (worker thread)
  double decode_cpu_ms = 0.0;   ///< its CPU time on that thread
};

/// An opened sequence. Construction validates everything that can be checked
/// without decoding every frame: calibration, camera folders and their count,
/// every frame file present, frame 0 decodable with the calibrated size, the
/// model and init.json matching it. Frames are then decoded on worker threads.
class Sequence {
 public:
  /// Throws InputError naming the file and what was expected; first of all
  /// for a synth sequence its manifests say is unfinished or whose files
  /// differ from them (check_sequence_complete, docs/sequence.md).
  explicit Sequence(const SequenceOptions& options);
  ~Sequence();
  Sequence(const Sequence&) = delete;
  Sequence& operator=(const Sequence&) = delete;

  int num_frames() const { return num_frames_; }
  int num_cameras() const { return static_cast<int>(image_files_.size()); }
  cv::Size image_size() const { return {calib_.image_width, calib_.image_height}; }

  /// The model and tracker defaults (the sequence's scenario, with the
  /// mechanism replaced by a `--model` mechanism file when given; for a real
  /// recording with only a mechanism file, default TrackerDefaults).
  const Scenario& scenario() const { return scenario_; }
  const Calibration& calibration() const { return calib_; }
  /// Ideal pinhole cameras (the images are undistorted to them).
  const std::vector<PinholeCamera>& cameras() const { return cameras_; }
  /// The frame-0 start from init_file() (either format: read_initial_state).
  const InitialState& init_state() const { return init_state_; }
  std::filesystem::path init_file() const { return options_.init.empty() ? options_.dir / "init.json" : options_.init; }
  /// Image files of camera c, by frame.
  const std::vector<std::filesystem::path>& image_files(int camera) const { return image_files_[camera]; }
  /// True when some camera has non-zero distortion coefficients.
  bool needs_undistortion() const { return needs_undistortion_; }
  /// True when camera c has depth images (calib.yaml depth_scale_mm_c and DIR/depthc/).
  bool has_depth(int camera) const { return !depth_files_[camera].empty(); }
  bool any_depth() const;
  /// Whether next() delivers the depth images (default true). Off, frames
  /// from then on are decoded without them (SequenceFrame::depth empty), so
  /// a track that uses no depth spends no decoding on it (nor fails on a
  /// bad depth PNG after frame 0, which the constructor checks). The frames
  /// already queued for decoding (SequenceOptions::prefetch_depth of them
  /// ahead of the consumer) may still bring theirs.
  void set_read_depth(bool read) { read_depth_ = read; }

  /// The next frame in order (blocks until decoded). Returns false after the
  /// last frame. Throws InputError for an unreadable image or one whose size
  /// differs from the calibration (naming the file).
  bool next(SequenceFrame* frame);

  /// Undistorts camera c's raw image to the ideal pinhole (cv::remap with
  /// maps built once); copies when the camera has no distortion.
  void undistort(int camera, const cv::Mat& raw, cv::Mat* out) const;
  /// Camera c's raw depth image as the tracker takes it (Tracker::track):
  /// CV_32FC1 Z of the colour camera in metres, registered to its
  /// undistorted image, 0 = no measurement. Registered depth is undistorted
  /// with the colour maps (nearest neighbour: never averaged across an
  /// edge); a depth camera of its own is reprojected into the colour
  /// camera, the nearest point winning each pixel, each point covering
  /// the pixels one depth pixel spans. Empty when `raw` is.
  void depth_to_camera(int camera, const cv::Mat& raw, cv::Mat* out) const;

 private:
  void load_calibration();
  void find_images();
  void load_model();
  void load_init();
  void start_prefetch();
  void prefetch(int index);
  cv::Mat decode(const std::filesystem::path& file) const;  ///< read_colour_frame at the calibrated size
  void find_depth();
  cv::Mat decode_depth(int camera, const std::filesystem::path& file) const;  ///< read_depth_frame

  SequenceOptions options_;
  Calibration calib_;
  std::vector<PinholeCamera> cameras_;
  Scenario scenario_;
  InitialState init_state_;
  std::vector<std::vector<std::filesystem::path>> image_files_;  // [camera][frame]
  std::vector<std::vector<std::filesystem::path>> depth_files_;  // [camera][frame], empty: no depth
  std::vector<cv::Mat> depth_rays_;  ///< per unregistered depth camera: CV_32FC2 undistorted (x, y) of each pixel
  int num_frames_ = 0;
  bool needs_undistortion_ = false;
  std::vector<cv::Mat> map1_, map2_;

  // Prefetch: frames are queued in order, and frame i + prefetch_depth only
  // when frame i is consumed, so at most prefetch_depth frames are ahead.
  std::mutex mutex_;
  std::condition_variable cv_ready_;
  std::map<int, SequenceFrame> ready_;
  std::map<int, std::exception_ptr> errors_;  ///< why a frame could not be decoded
  int next_consume_ = 0;
  std::atomic<bool> stop_{false};
  std::atomic<bool> read_depth_{true};
  std::unique_ptr<ThreadPool> pool_;  ///< last member: joined before the state its tasks use goes
};

}  // namespace lct
