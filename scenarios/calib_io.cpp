#include "scenarios/calib_io.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"

namespace lct {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& key, const std::string& what) {
  throw InputError(path.string() + ": " + key + ": " + what);
}

/// Runs `read` (which parses `path` with cv::FileStorage); every failure is
/// an InputError naming the file. OpenCV's parser reports some malformed
/// files by cv::Exception, others by whatever the standard library throws
/// on its way (std::length_error from basic_string::_M_create, bad_alloc):
/// all of them are bad input here, since `read` runs no other code than
/// the parser's and the checks below, which throw InputError themselves.
template <class Read>
auto guarded_read(const std::filesystem::path& path, Read&& read) {
  try {
    return read();
  } catch (const InputError&) {
    throw;
  } catch (const cv::Exception& e) {
    fail(path, "(file)", "malformed cv::FileStorage file (expected YAML): " + e.msg);
  } catch (const std::exception& e) {
    fail(path, "(file)", std::string("malformed cv::FileStorage file (expected YAML): ") + e.what());
  }
}

/// The most bytes of a calibration file (a two-camera calib.yaml is ~3 kB).
constexpr std::uintmax_t kMaxCalibFileBytes = 1 << 20;

bool is_word_char(char ch) { return std::isalnum(static_cast<unsigned char>(ch)) != 0 || ch == '_'; }

/// Numbers of a data list or a flow sequence: digits, signs, points,
/// exponents, OpenCV's .Nan/.Inf, commas and blanks.
bool is_number_list(const std::string& text) {
  for (const char ch : text) {
    if (!(std::isdigit(static_cast<unsigned char>(ch)) || std::strchr("+-.eE,naNIf ", ch))) return false;
  }
  return true;
}

/// A plain or double-quoted scalar, a number, or a one-line flow sequence
/// of numbers.
bool is_simple_value(const std::string& v) {
  if (v.size() >= 2 && v.front() == '"' && v.back() == '"') return v.find('"', 1) == v.size() - 1;
  if (v.size() >= 2 && v.front() == '[' && v.back() == ']') return is_number_list(v.substr(1, v.size() - 2));
  for (const char ch : v) {
    if (!(is_word_char(ch) || std::strchr("+-.", ch))) return false;
  }
  return true;
}

