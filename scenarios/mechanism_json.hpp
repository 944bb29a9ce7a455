#pragma once
/// JSON side of mechanism files, shared by mechanism_io.cpp and scenario.cpp
/// (a scenario may embed its mechanism). Internal to scenarios/.
#include <filesystem>
#include <string>

#include "scenarios/json_read.hpp"
#include "scenarios/mechanism_io.hpp"

namespace lct {

/// Parses a mechanism object at JSON path `path` (mesh paths relative to
/// `base_dir`) and validates it.
MechanismModel parse_mechanism_json(const json_read::Context& ctx, const nlohmann::json& j,
                                    const std::string& path, const std::filesystem::path& base_dir);

/// A link object's "role" (absent: tracked); anything but "tracked",
/// "static_occluder" or "hidden" fails naming `path`.role.
LinkRole parse_link_role(const json_read::Context& ctx, const nlohmann::json& link, const std::string& path);
/// The name a file gives a role (the inverse of parse_link_role).
const char* link_role_name(LinkRole role);
/// A link's "color" at `path`: three linear RGB components in [0, 1].
Vec3 parse_link_color(const json_read::Context& ctx, const nlohmann::json& color, const std::string& path);

/// A link's "mesh_transform" object: only what differs from the identity
/// (a uniform scale as one number).
nlohmann::ordered_json mesh_transform_to_json(const MeshTransform& t);

/// The mechanism object, mesh paths written relative to `dir`.
nlohmann::ordered_json mechanism_to_json(const MechanismModel& model, const std::filesystem::path& dir);

}  // namespace lct
