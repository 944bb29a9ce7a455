/// `lctrack eval --sequence DIR --track FILE [--compare FILE] [--out FILE]
/// [--plots DIR] [--gate] [--model FILE]`: report.json of a track against the
/// sequence's ground truth (eval/report.hpp), optional plots, and the
/// CI gates of the sequence's scenario (exit 3 naming each figure that misses).
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "eval/figures.hpp"
#include "eval/report.hpp"
#include "scenarios/io_util.hpp"

namespace lct::app {
namespace {

struct EvalCliOptions {
  std::string sequence, track, compare, out, plots, model;
  bool gate = false;
};

int run_eval(const EvalCliOptions& opt) {
  eval::EvalOptions options;
  options.sequence = opt.sequence;
  options.track = opt.track;
  options.compare = opt.compare;
  options.model = opt.model;
  const std::filesystem::path out =
      opt.out.empty() ? std::filesystem::path(opt.track).parent_path() / "report.json" : std::filesystem::path(opt.out);
  // Every output is checked before the first is written.
  check_output_directory(out.parent_path(), "--out");
  if (std::filesystem::is_directory(out)) throw InputError("--out: " + out.string() + ": is a directory (expected the report.json file to write)");
  if (!opt.plots.empty()) check_output_directory(opt.plots, "--plots");
  const eval::EvalInputs inputs = eval::load_eval_inputs(options);
  if (opt.gate && !inputs.has_scenario) {
    throw InputError("--gate: " + (options.sequence / "scenario.json").string() + " not found (the gates live in the scenario)");
  }
  const eval::Report report = eval::make_report(inputs, opt.gate);
  eval::write_report(report, out);
  std::cout << eval::report_summary(report);
  std::cout << "report: " << out.string() << "\n";
  if (!opt.plots.empty()) {
    const auto written = eval::write_figures(report, inputs.mechanism, opt.plots, "track", opt.compare.empty() ? "" : "compare");
    std::cout << "plots: " << written.size() << " PNG in " << opt.plots << "\n";
  }
  if (opt.gate) {
    std::string missed;
    for (const eval::GateCheck& c : report.gates) {
      if (c.pass) continue;
      missed += (missed.empty() ? "" : ", ") + c.figure;
    }
    if (report.gates.empty()) std::cout << "gates: the scenario sets no thresholds\n";
    if (!missed.empty()) {
      std::cerr << "lctrack eval: gate missed: " << missed << "\n";
      return kExitGateMissed;
    }
  }
  return kExitOk;
}

std::function<int()> setup_eval(CLI::App& app) {
  auto opt = std::make_shared<EvalCliOptions>();
  CLI::App* sub = app.add_subcommand("eval", "Evaluate a track against ground truth: report.json, plots, CI gates");
  sub->add_option("--sequence", opt->sequence, "sequence directory (scenario.json, gt.json when synthetic)")->required();
  sub->add_option("--track", opt->track, "track.json to evaluate")->required();
  sub->add_option("--compare", opt->compare, "a second track of the same sequence (e.g. --constraints off), reported under \"compare\"");
  sub->add_option("--out", opt->out, "report.json to write (default: beside --track)");
  sub->add_option("--plots", opt->plots, "directory for the PNG plots");
  sub->add_flag("--gate", opt->gate, "check the scenario's gate thresholds; exit 3 when one is missed");
  sub->add_option("--model", opt->model, "mechanism or scenario file of the model (default SEQUENCE/scenario.json)");
  return [opt] { return run_eval(*opt); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("eval", lct::app::setup_eval);
