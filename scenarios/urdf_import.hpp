#pragma once
/// URDF import (through urdfdom): a robot description as a mechanism file
/// ("lctrack-mechanism/1"), `lctrack import-urdf`. See scenarios/README.md,
/// "URDF".
///
/// The mapping:
///   - every URDF link becomes a link of the mechanism, its URDF frame the
///     link frame (pose_zero is the link's pose in the root's frame at the
///     zero configuration); the root link is the base;
///   - revolute and continuous joints become revolute joints, prismatic ones
///     prismatic, with their limits (revolute: rad to "limits_deg";
///     prismatic: m to "limits_mm"; continuous: none); the joint's axis and
///     origin become the axis and point in the base frame at zero;
///   - a fixed joint merges its child into the parent: the child's visuals,
///     its own fixed children and the joints below it then hang on the parent
///     (floating and planar joints are refused);
///   - a link's visuals (mesh files with their scale, box, cylinder, sphere;
///     the visual origin) become its mesh: one mesh file alone is referenced
///     in place with a "mesh_transform", anything else (several visuals,
///     merged links, primitives) is joined into one mesh written to
///     "<out stem>_meshes/<link>.glb"; the material's colour becomes the
///     link's "color"; a link without visuals is "hidden".
/// Mesh names are package://NAME/..., file:///... or paths relative to the
/// URDF. A package NAME is found in UrdfImportOptions::packages, then in
/// the folders of ROS_PACKAGE_PATH (a folder NAME in one, or one named
/// NAME), then in the URDF's folder and its ancestors (the same two ways).
///
/// URDF cannot express closed loops, nor lctrack's roles, so a side file
/// (format "lctrack-urdf-extras/1") adds them:
///   {"format": "lctrack-urdf-extras/1",
///    "name": "...",                      // optional, default the robot's name
///    "planar": true,                     // optional
///    "links": {"block": {"role": "static_occluder", "color": [r, g, b]}},
///    "constraints": [...],               // as in a mechanism file, in URDF link frames
///    "assembly": {...}}                  // as in a mechanism file, URDF joint names
/// A constraint on a link merged by a fixed joint is moved onto the link it
/// merged into, its points and directions carried along.
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/mesh.hpp"

namespace lct {

inline constexpr const char* kUrdfExtrasFormat = "lctrack-urdf-extras/1";

struct UrdfImportOptions {
  /// The side file (kUrdfExtrasFormat); empty for none.
  std::filesystem::path extras;
  /// package://NAME resolved to a folder, searched first (`--package NAME=DIR`).
  std::map<std::string, std::filesystem::path> packages;
  /// ROS_PACKAGE_PATH's value: ':'-separated folders, searched second.
  std::string ros_package_path;
};

/// A URDF converted, before anything is written.
struct UrdfConversion {
  /// The mechanism file's content; mesh paths relative to the output's folder.
  nlohmann::ordered_json mechanism;
  /// The joined meshes to write (absolute path in "<out stem>_meshes/", mesh).
  std::vector<std::pair<std::filesystem::path, TriMesh>> joined_meshes;
  /// What a user should know (renamed links, ignored mimic tags, limits
  /// [0, 0], textures not drawn, urdfdom's own warnings), each naming the file.
  std::vector<std::string> warnings;
  int urdf_links = 0;
  int merged_links = 0;  ///< URDF links merged into their parents by fixed joints
};

/// Reads `urdf` (and options.extras) and converts it for a mechanism file to
/// be written at `out`. Loads every mesh it names (to check it, and to join
/// meshes). Throws InputError naming the file, the URDF element (e.g.
/// "joint 'rod': axis") or the extras' JSON path, and what was expected.
UrdfConversion convert_urdf(const std::filesystem::path& urdf, const std::filesystem::path& out,
                            const UrdfImportOptions& options);

/// convert_urdf, then writes the joined meshes and the mechanism file at
/// `out`, after the mechanism has passed load_mechanism's own checks
/// (constraints and assembly errors name the extras file and their JSON
/// path). The meshes are staged and checked beside their folder, then
/// renamed into it: on failure nothing is left behind, and an earlier
/// import's `out` and meshes are untouched.
UrdfConversion import_urdf(const std::filesystem::path& urdf, const std::filesystem::path& out,
                           const UrdfImportOptions& options);

}  // namespace lct
