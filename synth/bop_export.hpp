#pragma once
/// `lctrack export-bop`: a synthesised sequence as a BOP dataset (the
/// BOP-scenewise format of the BOP toolkit; docs/bop.md is the contract).
/// Every link with a mesh becomes an object (models/obj_OBJID.ply in mm,
/// centred on its bounding box, with vertex normals and colours); each
/// camera becomes a scene of its own (scene ids scene_id, scene_id + 1, ...
/// in camera order), with rgb/, depth/, mask/ (each object rendered alone),
/// mask_visib/ (the sequence's labels), scene_camera.json, scene_gt.json,
/// scene_gt_info.json and lctrack's scene_joints.json (joint values, the
/// mechanism and its constraints). Object ids are kept in the dataset's
/// lctrack_objects.json: the same link of the same mechanism keeps its id
/// across exports into one dataset (and must keep its model).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace lct::synth {

struct BopExportOptions {
  std::filesystem::path sequence;  ///< a complete synth sequence directory (gt.json, maskN/)
  std::filesystem::path dataset;   ///< the BOP dataset's root (created when absent)
  std::string split = "test";      ///< the split folder: letters, digits and '_', e.g. test, train_synth
  int scene_id = 1;                ///< scene of camera 0; camera c is scene_id + c
  bool force = false;              ///< replace scenes that exist already
  int threads = 0;                 ///< PNG encoder threads; 0 = one per core
};

struct BopExportProgress {
  int images_done = 0;   ///< over all scenes
  int images_total = 0;
  double seconds = 0.0;
};

struct BopExportSummary {
  std::filesystem::path dataset;
  std::string split;
  int first_scene = 0;
  int scenes = 0;
  int images_per_scene = 0;
  std::vector<int> obj_ids;     ///< one per object link, in link order
  int new_objects = 0;          ///< models this export added to the dataset
  bool depth_rendered = false;  ///< some camera had no depth images: rendered exact depth
  double seconds = 0.0;
  std::string one_line() const;
};

/// Exports the sequence. Throws InputError (nothing of the dataset changed)
/// for an unfinished or non-synthetic sequence (no gt.json), a camera with
/// lens distortion or skew (BOP's cameras are pinholes), a scene that
/// exists without force, a split or scene id out of range, a link whose
/// model differs from the one the dataset has for it, a malformed registry.
/// A scene is written under a temporary name and renamed into place when
/// complete; models, models_info.json and the registry are updated under a
/// lock (DATASET/.lctrack-bop.lock), so exports into one dataset may run at once.
BopExportSummary export_bop(const BopExportOptions& options,
                            const std::function<void(const BopExportProgress&)>& progress = {});

}  // namespace lct::synth
