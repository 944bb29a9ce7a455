#pragma once
/// Image-level scene dressing for synthetic sequences: procedural background
/// textures, pixel noise and lens distortion (the 3D dressing is synth/scene).
/// Everything is deterministic for a seed.
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "core/types.hpp"

namespace lct::synth {

/// A cluttered background: a smooth colour gradient under a few hundred
/// random rectangles, ellipses, polygons and strokes of random colours, then
/// blurred slightly so it looks like an out-of-focus scene. CV_8UC3 (BGR).
cv::Mat make_clutter(cv::Size size, std::uint64_t seed);

/// A plain background: a near-uniform grey with a soft vertical gradient.
cv::Mat make_plain(cv::Size size, std::uint64_t seed);

/// Adds zero-mean Gaussian noise of `sigma` grey levels to every channel,
/// saturating to [0, 255]. `seed` selects the noise field.
void add_gaussian_noise(cv::Mat& bgr, double sigma, std::uint64_t seed);

/// Remap tables that turn an ideal pinhole image into the image a lens with
/// OpenCV distortion coefficients D (4, 5, 8, 12 or 14 values) would record:
/// pixel u_d of the distorted image samples the ideal image at
/// undistort(u_d). K is the camera matrix of both images.
struct DistortionMaps {
  cv::Mat map_x;  ///< CV_32FC1, ideal-image x of each distorted pixel
  cv::Mat map_y;  ///< CV_32FC1
};
DistortionMaps make_distortion_maps(const Mat3& K, const std::vector<double>& D, cv::Size size);

/// Applies the maps: bilinear for colour images, nearest for label images
/// (CV_8U / CV_16U), so labels are never blended.
cv::Mat apply_distortion(const cv::Mat& image, const DistortionMaps& maps);

/// Applies the maps to a single-channel depth image: nearest (a depth is
/// never interpolated across an edge), and 0, no measurement, where the
/// nearest ideal pixel lies outside the ideal image (colour and labels
/// replicate the border there; a depth must not).
cv::Mat apply_distortion_to_depth(const cv::Mat& depth, const DistortionMaps& maps);

}  // namespace lct::synth
