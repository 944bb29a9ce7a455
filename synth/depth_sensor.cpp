#include "synth/depth_sensor.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

namespace lct::synth {
namespace {

/// splitmix64's finaliser: seeds of independent streams from one seed.
std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + 0x9E3779B97F4A7C15ULL * (stream + 1);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

/// 255 at the pixels with a 4-neighbour whose Z differs by more than
/// `jump_mm` (a pixel where nothing is drawn has Z = 0), 0 elsewhere.
cv::Mat discontinuities(const cv::Mat& z_m, double jump_mm) {
  cv::Mat edge(z_m.size(), CV_8UC1, cv::Scalar(0));
  const double jump_m = jump_mm * 1e-3;
  for (int y = 0; y < z_m.rows; ++y) {
    const float* z = z_m.ptr<float>(y);
    const float* z_below = y + 1 < z_m.rows ? z_m.ptr<float>(y + 1) : nullptr;
    std::uint8_t* e = edge.ptr<std::uint8_t>(y);
    std::uint8_t* e_below = z_below ? edge.ptr<std::uint8_t>(y + 1) : nullptr;
    for (int x = 0; x < z_m.cols; ++x) {
      if (x + 1 < z_m.cols && std::abs(static_cast<double>(z[x]) - z[x + 1]) > jump_m) e[x] = e[x + 1] = 255;
      if (z_below && std::abs(static_cast<double>(z[x]) - z_below[x]) > jump_m) e[x] = e_below[x] = 255;
    }
  }
  return edge;
}

/// 255 where a pixel lies within `band_px` − 1 (chessboard distance) of an
/// edge pixel.
cv::Mat edge_band(const cv::Mat& edge, int band_px) {
  if (band_px <= 1) return edge;
  cv::Mat not_edge = edge == 0;  // distanceTransform measures the distance to the nearest 0
  cv::Mat dist;
  cv::distanceTransform(not_edge, dist, cv::DIST_C, 3);  // exact for the chessboard metric
  return dist <= static_cast<float>(band_px - 1);
}

}  // namespace

bool depth_needs_normals(const DepthSpec& spec) { return spec.noise.enabled && spec.noise.grazing_deg < 90.0; }

cv::Mat simulate_depth(const cv::Mat& z_m, const cv::Mat& normals_cam, const Mat3& K, const DepthSpec& spec,
                       std::uint64_t seed) {
  if (z_m.empty() || z_m.type() != CV_32FC1) throw std::invalid_argument("simulate_depth: expected a CV_32FC1 depth image in metres");
  const bool grazing = depth_needs_normals(spec);
  if (grazing && (normals_cam.type() != CV_32FC3 || normals_cam.size() != z_m.size())) {
    throw std::invalid_argument("simulate_depth: expected CV_32FC3 normals of the depth image's size");
  }
  if (!(spec.scale_mm > 0.0) || !std::isfinite(spec.scale_mm)) throw std::invalid_argument("simulate_depth: expected scale_mm > 0");
  if (K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    throw std::invalid_argument("simulate_depth: expected a camera matrix [fx s cx; 0 fy cy; 0 0 1]");
  }
  const DepthNoise& noise = spec.noise;

  cv::Mat dropped(z_m.size(), CV_8UC1, cv::Scalar(0));
  cv::Mat gauss;
  if (noise.enabled) {
    if (noise.edge_px > 0) dropped |= edge_band(discontinuities(z_m, noise.edge_jump_mm), noise.edge_px);
    if (noise.dropout > 0.0) {
      cv::Mat u(z_m.size(), CV_32FC1);
      cv::RNG rng(stream_seed(seed, 1));
      rng.fill(u, cv::RNG::UNIFORM, 0.0, 1.0);
      dropped |= u < static_cast<float>(noise.dropout);
    }
    if (noise.sigma_mm > 0.0) {
      gauss.create(z_m.size(), CV_32FC1);
      cv::RNG rng(stream_seed(seed, 0));
      rng.fill(gauss, cv::RNG::NORMAL, 0.0, 1.0);
    }
  }
  // K⁻¹ (x, y, 1) = (a x + b y + c, e y + f, 1): K is upper triangular.
  const Mat3 K_inv = K.inverse();
  const double a = K_inv(0, 0), b = K_inv(0, 1), c = K_inv(0, 2), e = K_inv(1, 1), f = K_inv(1, 2);
  const double cos_min = grazing ? std::cos(noise.grazing_deg * std::numbers::pi / 180.0) : 0.0;
  const double cos2_min = cos_min * cos_min;
  const double sigma_scale = noise.sigma_mm / (noise.reference_z_m * noise.reference_z_m);  // mm per m²

  cv::Mat out(z_m.size(), CV_16UC1, cv::Scalar(0));
  for (int y = 0; y < z_m.rows; ++y) {
    const float* z = z_m.ptr<float>(y);
    const std::uint8_t* drop = dropped.ptr<std::uint8_t>(y);
    const float* g = gauss.empty() ? nullptr : gauss.ptr<float>(y);
    const cv::Vec3f* n = grazing ? normals_cam.ptr<cv::Vec3f>(y) : nullptr;
    std::uint16_t* o = out.ptr<std::uint16_t>(y);
    const double ray_y = e * y + f, ray_x0 = b * y + c;
    for (int x = 0; x < z_m.cols; ++x) {
      if (!(z[x] > 0.0f) || drop[x] != 0) continue;
      if (grazing) {
        // The normals face the camera: the angle θ to the ray r back to the
        // camera has cos θ = −n·r / (|n| |r|); dropped when cos θ < cos_min.
        const double ray_x = a * x + ray_x0;
        const double nx = n[x][0], ny = n[x][1], nz = n[x][2];
        const double cos_nr = -(nx * ray_x + ny * ray_y + nz);  // −n·r, r = (ray_x, ray_y, 1)
        if (!(cos_nr > 0.0) ||
            cos_nr * cos_nr < cos2_min * (ray_x * ray_x + ray_y * ray_y + 1.0) * (nx * nx + ny * ny + nz * nz)) {
          continue;
        }
      }
      double z_mm = 1e3 * z[x];
      if (g) z_mm += sigma_scale * static_cast<double>(z[x]) * z[x] * g[x];
      const double value = std::floor(z_mm / spec.scale_mm + 0.5);
      if (value >= 1.0 && value <= 65535.0) o[x] = static_cast<std::uint16_t>(value);
    }
  }
  return out;
}

}  // namespace lct::synth
