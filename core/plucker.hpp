#pragma once
/// Plücker lines L = (n, m), eq. 3 of the reference paper: n unit direction,
/// moment m = x' × n for any point x' on the line.
#include "core/types.hpp"

namespace lct {

struct PluckerLine {
  Vec3 n = Vec3::UnitZ();  ///< unit direction
  Vec3 m = Vec3::Zero();   ///< moment m = x' × n

  // Constructors, transforms and distances: see the functions declared below
  // (implemented in core/plucker.cpp).
};

}  // namespace lct