/// OpenCV 4.6's YAML parser can loop for ever on malformed text (fuzzing
/// found the 19 bytes "%YAML:1.\n s:]\necv-\n"), so a calibration file is
/// checked against the subset that cv::FileStorage writes and these
/// readers need, line by line, before OpenCV parses it: the %YAML header, an
/// optional "---", then top-level `key: value` lines (a number, a word, a
/// "string", a [flow] list of numbers) and `key: !!opencv-matrix` blocks of
/// indented rows, cols, dt and data (a [list] of numbers, possibly over
/// several lines). Throws InputError naming the file and the line.
void check_yaml_subset(const std::filesystem::path& path, const std::string& text) {
  std::istringstream in(text);
  std::string line;
  int n = 0;
  bool in_matrix = false, in_data = false, seen_key = false;
  const auto bad = [&](const std::string& expected) {
    const std::string shown = line.size() > 60 ? line.substr(0, 60) + "..." : line;
    fail(path, "line " + std::to_string(n),
         "malformed cv::FileStorage file (expected " + expected + "; lctrack reads the YAML subset OpenCV writes), got '" + shown + "'");
  };
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    while (!line.empty() && line.back() == ' ') line.pop_back();
    if (n == 1) {
      if (line != "%YAML:1.0" && line != "%YAML 1.0") bad("the header %YAML:1.0");
      continue;
    }
    const std::size_t indent = line.find_first_not_of(' ');
    if (indent == std::string::npos || line[indent] == '#') continue;
    if (line.find('\t') != std::string::npos) bad("spaces, not tabs");
    if (in_data) {
      if (indent == 0) bad("the rest of a data list, indented");
      const std::size_t close = line.find(']');
      if (!is_number_list(line.substr(0, close)) || (close != std::string::npos && close != line.size() - 1)) bad("numbers of a data list");
      in_data = close == std::string::npos;
      continue;
    }
    if (line == "---") {
      if (seen_key) bad("'---' only before the first key");
      continue;
    }
    if (indent == 0 && line[0] == '-') fail(path, "(root)", "expected a mapping of keys, got a sequence");
    std::size_t k = indent;  // a key: a word, '-' inside it as OpenCV allows
    while (k < line.size() && (is_word_char(line[k]) || (k > indent && line[k] == '-'))) ++k;
    if (k == indent || k >= line.size() || line[k] != ':' || (k + 1 < line.size() && line[k + 1] != ' ')) bad("'key: value'");
    const std::string key = line.substr(indent, k - indent);
    const std::size_t v0 = line.find_first_not_of(' ', k + 1);
    const std::string value = v0 == std::string::npos ? "" : line.substr(v0);
    if (indent == 0) {
      seen_key = true;
      in_matrix = value == "!!opencv-matrix";
      if (!in_matrix && (value.empty() || !is_simple_value(value))) bad("a number, a word, a \"string\", a [list] of numbers or !!opencv-matrix");
      continue;
    }
    if (!in_matrix) bad("a top-level key (indented lines belong to an !!opencv-matrix)");
    if (key == "rows" || key == "cols") {
      if (value.empty() || value.size() > 9 || value.find_first_not_of("0123456789") != std::string::npos) bad("an integer " + key);
    } else if (key == "dt") {
      if (value.empty() || value.size() > 8 || !is_simple_value(value)) bad("an OpenCV type code such as d");
    } else if (key == "data") {
      if (value.empty() || value[0] != '[') bad("data: [ numbers ]");
      const std::size_t close = value.find(']');
      if (!is_number_list(value.substr(1, close == std::string::npos ? std::string::npos : close - 1)) ||
          (close != std::string::npos && close != value.size() - 1)) {
        bad("data: [ numbers ]");
      }
      in_data = close == std::string::npos;
    } else {
      bad("rows, cols, dt or data of an !!opencv-matrix");
    }
  }
  if (in_data) fail(path, "line " + std::to_string(n), "malformed cv::FileStorage file (expected the ']' that ends a data list)");
}

cv::FileStorage open_for_reading(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "(file)", "does not exist (expected a cv::FileStorage YAML file)");
  const std::uintmax_t bytes = std::filesystem::file_size(path, ec);
  if (bytes == 0 && !ec) fail(path, "(file)", "is empty (expected a cv::FileStorage YAML file)");
  if (!ec && bytes > kMaxCalibFileBytes) {
    fail(path, "(file)", std::to_string(bytes) + " bytes (expected a calibration file of at most " + std::to_string(kMaxCalibFileBytes) + ")");
  }
  // Read once: OpenCV parses the very bytes that were checked.
  const std::string text = read_text_file(path);
  check_yaml_subset(path, text);
  cv::FileStorage fs(text, cv::FileStorage::READ | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  if (!fs.isOpened()) fail(path, "(file)", "cannot be opened as cv::FileStorage (expected YAML)");
  // fs[key] needs a mapping at the root (an empty file has none: its keys are missing).
  const cv::FileNode root = fs.root();
  if (!root.isMap() && !root.isNone()) {
    fail(path, "(root)", std::string("expected a mapping of keys, got a ") + (root.isSeq() ? "sequence" : "scalar"));
  }
  return fs;
}

/// The most rows or columns of any calibration matrix (4x4 poses, 1x14
/// distortion vectors).
constexpr int kMaxCalibMatrixSide = 16;

/// The opencv-matrix under a present `key`, as CV_64F. Its rows, cols and
/// number of data values are checked before OpenCV reads it: OpenCV would
/// allocate whatever `rows` says (a mangled "rows:" reads as INT_MAX, 51 GB
/// for a 3-column matrix) before it looks at the data.
cv::Mat read_opencv_matrix(const cv::FileNode& node, const std::filesystem::path& path, const std::string& key) {
  if (!node.isMap()) fail(path, key, "expected an opencv-matrix (a mapping with rows, cols, dt and data)");
  for (const char* side : {"rows", "cols"}) {
    const cv::FileNode n = node[side];
    if (!n.isInt() || static_cast<int>(n) < 1 || static_cast<int>(n) > kMaxCalibMatrixSide) {
      fail(path, key + "." + side, "expected an integer in 1.." + std::to_string(kMaxCalibMatrixSide));
    }
  }
  const cv::FileNode data = node["data"];
  const std::size_t expected = static_cast<std::size_t>(static_cast<int>(node["rows"])) * static_cast<int>(node["cols"]);
  if (!data.isSeq() || data.size() != expected) {
    fail(path, key + ".data", "expected a sequence of rows x cols = " + std::to_string(expected) + " numbers");
  }
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    fail(path, key, std::string("expected an opencv-matrix: ") + e.what());
  }
  if (m.empty() || m.channels() != 1) fail(path, key, "expected a single-channel opencv-matrix");
  m.convertTo(m, CV_64F);
  return m;
}

