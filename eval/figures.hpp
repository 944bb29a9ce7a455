#pragma once
/// The plots of `lctrack eval --plots DIR` (PNG, eval/plot):
/// joint angles against ground truth (the paper's fig. 6), the sine of the
/// angles (fig. 10), the base translation x, y, z (fig. 7), angle error and
/// constraint deviation over frames, and soft against off with a compare track.
#include <filesystem>
#include <string>
#include <vector>

#include "core/mechanism.hpp"
#include "eval/plot.hpp"
#include "eval/report.hpp"

namespace lct::eval {

/// A figure and the file name it is written under.
struct NamedFigure {
  std::string file;  ///< e.g. "joint_angles.png"
  plot::Figure figure;
};

/// Builds the figures of a report (frame 0 included in the curves). Revolute
/// joints are drawn wrapped to (-180°, 180°] with the line broken at the wrap.
/// `compare_label` names the compare track in legends (e.g. "off").
std::vector<NamedFigure> make_figures(const Report& report, const Mechanism& mechanism,
                                      const std::string& track_label = "soft",
                                      const std::string& compare_label = "off");

/// Writes every figure of make_figures into `dir` (created), atomically.
/// Returns the written paths.
std::vector<std::filesystem::path> write_figures(const Report& report, const Mechanism& mechanism,
                                                 const std::filesystem::path& dir,
                                                 const std::string& track_label = "soft",
                                                 const std::string& compare_label = "off");

}  // namespace lct::eval
