/// `lctrack export-bop --sequence SEQ --out DATASET [--split S] [--scene-id N]`:
/// a synthesised sequence as a BOP dataset (synth/bop_export.hpp, docs/bop.md).

#include <cstdio>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "apps/progress_line.hpp"
#include "synth/bop_export.hpp"

namespace lct::app {
namespace {

std::function<int()> setup(CLI::App& app) {
  auto options = std::make_shared<synth::BopExportOptions>();
  CLI::App* sub = app.add_subcommand(
      "export-bop",
      "Export a synthesised sequence as a BOP dataset: models/, one scene per camera with rgb/, depth/, mask/, "
      "mask_visib/, scene_camera/gt/gt_info.json and the joints in scene_joints.json (docs/bop.md)");
  sub->add_option("--sequence", options->sequence, "A complete sequence directory written by lctrack synth")->required();
  sub->add_option("--out", options->dataset, "The BOP dataset's root folder (created, or added to)")->required();
  sub->add_option("--split", options->split, "Split folder: test (default), train, val, or NAME_TYPE");
  sub->add_option("--scene-id", options->scene_id, "Scene id of camera 0; camera c is SCENE_ID + c (default 1)");
  sub->add_option("--threads", options->threads, "PNG encoder threads (default: number of cores)");
  sub->add_flag("--force", options->force, "Replace scenes of these ids that exist already");
  return [options]() {
    ProgressLine line;
    auto progress = [&line](const synth::BopExportProgress& p) {
      line.show("export-bop: %d/%d images, %.1f s", p.images_done, p.images_total, p.seconds);
    };
    const synth::BopExportSummary summary = synth::export_bop(*options, progress);
    line.finish();
    std::cout << summary.one_line() << "\n";
    return kExitOk;
  };
}

}  // namespace

LCTRACK_REGISTER_COMMAND("export-bop", setup);

}  // namespace lct::app
