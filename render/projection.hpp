#pragma once
/// The GL projection that reproduces OpenCV's pinhole model exactly.
///
/// A camera-frame point (X, Y, Z) has pixel u = (fx X + s Y)/Z + cx,
/// v = fy Y/Z + cy (cv::projectPoints without distortion; pixel centres at
/// integer coordinates, row 0 at the top). GL puts pixel centres at window
/// coordinates i + 0.5 and window row 0 first in glReadPixels, so with the
/// viewport (0, 0, W, H) the clip coordinates
///
///   x_c = (2 fx/W) X + (2 s/W) Y + (2 (cx + 0.5)/W − 1) Z
///   y_c = (2 fy/H) Y             + (2 (cy + 0.5)/H − 1) Z
///   z_c = (f + n)/(f − n) Z − 2 f n/(f − n),   w_c = Z
///
/// give window coordinates (u + 0.5, v + 0.5): image row v is window row v,
/// and the read-back image needs no flip. Depth n ↦ −1, f ↦ +1.
#include "core/types.hpp"

namespace lct::render {

/// The 4×4 matrix above mapping camera-frame points (metres) to clip
/// coordinates for an image of width × height pixels and the depth range
/// [znear, zfar] in metres (0 < znear < zfar).
Mat4 gl_projection_from_K(const Mat3& K, int width, int height, double znear, double zfar);

/// A near/far pair, metres.
struct DepthRange {
  double znear = 0.0;
  double zfar = 0.0;
};

/// Fits [znear, zfar] around camera-frame depth bounds [zmin, zmax] of what
/// is drawn (e.g. of bounding spheres), with a 1 % margin. When zmin is not
/// positive (geometry reaches behind the camera) znear becomes zfar·1e-4;
/// an empty scene (zmax <= 0) gives [0.01, 1].
DepthRange fit_depth_range(double zmin, double zmax);

}  // namespace lct::render
