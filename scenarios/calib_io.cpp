#include "scenarios/calib_io.hpp"

#include <cmath>
#include <utility>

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

cv::FileStorage open_for_reading(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "(file)", "does not exist (expected a cv::FileStorage YAML file)");
  if (std::filesystem::file_size(path, ec) == 0 && !ec) fail(path, "(file)", "is empty (expected a cv::FileStorage YAML file)");
  cv::FileStorage fs(path.string(), cv::FileStorage::READ);
  if (!fs.isOpened()) fail(path, "(file)", "cannot be opened as cv::FileStorage (expected YAML)");
  // fs[key] needs a mapping at the root (an empty file has none: its keys are missing).
  const cv::FileNode root = fs.root();
  if (!root.isMap() && !root.isNone()) {
    fail(path, "(root)", std::string("expected a mapping of keys, got a ") + (root.isSeq() ? "sequence" : "scalar"));
  }
  return fs;
}

/// A rows × cols double matrix under `key` (cols < 0: any number of columns,
/// for a row or column vector with rows × |cols| elements allowed).
cv::Mat read_mat(const cv::FileStorage& fs, const std::filesystem::path& path, const std::string& key, int rows, int cols) {
  const cv::FileNode node = fs[key];
  if (node.empty()) fail(path, key, "missing (expected a " + std::to_string(rows) + "x" + std::to_string(cols) + " matrix)");
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    fail(path, key, std::string("expected an opencv-matrix: ") + e.what());
  }
  if (m.empty() || m.channels() != 1) fail(path, key, "expected a single-channel opencv-matrix");
  m.convertTo(m, CV_64F);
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
  cv::Mat m;
  try {
    node >> m;
  } catch (const cv::Exception& e) {
    fail(path, key, std::string("expected an opencv-matrix: ") + e.what());
  }
  m.convertTo(m, CV_64F);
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
    calib.cameras.push_back({spec.camera.K, spec.distortion, spec.camera.T_cam_world});
  }
  return calib;
}

void write_calib_yaml(const Calibration& calib, const std::filesystem::path& path) {
  if (calib.cameras.empty() || calib.image_width < 1 || calib.image_height < 1) {
    throw InputError("write_calib_yaml(" + path.string() + "): expected at least one camera and a positive image size");
  }
  cv::FileStorage fs(".yaml", cv::FileStorage::WRITE | cv::FileStorage::MEMORY | cv::FileStorage::FORMAT_YAML);
  fs << "num_cameras" << static_cast<int>(calib.cameras.size());
  fs << "image_width" << calib.image_width;
  fs << "image_height" << calib.image_height;
  for (std::size_t i = 0; i < calib.cameras.size(); ++i) {
    const CalibratedCamera& c = calib.cameras[i];
    const std::string s = std::to_string(i);
    fs << "K_" + s << to_cv(c.K);
    std::vector<double> D = c.D.empty() ? std::vector<double>(5, 0.0) : c.D;
    fs << "D_" + s << cv::Mat(D, true).reshape(1, 1);
    fs << "T_cam_world_" + s << to_cv(c.T_cam_world.matrix());
  }
  if (calib.cameras.size() == 2) {
    fs << "R" << to_cv(calib.stereo_R());
    fs << "T" << to_cv(calib.stereo_T());
  }
  write_text_atomic(path, fs.releaseAndGetString());
}

Calibration read_calib_yaml(const std::filesystem::path& path) {
  return guarded_read(path, [&] {
    cv::FileStorage fs = open_for_reading(path);
    const auto read_int = [&](const char* key) {
      const cv::FileNode n = fs[key];
      if (n.empty() || !n.isInt()) fail(path, key, "missing or not an integer");
      return static_cast<int>(n);
    };
    Calibration calib;
    const int n = read_int("num_cameras");
    if (n < 1) fail(path, "num_cameras", "expected at least 1 camera");
    calib.image_width = read_int("image_width");
    calib.image_height = read_int("image_height");
    for (const auto& [key, side] : {std::pair{"image_width", calib.image_width}, std::pair{"image_height", calib.image_height}}) {
      if (side < 1 || side > limits::kMaxImageSide) {
        fail(path, key, "expected 1.." + std::to_string(limits::kMaxImageSide) + " pixels, got " + std::to_string(side));
      }
    }
    for (int i = 0; i < n; ++i) {
      const std::string s = std::to_string(i);
      CalibratedCamera c;
      c.K = to_mat3(read_mat(fs, path, "K_" + s, 3, 3));
      check_K(c.K, path, "K_" + s);
      c.D = read_distortion(fs, path, "D_" + s);
      const cv::Mat T = read_mat(fs, path, "T_cam_world_" + s, 4, 4);
      Mat4 M;
      for (int r = 0; r < 4; ++r)
        for (int k = 0; k < 4; ++k) M(r, k) = T.at<double>(r, k);
      check_rotation(M.topLeftCorner<3, 3>(), path, "T_cam_world_" + s);
      if ((M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) fail(path, "T_cam_world_" + s, "expected the last row [0 0 0 1]");
      c.T_cam_world.matrix() = M;
      calib.cameras.push_back(c);
    }
    if (n == 2 && !fs["R"].empty()) {
      const Mat3 R = to_mat3(read_mat(fs, path, "R", 3, 3));
      const cv::Mat T = read_mat(fs, path, "T", 3, 1);
      const Vec3 t(T.at<double>(0), T.at<double>(1), T.at<double>(2));
      if ((R - calib.stereo_R()).cwiseAbs().maxCoeff() > 1e-6) fail(path, "R", "expected T_cam_world_1 · T_cam_world_0⁻¹'s rotation (disagrees by more than 1e-6)");
      if ((t - calib.stereo_T()).cwiseAbs().maxCoeff() > 1e-6) fail(path, "T", "expected T_cam_world_1 · T_cam_world_0⁻¹'s translation (disagrees by more than 1e-6 m)");
    }
    return calib;
  });
}

Calibration read_stereo_calib(const std::filesystem::path& intrinsics, const std::filesystem::path& extrinsics, int image_width,
                              int image_height, double unit_to_m) {
  if (image_width < 1 || image_height < 1) throw InputError("read_stereo_calib: expected a positive image size");
  if (!(unit_to_m > 0) || !std::isfinite(unit_to_m)) throw InputError("read_stereo_calib: expected unit_to_m > 0");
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
  calib.cameras[1].T_cam_world.translation() = Vec3(T.at<double>(0), T.at<double>(1), T.at<double>(2)) * unit_to_m;
  return calib;
}

}  // namespace lct
