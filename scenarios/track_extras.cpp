#include "scenarios/track_extras.hpp"

#include <cmath>

namespace lct {
namespace {

/// The one list of track.json's extra keys: `v(key, field)` for each.
template <class Info, class V>
void visit_track_info(Info& i, V&& v) {
  v("time_ms", i.time_ms);
  v("iterations", i.iterations);
  v("solver_iterations", i.solver_iterations);
  v("correspondences", i.correspondences);
  v("residual_px", i.residual_px);
  v("silhouette_iou", i.silhouette_iou);
  v("silhouette_gap_px", i.silhouette_gap_px);
  v("gap_limit_px", i.gap_limit_px);
  v("colour_contrast", i.colour_contrast);
  v("confidence", i.confidence);
  v("redetected", i.redetected);
  v("hypotheses", i.hypotheses);
  v("candidates", i.candidates);
  v("coarse_levels", i.coarse_levels);
  v("retried", i.retried);
  v("retry_kept", i.retry_kept);
  v("retry_confirmed", i.retry_confirmed);
  v("lost", i.lost);
  v("termination", i.termination);
  v("soft_hard_deg", i.soft_hard_deg);
  v("time_render_ms", i.time_render_ms);
  v("time_segment_ms", i.time_segment_ms);
  v("time_correspond_ms", i.time_correspond_ms);
  v("time_solve_ms", i.time_solve_ms);
  v("time_undistort_ms", i.time_undistort_ms);
  v("time_recover_ms", i.time_recover_ms);
  v("cpu_ms", i.cpu_ms);
  v("cpu_recover_ms", i.cpu_recover_ms);
}

struct Writer {
  FrameExtras* x;
  void operator()(const char* key, const std::optional<double>& v) const {
    if (v) x->set(key, *v);
  }
  void operator()(const char* key, const std::optional<int>& v) const {
    if (v) x->set(key, static_cast<double>(*v));
  }
  void operator()(const char* key, const std::optional<bool>& v) const {
    if (v) x->set(key, *v);
  }
  void operator()(const char* key, const std::optional<std::string>& v) const {
    if (v) x->set(key, *v);
  }
  void operator()(const char* key, const std::optional<std::vector<double>>& v) const {
    if (v) x->set(key, *v);
  }
};

struct Reader {
  const FrameExtras& x;
  void operator()(const char* key, std::optional<double>& v) const { v = x.number(key); }
  void operator()(const char* key, std::optional<int>& v) const {
    const std::optional<double> d = x.number(key);
    if (d && std::isfinite(*d)) v = static_cast<int>(std::lround(*d));
  }
  void operator()(const char* key, std::optional<bool>& v) const { v = x.flag(key); }
  void operator()(const char* key, std::optional<std::string>& v) const { v = x.text(key); }
  void operator()(const char* key, std::optional<std::vector<double>>& v) const { v = x.array(key); }
};

}  // namespace

void write_track_info(const TrackFrameInfo& info, FrameExtras* extras) { visit_track_info(info, Writer{extras}); }

TrackFrameInfo read_track_info(const FrameExtras& extras) {
  TrackFrameInfo info;
  visit_track_info(info, Reader{extras});
  return info;
}

}  // namespace lct