/// A rows × cols double matrix under `key` (cols < 0: any number of columns,
/// for a row or column vector with rows × |cols| elements allowed).
cv::Mat read_mat(const cv::FileStorage& fs, const std::filesystem::path& path, const std::string& key, int rows, int cols) {
  const cv::FileNode node = fs[key];
  if (node.empty()) fail(path, key, "missing (expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix)");
  const cv::Mat m = read_opencv_matrix(node, path, key);
  if (m.rows != rows || m.cols != cols) {
    fail(path, key, "expected " + std::to_string(rows) + "x" + std::to_string(cols) + ", got " + std::to_string(m.rows) + "x" +
                        std::to_string(m.cols));
  }
  if (!cv::checkRange(m)) fail(path, key, "expected finite values");
  return m;
}

std::vector<double> read_distortion(const cv::FileStorage& fs, const std::filesystem::path& path, const std::string& key) {
  const cv::FileNode node = fs[key];
  if (node.empty()) fail(path, key, "missing (expected 4, 5, 8, 12 or 14 distortion coefficients)");
  const cv::Mat m = read_opencv_matrix(node, path, key);
  if ((m.rows != 1 && m.cols != 1) || !is_opencv_distortion_size(m.total())) {
    fail(path, key, "expected a 1xN or Nx1 vector with N = 4, 5, 8, 12 or 14, got " + std::to_string(m.rows) + "x" + std::to_string(m.cols));
  }
  if (!cv::checkRange(m)) fail(path, key, "expected finite values");
  return std::vector<double>(m.begin<double>(), m.end<double>());
}

Mat3 to_mat3(const cv::Mat& m) {
  Mat3 r;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r(i, j) = m.at<double>(i, j);
  return r;
}

void check_K(const Mat3& K, const std::filesystem::path& path, const std::string& key) {
  if (!(K(0, 0) > 0) || !(K(1, 1) > 0) || K(2, 0) != 0 || K(2, 1) != 0 || K(2, 2) != 1 || K(1, 0) != 0) {
    fail(path, key, "expected a camera matrix [fx s cx; 0 fy cy; 0 0 1] with fx, fy > 0");
  }
}

void check_rotation(const Mat3& R, const std::filesystem::path& path, const std::string& key) {
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0) {
    fail(path, key, "expected a rotation (orthonormal, det +1)");
  }
}

int read_int(const cv::FileStorage& fs, const std::filesystem::path& path, const std::string& key) {
  const cv::FileNode n = fs[key];
  if (n.empty() || !n.isInt()) fail(path, key, "missing or not an integer");
  return static_cast<int>(n);
}

/// An image side under `key`, limits::kMinImageSide..kMaxImageSide pixels.
int read_image_side(const cv::FileStorage& fs, const std::filesystem::path& path, const std::string& key) {
  const int side = read_int(fs, path, key);
  if (side < limits::kMinImageSide || side > limits::kMaxImageSide) {
    fail(path, key, "expected " + std::to_string(limits::kMinImageSide) + ".." + std::to_string(limits::kMaxImageSide) + " pixels, got " +
                        std::to_string(side));
  }
  return side;
}

/// A 4x4 rigid motion under `key`: a rotation and the last row [0 0 0 1].
SE3 read_rigid(const cv::FileStorage& fs, const std::filesystem::path& path, const std::string& key) {
  const cv::Mat T = read_mat(fs, path, key, 4, 4);
  Mat4 M;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) M(r, k) = T.at<double>(r, k);
  check_rotation(M.topLeftCorner<3, 3>(), path, key);
  if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) fail(path, key, "expected the last row [0 0 0 1]");
  SE3 out = SE3::Identity();
  out.matrix() = M;
  return out;
}

