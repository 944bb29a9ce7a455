#include "render/projection.hpp"

#include <algorithm>

namespace lct::render {

Mat4 gl_projection_from_K(const Mat3& K, int width, int height, double znear, double zfar) {
  const double w = width;
  const double h = height;
  Mat4 P = Mat4::Zero();
  P(0, 0) = 2.0 * K(0, 0) / w;
  P(0, 1) = 2.0 * K(0, 1) / w;
  P(0, 2) = 2.0 * (K(0, 2) + 0.5) / w - 1.0;
  P(1, 1) = 2.0 * K(1, 1) / h;
  P(1, 2) = 2.0 * (K(1, 2) + 0.5) / h - 1.0;
  P(2, 2) = (zfar + znear) / (zfar - znear);
  P(2, 3) = -2.0 * zfar * znear / (zfar - znear);
  P(3, 2) = 1.0;
  return P;
}

DepthRange fit_depth_range(double zmin, double zmax) {
  if (!(zmax > 0.0)) return {0.01, 1.0};
  DepthRange range;
  range.zfar = zmax * 1.01;
  range.znear = zmin > 0.0 ? zmin * 0.99 : range.zfar * 1e-4;
  range.znear = std::max(range.znear, range.zfar * 1e-4);
  return range;
}

}  // namespace lct::render
