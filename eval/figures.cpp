#include "eval/figures.hpp"

#include <cmath>
#include <limits>
#include <numbers>

#include "core/mechanism.hpp"

namespace lct::eval {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::vector<double> frame_axis(const FrameSeries& s) { return std::vector<double>(s.index.begin(), s.index.end()); }

/// Wraps degrees to (-180, 180] and inserts a break (NaN point) where the
/// curve jumps across the wrap, so no vertical line is drawn.
void wrapped_series(const std::vector<double>& x, const std::vector<double>& deg, std::vector<double>* out_x,
                    std::vector<double>* out_y) {
  out_x->clear();
  out_y->clear();
  double prev = kNaN;
  for (std::size_t i = 0; i < deg.size(); ++i) {
    const double w = wrap_angle(deg[i] * std::numbers::pi / 180.0) * 180.0 / std::numbers::pi;
    if (std::isfinite(prev) && std::abs(w - prev) > 180.0) {
      out_x->push_back(x[i]);
      out_y->push_back(kNaN);
    }
    out_x->push_back(x[i]);
    out_y->push_back(w);
    prev = w;
  }
}

std::vector<double> column(const std::vector<std::vector<double>>& rows, int j) {
  std::vector<double> c(rows.size());
  for (std::size_t f = 0; f < rows.size(); ++f) c[f] = rows[f][j];
  return c;
}

plot::Series line(const std::string& label, std::vector<double> x, std::vector<double> y, int color, bool dashed,
                  int thickness = 2) {
  plot::Series s;
  s.label = label;
  s.x = std::move(x);
  s.y = std::move(y);
  s.color_bgr = plot::palette(color);
  s.dashed = dashed;
  s.thickness_px = thickness;
  return s;
}

/// Largest |error| over the joints of one type per frame (NaN without gt).
std::vector<double> worst_error(const FrameSeries& s, const Mechanism& m, JointType type) {
  std::vector<double> out(s.index.size(), kNaN);
  for (std::size_t f = 0; f < s.joint_error.size(); ++f) {
    double w = 0.0;
    for (int j = 0; j < m.num_joints(); ++j) {
      if (m.joints[j].type == type) w = std::max(w, std::abs(s.joint_error[f][j]));
    }
    out[f] = w;
  }
  return out;
}

std::vector<double> log10_of(const std::vector<double>& v) {
  std::vector<double> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) out[i] = v[i] > 0 ? std::log10(v[i]) : kNaN;
  return out;
}

bool has_type(const Mechanism& m, JointType type) {
  for (const Joint& j : m.joints) {
    if (j.type == type) return true;
  }
  return false;
}

}  // namespace

