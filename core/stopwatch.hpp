#pragma once
/// Elapsed wall time on the steady clock: the one conversion of the
/// tracker's and synth's timings (track.json's time_*_ms, synth's rates).
#include <chrono>

namespace lct {

/// Milliseconds of the steady clock since `t0`.
inline double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

/// Seconds of the steady clock since `t0`.
inline double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace lct