/// A depth scale calib.yaml can hold: finite, in (0, kMaxDepthScaleMm] mm (reader and writer).
bool is_depth_scale(double mm) { return std::isfinite(mm) && mm > 0.0 && mm <= limits::kMaxDepthScaleMm; }

std::string scale_range_text() {
  std::ostringstream os;
  os << "(0, " << limits::kMaxDepthScaleMm << "]";
  return os.str();
}

/// Camera i's depth images: none without depth_scale_mm_i; registered
/// unless the depth camera's own keys are given (all of them, D optional).
std::optional<DepthCalibration> read_depth(const cv::FileStorage& fs, const std::filesystem::path& path, std::size_t i) {
  namespace k = calib_keys;
  const std::string scale_key = calib_key(k::kDepthScaleMm, i);
  const std::string d_key = calib_key(k::kDepthD, i);
  const std::vector<std::string> camera_keys = {calib_key(k::kDepthK, i), calib_key(k::kDepthTDepthCam, i),
                                                calib_key(k::kDepthImageWidth, i), calib_key(k::kDepthImageHeight, i)};
  const auto present = [&](const std::string& key) { return !fs[key].empty(); };
  const std::string all_keys = camera_keys[0] + ", " + camera_keys[1] + ", " + camera_keys[2] + " and " + camera_keys[3];
  if (!present(scale_key)) {
    for (const std::string& key : camera_keys) {
      if (present(key)) fail(path, key, "given without " + scale_key + " (expected a depth camera's keys only beside its depth scale)");
    }
    if (present(d_key)) fail(path, d_key, "given without " + scale_key + " (expected a depth camera's keys only beside its depth scale)");
    return std::nullopt;
  }
  DepthCalibration depth;
  const cv::FileNode scale = fs[scale_key];
  if (!scale.isReal() && !scale.isInt()) fail(path, scale_key, "expected a number of millimetres per unit in " + scale_range_text());
  depth.scale_mm = static_cast<double>(scale);
  if (!is_depth_scale(depth.scale_mm)) {
    std::ostringstream got;
    got << depth.scale_mm;
    fail(path, scale_key, "expected millimetres per unit in " + scale_range_text() + ", got " + got.str());
  }
  std::vector<std::string> given, missing;
  for (const std::string& key : camera_keys) (present(key) ? given : missing).push_back(key);
  if (given.empty()) {
    if (present(d_key)) fail(path, d_key, "given without " + all_keys + " (a registered depth image has no camera of its own)");
    depth.registered = true;
    return depth;
  }
  if (!missing.empty()) {
    fail(path, missing.front(), "missing (" + given.front() + " is given: an unregistered depth camera needs " + all_keys + ")");
  }
  depth.registered = false;
  depth.K = to_mat3(read_mat(fs, path, camera_keys[0], 3, 3));
  check_K(depth.K, path, camera_keys[0]);
  if (present(d_key)) depth.D = read_distortion(fs, path, d_key);
  depth.T_depth_cam = read_rigid(fs, path, camera_keys[1]);
  depth.image_width = read_image_side(fs, path, camera_keys[2]);
  depth.image_height = read_image_side(fs, path, camera_keys[3]);
  return depth;
}

cv::Mat to_cv(const Eigen::MatrixXd& m) {
  cv::Mat out(static_cast<int>(m.rows()), static_cast<int>(m.cols()), CV_64F);
  for (int i = 0; i < out.rows; ++i)
    for (int j = 0; j < out.cols; ++j) out.at<double>(i, j) = m(i, j);
  return out;
}

}  // namespace

PinholeCamera Calibration::pinhole(int i) const {
  const CalibratedCamera& c = cameras.at(static_cast<std::size_t>(i));
  PinholeCamera cam;
  cam.K = c.K;
  cam.width = image_width;
  cam.height = image_height;
  cam.T_cam_world = c.T_cam_world;
  return cam;
}

Mat3 Calibration::stereo_R() const {
  return (cameras.at(1).T_cam_world * cameras.at(0).T_cam_world.inverse()).linear();
}

