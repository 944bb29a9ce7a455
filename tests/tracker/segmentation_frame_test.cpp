// Segmentation alone on one real synthetic frame (issue 6): a cluttered,
// noisy piston frame written by synth, the prior Φ0 the projection of a state
// 5° off in the crank angle (rendered like the tracker does, tracked links
// only, the engine block hiding what is behind it). The result must reach
// IoU >= 0.9 with the ground-truth mask of the tracked links and beat the
// prior's IoU.
#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "render/link_models.hpp"
#include "render/renderer.hpp"
#include "scenarios/ground_truth.hpp"
#include "scenarios/scenario.hpp"
#include "core/kinematics.hpp"
#include "synth/synthesizer.hpp"
#include "tracker/image_ops.hpp"
#include "tracker/segmentation.hpp"
#include "tests/tracker/test_sequences.hpp"

namespace lct {
namespace {

namespace fs = std::filesystem;

/// Mask (255) of the tracked links in a ground-truth label image (k + 1 for link k).
cv::Mat tracked_mask(const cv::Mat& labels, const Mechanism& mechanism) {
  cv::Mat out(labels.size(), CV_8UC1, cv::Scalar(0));
  for (int k = 0; k < mechanism.num_links(); ++k) {
    if (mechanism.links[k].role != LinkRole::kTracked) continue;
    out.setTo(255, labels == k + 1);
  }
  return out;
}

}  // namespace

TEST_CASE("segmentation of a synth frame from a prior 5 deg off in the crank reaches IoU >= 0.9 and beats the prior",
          "[tracker][segmentation]") {
  const Scenario scenario = test::clutter_scenario("piston", 40, 320, 240);
  synth::SynthOptions so;
  so.out = fs::path(LCTRACK_TRACKER_TMP) / "segmentation_frame";
  fs::remove_all(so.out);
  so.shard_index = 0;
  so.shard_count = 40;  // frame 0 only: the test needs one frame
  synth::synthesize(scenario, so);

  const int crank = scenario.mechanism_model().joint_index("crank");
  REQUIRE(crank >= 0);
  render::Renderer renderer(320, 240);
  renderer.set_links(render::link_models(scenario.mechanism, scenario.link_meshes));
  render::RenderRequest request;
  request.color = false;
  request.depth = false;
  request.tracked_ids_only = true;

  Segmenter segmenter;
  for (double offset_deg : {5.0, -5.0}) {
    const State truth = ground_truth_state(scenario, 0);
    // The prior: the crank 5° off, the other joints assembled for it (the
    // constrained model a tracker would project).
    VecX driving(1);
    driving[0] = truth.theta[crank] + offset_deg * std::numbers::pi / 180.0;
    const State prior_state =
        assemble_from_guess(scenario.mechanism, scenario.assembly, truth.T_world_base, driving, "test prior");
    ChainData data = make_chain_data(scenario.mechanism);
    forward_kinematics(scenario.mechanism, prior_state, data);
    for (int c = 0; c < 2; ++c) {
      const cv::Mat image = cv::imread((so.out / ("cam" + std::to_string(c)) / "000000.png").string());
      const cv::Mat labels =
          cv::imread((so.out / ("mask" + std::to_string(c)) / "000000.png").string(), cv::IMREAD_UNCHANGED);
      REQUIRE_FALSE(image.empty());
      const cv::Mat truth_mask = tracked_mask(labels, scenario.mechanism);
      const render::RenderOutput r = renderer.render(scenario.cameras[c].camera, data.T_world_link, request);
      const cv::Mat prior_mask = foreground_mask(r.ids);
      REQUIRE(cv::countNonZero(prior_mask) > 200);
      const cv::Rect roi = expand_roi(cv::boundingRect(prior_mask), TrackerOptions().roi_margin_px, image.size());
      const cv::Mat phi0 = signed_distance(prior_mask(roi));
      const SegmentationResult result = segmenter.segment(image, phi0, roi);
      REQUIRE(result.evolved);
      cv::Mat segmented(image.size(), CV_8UC1, cv::Scalar(0));
      result.mask.copyTo(segmented(roi));
      const double iou_prior = silhouette_iou(prior_mask > 0, truth_mask > 0);
      const double iou_result = silhouette_iou(segmented > 0, truth_mask > 0);
      INFO("camera " << c << ", crank offset " << offset_deg << " deg: IoU prior " << iou_prior << ", segmented "
                     << iou_result);
      CHECK(iou_result >= 0.9);
      CHECK(iou_result > iou_prior);
    }
  }
}

}  // namespace lct