std::vector<NamedFigure> make_figures(const Report& report, const Mechanism& mechanism, const std::string& track_label,
                                      const std::string& compare_label) {
  std::vector<NamedFigure> out;
  const FrameSeries& s = report.track.series;
  const std::vector<double> x = frame_axis(s);
  const bool gt = !s.gt_joints.empty();
  const std::string mech = mechanism.name.empty() ? "" : mechanism.name + ": ";
  const std::string est_suffix = gt ? " (" + track_label + ")" : "";

  if (has_type(mechanism, JointType::kRevolute)) {
    NamedFigure angles{"joint_angles.png", {}};
    angles.figure.title = mech + "joint angles, estimate (solid) vs ground truth (dashed)";
    angles.figure.x_label = "frame";
    angles.figure.y_label = "angle [deg], wrapped";
    NamedFigure sine{"joint_angles_sine.png", {}};
    sine.figure.title = mech + "sine of the joint angles, estimate (solid) vs ground truth (dashed)";
    sine.figure.x_label = "frame";
    sine.figure.y_label = "sin(angle)";
    int color = 0;
    for (int j = 0; j < mechanism.num_joints(); ++j) {
      if (mechanism.joints[j].type != JointType::kRevolute) continue;
      const std::string& name = mechanism.joints[j].name;
      std::vector<double> wx, wy;
      const std::vector<double> est = column(s.joints, j);
      wrapped_series(x, est, &wx, &wy);
      if (gt) {
        std::vector<double> gx, gy;
        wrapped_series(x, column(s.gt_joints, j), &gx, &gy);
        angles.figure.series.push_back(line(name + " truth", gx, gy, color, true, 1));
      }
      angles.figure.series.push_back(line(name + est_suffix, wx, wy, color, false));
      std::vector<double> sin_est(est.size()), sin_gt;
      for (std::size_t f = 0; f < est.size(); ++f) sin_est[f] = std::sin(est[f] * std::numbers::pi / 180.0);
      if (gt) {
        const std::vector<double> g = column(s.gt_joints, j);
        for (double v : g) sin_gt.push_back(std::sin(v * std::numbers::pi / 180.0));
        sine.figure.series.push_back(line(name + " truth", x, sin_gt, color, true, 1));
      }
      sine.figure.series.push_back(line(name + est_suffix, x, sin_est, color, false));
      ++color;
    }
    out.push_back(std::move(angles));
    out.push_back(std::move(sine));
  }

  if (has_type(mechanism, JointType::kPrismatic)) {
    NamedFigure offsets{"joint_offsets.png", {}};
    offsets.figure.title = mech + "prismatic joints, estimate (solid) vs ground truth (dashed)";
    offsets.figure.x_label = "frame";
    offsets.figure.y_label = "offset [mm]";
    int color = 0;
    for (int j = 0; j < mechanism.num_joints(); ++j) {
      if (mechanism.joints[j].type != JointType::kPrismatic) continue;
      if (gt) offsets.figure.series.push_back(line(mechanism.joints[j].name + " truth", x, column(s.gt_joints, j), color, true, 1));
      offsets.figure.series.push_back(line(mechanism.joints[j].name + est_suffix, x, column(s.joints, j), color, false));
      ++color;
    }
    out.push_back(std::move(offsets));
  }

  {
    NamedFigure base{"base_translation.png", {}};
    base.figure.title = mech + "base translation in the world, estimate (solid) vs ground truth (dashed)";
    base.figure.x_label = "frame";
    base.figure.y_label = "translation [mm]";
    const char* axes[3] = {"x", "y", "z"};
    for (int a = 0; a < 3; ++a) {
      std::vector<double> e(s.base_mm.size()), g(s.gt_base_mm.size());
      for (std::size_t f = 0; f < e.size(); ++f) e[f] = s.base_mm[f][a];
      for (std::size_t f = 0; f < g.size(); ++f) g[f] = s.gt_base_mm[f][a];
      if (gt) base.figure.series.push_back(line(std::string(axes[a]) + " truth", x, g, a, true, 1));
      base.figure.series.push_back(line(std::string(axes[a]) + est_suffix, x, e, a, false));
    }
    out.push_back(std::move(base));
  }

  if (gt && has_type(mechanism, JointType::kRevolute)) {
    NamedFigure err{"joint_angle_error.png", {}};
    err.figure.title = mech + "joint angle error (estimate - truth, wrapped), " + track_label;
    err.figure.x_label = "frame";
    err.figure.y_label = "error [deg]";
    int color = 0;
    for (int j = 0; j < mechanism.num_joints(); ++j) {
      if (mechanism.joints[j].type != JointType::kRevolute) continue;
      err.figure.series.push_back(line(mechanism.joints[j].name, x, column(s.joint_error, j), color++, false));
    }
    out.push_back(std::move(err));
  }

  {
    NamedFigure dev{"constraint_deviation.png", {}};
    dev.figure.title = mech + "constraint deviation (largest over the constraints), " + track_label;
    dev.figure.x_label = "frame";
    dev.figure.y_label = "deviation [mm]";
    dev.figure.series.push_back(line(track_label, x, s.constraint_deviation_mm, 0, false));
    out.push_back(std::move(dev));
  }

  if (report.compare) {
    const FrameSeries& c = report.compare->series;
    NamedFigure dev{"constraint_deviation_" + track_label + "_vs_" + compare_label + ".png", {}};
    dev.figure.title = mech + "constraint deviation, " + track_label + " vs " + compare_label + " (fig. 4), log scale";
    dev.figure.x_label = "frame";
    dev.figure.y_label = "log10(deviation [mm])";
    dev.figure.series.push_back(line(track_label, x, log10_of(s.constraint_deviation_mm), 0, false));
    dev.figure.series.push_back(line(compare_label, frame_axis(c), log10_of(c.constraint_deviation_mm), 1, false));
    out.push_back(std::move(dev));
    if (gt && has_type(mechanism, JointType::kRevolute)) {
      NamedFigure err{"joint_angle_error_" + track_label + "_vs_" + compare_label + ".png", {}};
      err.figure.title = mech + "largest joint angle error over the joints, " + track_label + " vs " + compare_label;
      err.figure.x_label = "frame";
      err.figure.y_label = "|error| [deg]";
      err.figure.series.push_back(line(track_label, x, worst_error(s, mechanism, JointType::kRevolute), 0, false));
      err.figure.series.push_back(line(compare_label, frame_axis(c), worst_error(c, mechanism, JointType::kRevolute), 1, false));
      out.push_back(std::move(err));
    }
  }
  return out;
}

std::vector<std::filesystem::path> write_figures(const Report& report, const Mechanism& mechanism,
                                                 const std::filesystem::path& dir, const std::string& track_label,
                                                 const std::string& compare_label) {
  std::filesystem::create_directories(dir);
  std::vector<std::filesystem::path> written;
  for (const NamedFigure& f : make_figures(report, mechanism, track_label, compare_label)) {
    const std::filesystem::path p = dir / f.file;
    plot::write_png(f.figure, p.string());
    written.push_back(p);
  }
  return written;
}

}  // namespace lct::eval
