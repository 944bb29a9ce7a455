#include "core/plucker.hpp"

#include <sstream>

#include "core/error.hpp"

namespace lct {
namespace {

std::string vec_text(const Vec3& v) {
  std::ostringstream os;
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

PluckerLine make_line(const char* where, const Vec3& p, const Vec3& d) {
  if (!p.allFinite()) {
    throw InputError(std::string(where) + ": point " + vec_text(p) +
                     ": expected finite coordinates");
  }
  const double len = d.norm();
  if (!d.allFinite() || !(len >= kMinDirectionNorm)) {
    throw InputError(std::string(where) + ": direction " + vec_text(d) +
                     ": expected a finite direction of length >= 1e-12");
  }
  PluckerLine line;
  line.n = d / len;
  line.m = p.cross(line.n);
  return line;
}

}  // namespace

PluckerLine PluckerLine::from_points(const Vec3& a, const Vec3& b) {
  if (!b.allFinite()) {
    throw InputError("PluckerLine::from_points: second point " + vec_text(b) +
                     ": expected finite coordinates");
  }
  return make_line("PluckerLine::from_points (b - a)", a, b - a);
}

PluckerLine PluckerLine::from_point_direction(const Vec3& p, const Vec3& d) {
  return make_line("PluckerLine::from_point_direction", p, d);
}

PluckerLine transform(const SE3& T_b_a, const PluckerLine& line_a) {
  PluckerLine line_b;
  line_b.n = T_b_a.linear() * line_a.n;
  line_b.m = T_b_a.linear() * line_a.m + T_b_a.translation().cross(line_b.n);
  return line_b;
}

}  // namespace lct