Vec3 Calibration::stereo_T() const {
  return (cameras.at(1).T_cam_world * cameras.at(0).T_cam_world.inverse()).translation();
}

Calibration calibration_from_scenario(const Scenario& scenario) {
  Calibration calib;
  for (const CameraSpec& spec : scenario.cameras) {
    if (calib.cameras.empty()) {
      calib.image_width = spec.camera.width;
      calib.image_height = spec.camera.height;
    } else if (spec.camera.width != calib.image_width || spec.camera.height != calib.image_height) {
      throw InputError(scenario.source.string() + ": cameras: expected one image size for all cameras (calib.yaml has one)");
    }
    CalibratedCamera camera{spec.camera.K, spec.distortion, spec.camera.T_cam_world, std::nullopt};
    if (spec.depth.enabled) {
      DepthCalibration depth;  // registered: synth renders depth from the colour camera
      depth.scale_mm = spec.depth.scale_mm;
      camera.depth = depth;
    }
    calib.cameras.push_back(camera);
  }
  return calib;
}

void write_calib_yaml(const Calibration& calib, const std::filesystem::path& path) {
  namespace k = calib_keys;
  if (calib.cameras.empty() || calib.image_width < 1 || calib.image_height < 1) {
    throw InputError("write_calib_yaml(" + path.string() + "): expected at least one camera and a positive image size");
  }
  for (std::size_t i = 0; i < calib.cameras.size(); ++i) {
    const std::optional<DepthCalibration>& d = calib.cameras[i].depth;
    if (!d) continue;
    if (!is_depth_scale(d->scale_mm)) {
      throw InputError("write_calib_yaml(" + path.string() + "): camera " + std::to_string(i) + ": expected a depth scale in " +
                       scale_range_text() + " mm");
    }
    if (!d->registered && (d->image_width < 1 || d->image_height < 1)) {
      throw InputError("write_calib_yaml(" + path.string() + "): camera " + std::to_string(i) +
                       ": expected a positive depth image size for an unregistered depth camera");
    }
  }
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs << k::kNumCameras << static_cast<int>(calib.cameras.size());
  fs << k::kImageWidth << calib.image_width;
  fs << k::kImageHeight << calib.image_height;
  for (std::size_t i = 0; i < calib.cameras.size(); ++i) {
    const CalibratedCamera& c = calib.cameras[i];
    fs << calib_key(k::kK, i) << to_cv(c.K);
    std::vector<double> D = c.D.empty() ? std::vector<double>(5, 0.0) : c.D;
    fs << calib_key(k::kD, i) << cv::Mat(D, true).reshape(1, 1);
    fs << calib_key(k::kTCamWorld, i) << to_cv(c.T_cam_world.matrix());
    if (!c.depth) continue;
    const DepthCalibration& d = *c.depth;
    fs << calib_key(k::kDepthScaleMm, i) << d.scale_mm;
    if (d.registered) continue;
    fs << calib_key(k::kDepthK, i) << to_cv(d.K);
    if (!d.D.empty()) fs << calib_key(k::kDepthD, i) << cv::Mat(d.D, true).reshape(1, 1);
    fs << calib_key(k::kDepthTDepthCam, i) << to_cv(d.T_depth_cam.matrix());
    fs << calib_key(k::kDepthImageWidth, i) << d.image_width;
    fs << calib_key(k::kDepthImageHeight, i) << d.image_height;
  }
  if (calib.cameras.size() == 2) {
    fs << k::kStereoR << to_cv(calib.stereo_R());
    fs << k::kStereoT << to_cv(calib.stereo_T());
  }
  write_text_atomic(path, fs.releaseAndGetString());
}

