#pragma once
/// Checked reading of JSON documents for the parsers of scenarios/. Every
/// failure throws InputError "<file>: <json path>: <what was expected>"; a
/// key the parser does not know is collected as a warning naming its path.
/// Internal to scenarios/ (components never see JSON).
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/types.hpp"

namespace lct::json_read {

using nlohmann::json;

struct Context {
  std::string file;                   ///< shown first in every message
  std::vector<std::string>* warnings;  ///< unknown keys are appended here
};

/// Parses text (comments allowed: `//` and `/* */`). A syntax error throws
/// InputError "<file>:<line>:<column>: malformed JSON: ..."; text nested
/// too deep is rejected first (check_nesting).
json parse_text(const std::string& text, const std::string& file);

/// Throws InputError "<source>:<line>:<column>: JSON nested too deep:
/// expected at most N levels of arrays and objects" (N =
/// limits::kMaxJsonDepth) when an array or object of `text` opens deeper
/// than that; a scan of the text (strings and comments skipped), so that
/// no recursive parser or copy ever sees such a document. For every JSON
/// text read from outside: files (parse_text), glTF's JSON, `track --set`.
void check_nesting(const std::string& text, const std::string& source);

/// Reads and parses a file (see parse_text).
json parse_file(const std::filesystem::path& path);

/// "a.b", "a[3]", with the root path "" giving just the key.
std::string join(const std::string& path, const std::string& key);
std::string join(const std::string& path, std::size_t index);

[[noreturn]] void fail(const Context& ctx, const std::string& path, const std::string& what);

/// Throws unless `j` is an object; warns about keys not in `known`.
void expect_object(const Context& ctx, const json& j, const std::string& path,
                   std::initializer_list<const char*> known);
void expect_object(const Context& ctx, const json& j, const std::string& path,
                   const std::vector<std::string>& known);

/// The member `key` of object `obj` (at `path`), or a "missing required
/// field" error saying what was expected.
const json& require(const Context& ctx, const json& obj, const std::string& path,
                    const std::string& key, const std::string& expected);
const json* optional(const json& obj, const std::string& key);

double number(const Context& ctx, const json& j, const std::string& path);
double number_or(const Context& ctx, const json& obj, const std::string& path,
                 const std::string& key, double fallback);
int integer(const Context& ctx, const json& j, const std::string& path);
int integer_or(const Context& ctx, const json& obj, const std::string& path,
               const std::string& key, int fallback);
bool boolean_or(const Context& ctx, const json& obj, const std::string& path,
                const std::string& key, bool fallback);
std::string string(const Context& ctx, const json& j, const std::string& path);
std::string string_or(const Context& ctx, const json& obj, const std::string& path,
                      const std::string& key, const std::string& fallback);

/// A list of finite numbers; `size` < 0 accepts any length.
std::vector<double> numbers(const Context& ctx, const json& j, const std::string& path, int size = -1);
Vec3 vec3(const Context& ctx, const json& j, const std::string& path);
/// A finite, non-zero 3-vector, returned normalised.
Vec3 direction(const Context& ctx, const json& j, const std::string& path);
/// 16 finite numbers, row-major, forming a rigid motion (orthonormal
/// rotation, last row 0 0 0 1, to 1e-6).
SE3 rigid_row_major(const Context& ctx, const json& j, const std::string& path);

/// A pose written as {"position_m": [x,y,z], "rpy_deg": [roll,pitch,yaw]}
/// (R = Rz(yaw) Ry(pitch) Rx(roll)) or {"matrix": [16 row-major]}.
SE3 pose(const Context& ctx, const json& j, const std::string& path);

/// Indented JSON text with arrays of numbers / strings kept on one line
/// (keys in insertion order for ordered_json). Numbers round-trip exactly.
std::string dump_pretty(const nlohmann::ordered_json& j);

/// Inverse helpers for writers.
json to_row_major(const SE3& T);
json to_pose(const SE3& T);
json to_array(const Vec3& v);

}  // namespace lct::json_read
