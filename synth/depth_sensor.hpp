#pragma once
/// The depth images of synthetic sequences (DIR/depthN/, docs/sequence.md):
/// what a structured-light RGB-D sensor registered to the colour camera
/// would record of the exact camera-frame Z that the renderer draws.
/// Deterministic for a seed.
#include <cstdint>

#include <opencv2/core.hpp>

#include "core/types.hpp"
#include "scenarios/scenario.hpp"

namespace lct::synth {

/// Whether simulate_depth looks at the surface normals for this spec (the
/// grazing-angle test is on): only then need they be rendered.
bool depth_needs_normals(const DepthSpec& spec);

/// Turns exact depth into the stored image, in this order (DepthNoise):
///  1. no measurement (0) where nothing is drawn (z_m == 0), and, when
///     spec.noise.enabled:
///  2. at the edge_px pixels on each side of a depth discontinuity: a pixel
///     whose 4-neighbour's true Z differs by more than edge_jump_mm is an
///     edge pixel, and every pixel within edge_px − 1 of one (chessboard
///     distance) is dropped;
///  3. where the surface normal makes more than grazing_deg with the
///     viewing ray through the pixel centre, K⁻¹ (u, v, 1);
///  4. at a random `dropout` fraction of the pixels;
///  5. axial Gaussian noise of σ_z(Z) = sigma_mm · (Z / reference_z_m)² on
///     the pixels left;
///  6. quantised: value = floor(Z_mm / scale_mm + 1/2); a value below 1 or
///     above 65535 is 0 (out of range = no measurement).
/// z_m: CV_32FC1 camera-frame Z, metres, 0 where nothing is drawn.
/// normals_cam: CV_32FC3 unit normals (camera frame) of the same pixels,
/// used when depth_needs_normals(spec) (may be empty otherwise).
/// K: the camera matrix of that (undistorted) image. The noise field and
/// the dropout are drawn from two streams of `seed`. Returns CV_16UC1.
/// Throws std::invalid_argument on mismatched or wrongly typed images, a
/// scale that is not > 0 or a K that is not [fx s cx; 0 fy cy; 0 0 1].
cv::Mat simulate_depth(const cv::Mat& z_m, const cv::Mat& normals_cam, const Mat3& K, const DepthSpec& spec,
                       std::uint64_t seed);

}  // namespace lct::synth