Calibration read_calib_yaml(const std::filesystem::path& path) {
  namespace k = calib_keys;
  return guarded_read(path, [&] {
    cv::FileStorage fs = open_for_reading(path);
    Calibration calib;
    const int n = read_int(fs, path, k::kNumCameras);
    if (n < 1) fail(path, k::kNumCameras, "expected at least 1 camera");
    calib.image_width = read_image_side(fs, path, k::kImageWidth);
    calib.image_height = read_image_side(fs, path, k::kImageHeight);
    for (std::size_t i = 0; i < static_cast<std::size_t>(n); ++i) {
      CalibratedCamera c;
      c.K = to_mat3(read_mat(fs, path, calib_key(k::kK, i), 3, 3));
      check_K(c.K, path, calib_key(k::kK, i));
      c.D = read_distortion(fs, path, calib_key(k::kD, i));
      c.T_cam_world = read_rigid(fs, path, calib_key(k::kTCamWorld, i));
      c.depth = read_depth(fs, path, i);
      calib.cameras.push_back(c);
    }
    if (n == 2 && !fs[k::kStereoR].empty()) {
      const Mat3 R = to_mat3(read_mat(fs, path, k::kStereoR, 3, 3));
      const cv::Mat T = read_mat(fs, path, k::kStereoT, 3, 1);
      const Vec3 t(T.at<double>(0), T.at<double>(1), T.at<double>(2));
      if ((R - calib.stereo_R()).cwiseAbs().maxCoeff() > 1e-6) fail(path, k::kStereoR, "expected T_cam_world_1 · T_cam_world_0⁻¹'s rotation (disagrees by more than 1e-6)");
      if ((t - calib.stereo_T()).cwiseAbs().maxCoeff() > 1e-6) fail(path, k::kStereoT, "expected T_cam_world_1 · T_cam_world_0⁻¹'s translation (disagrees by more than 1e-6 m)");
    }
    return calib;
  });
}

const char* calib_unit_symbol(CalibUnit unit) { return unit == CalibUnit::kMillimetre ? "mm" : "m"; }

CalibUnit parse_calib_unit(const std::string& symbol, const std::string& what) {
  if (symbol == "m") return CalibUnit::kMetre;
  if (symbol == "mm") return CalibUnit::kMillimetre;
  throw InputError(what + ": expected m or mm, got '" + symbol + "'");
}

Calibration read_stereo_calib(const std::filesystem::path& intrinsics, const std::filesystem::path& extrinsics, int image_width,
                              int image_height, CalibUnit unit) {
  if (image_width < 1 || image_height < 1) throw InputError("read_stereo_calib: expected a positive image size");
  const double unit_to_m = unit == CalibUnit::kMillimetre ? 1e-3 : 1.0;
  Calibration calib;
  calib.image_width = image_width;
  calib.image_height = image_height;
  guarded_read(intrinsics, [&] {
    cv::FileStorage in = open_for_reading(intrinsics);
    for (int i = 1; i <= 2; ++i) {
      CalibratedCamera c;
      const std::string s = std::to_string(i);
      c.K = to_mat3(read_mat(in, intrinsics, "M" + s, 3, 3));
      check_K(c.K, intrinsics, "M" + s);
      c.D = read_distortion(in, intrinsics, "D" + s);
      calib.cameras.push_back(c);
    }
    return 0;
  });
  Mat3 R;
  cv::Mat T;
  guarded_read(extrinsics, [&] {
    cv::FileStorage ex = open_for_reading(extrinsics);
    R = to_mat3(read_mat(ex, extrinsics, "R", 3, 3));
    check_rotation(R, extrinsics, "R");
    T = read_mat(ex, extrinsics, "T", 3, 1);
    return 0;
  });
  calib.cameras[1].T_cam_world.linear() = R;
  const Vec3 T_m = Vec3(T.at<double>(0), T.at<double>(1), T.at<double>(2)) * unit_to_m;
  const double baseline = T_m.norm();
  if (!(baseline >= kMinStereoBaselineM && baseline <= kMaxStereoBaselineM)) {  // NaN too
    const bool over = baseline > kMaxStereoBaselineM;
    const char* meant = over && unit == CalibUnit::kMetre ? "T is probably in millimetres: --calib-unit mm"
                        : !over && unit == CalibUnit::kMillimetre ? "T is probably in metres: --calib-unit m"
                                                                  : "expected a stereo baseline of 1 mm to 5 m";
    char shown[64];
    std::snprintf(shown, sizeof(shown), "%.6g m", baseline);
    fail(extrinsics, "T", std::string("a stereo baseline of ") + shown + " (T read in " + calib_unit_symbol(unit) + ") is " +
                              (over ? "over 5 m" : "under 1 mm") + "; " + meant);
  }
  calib.cameras[1].T_cam_world.translation() = T_m;
  return calib;
}

}  // namespace lct
