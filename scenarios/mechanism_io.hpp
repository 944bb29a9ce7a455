#pragma once
/// Mechanism files (format "lctrack-mechanism/1", see scenarios/README.md):
/// links with meshes, roles and joints, constraints, and the assembly guess.
/// Parsing lives here; components receive the validated structs.
#include <filesystem>
#include <string>
#include <vector>

#include "core/mechanism.hpp"
#include <opencv2/core.hpp>

#include "core/mesh.hpp"
#include "scenarios/mesh_io.hpp"

namespace lct {

/// The "format" of each lctrack model file: a mechanism, a scenario (a
/// mechanism in a synthetic scene) and a tracking model for a recording (a
/// mechanism and tracker options, scenarios/scenario.hpp load_tracking_model).
inline constexpr const char* kMechanismFormat = "lctrack-mechanism/1";
inline constexpr const char* kScenarioFormat = "lctrack-scenario/1";
inline constexpr const char* kTrackingModelFormat = "lctrack-model/1";

/// A character a link's name may hold: letters, digits, '_', '-', '.' (a
/// name also names its mesh's copy in a sequence's meshes/; it may not
/// start with '.' and has 1..64 characters).
bool is_link_name_char(char ch);

/// The deterministic start of the ground-truth assembly solve: for the driving
/// joint values d, θ_guess = offset + gain · d (internal units: rad, m; gain
/// is num_joints × num_driving, dimensionless for revolute-by-revolute). The
/// driving joints' own entries are replaced by d. Because the guess depends on
/// d only, frame k never depends on other frames, and it selects the branch
/// (e.g. the side the connecting rod's elbow is on).
///
/// With `continuation`, the guess is instead the fixed reference
/// configuration guess_offset (driving joints included, gains not allowed):
/// core's assemble() then follows the driving values from the reference to the
/// target in small steps, keeping the reference's branch over any range (e.g.
/// a four-bar's crank turning many times), at a cost growing with the
/// distance from the reference.
struct AssemblySpec {
  std::vector<int> driving_joints;  ///< joint indices
  VecX guess_offset;                ///< size num_joints (rad or m)
  MatX guess_gain;                  ///< num_joints × driving_joints.size()
  bool continuation = false;

  /// θ_guess for the driving values (size driving_joints.size()).
  VecX initial_guess(const VecX& driving_values) const;
};

/// A mechanism with its meshes: what a mechanism file describes.
struct MechanismModel {
  Mechanism mechanism;
  /// One mesh per link, in the link frame (metres); empty for a hidden link
  /// without a mesh. base_color is the file's "color" when given, else the
  /// mesh's own.
  std::vector<TriMesh> link_meshes;
  /// Each link's base colour texture (CV_8UC3 BGR, sRGB-encoded, row 0 the
  /// top), drawn with link_meshes[k].texcoords and multiplied by its
  /// base_color; an empty Mat for an untextured link (scenarios/gltf_io.hpp).
  /// May be shorter than the links (a model built in code): a missing entry
  /// is an untextured link.
  std::vector<cv::Mat> link_textures;
  /// Absolute path of each link's mesh file (empty when none).
  std::vector<std::filesystem::path> link_mesh_files;
  /// Each link's "mesh_transform" (identity when none; may be shorter than
  /// the links: a missing entry is the identity). link_meshes already have
  /// it applied; it is kept to write the file back as it was read.
  std::vector<MeshTransform> link_mesh_transforms;
  /// True when the link's colour comes from the mechanism file ("color").
  std::vector<bool> link_color_given;
  AssemblySpec assembly;
  /// Index of the link / joint with that name, or -1.
  int link_index(const std::string& name) const;
  int joint_index(const std::string& name) const;
};

/// Loads and validates a mechanism file (or the mechanism of a scenario
/// file, "lctrack-scenario/1"); mesh paths are relative to its folder. Unknown keys are appended to `warnings` (when given) with their
/// JSON path. Throws InputError naming the file, the JSON path and what was
/// expected.
MechanismModel load_mechanism(const std::filesystem::path& path,
                              std::vector<std::string>* warnings = nullptr);

/// Writes a mechanism file (mesh paths written relative to the file's folder;
/// the meshes themselves are not written). Atomic (temporary name + rename).
void save_mechanism(const MechanismModel& model, const std::filesystem::path& path);

}  // namespace lct
