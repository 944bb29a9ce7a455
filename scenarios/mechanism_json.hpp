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

/// The mechanism object, mesh paths written relative to `dir`.
nlohmann::ordered_json mechanism_to_json(const MechanismModel& model, const std::filesystem::path& dir);

}  // namespace lct
