#include "scenarios/json_read.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"

namespace lct::json_read {

void check_nesting(const std::string& text, const std::string& source) {
  enum class In { kCode, kString, kLineComment, kBlockComment } in = In::kCode;
  int depth = 0;
  std::size_t line = 1, column = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if (c == '\n') {
      ++line;
      column = 0;
    } else {
      ++column;
    }
    switch (in) {
      case In::kString:
        if (c == '\\') {
          ++i;  // the escaped character
          ++column;
        } else if (c == '"') {
          in = In::kCode;
        }
        break;
      case In::kLineComment:
        if (c == '\n') in = In::kCode;
        break;
      case In::kBlockComment:
        if (c == '*' && next == '/') {
          ++i;
          ++column;
          in = In::kCode;
        }
        break;
      case In::kCode:
        if (c == '"') {
          in = In::kString;
        } else if (c == '/' && (next == '/' || next == '*')) {
          in = next == '/' ? In::kLineComment : In::kBlockComment;
          ++i;
          ++column;
        } else if (c == '[' || c == '{') {
          if (++depth > limits::kMaxJsonDepth) {
            throw InputError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                             ": JSON nested too deep: expected at most " + std::to_string(limits::kMaxJsonDepth) +
                             " levels of arrays and objects");
          }
        } else if (c == ']' || c == '}') {
          --depth;  // unbalanced text is the parser's to report
        }
        break;
    }
  }
}

json parse_text(const std::string& text, const std::string& file) {
  check_nesting(text, file);
  try {
    return json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    // e.byte is the 1-based offset of the offending character.
    std::size_t line = 1, column = 1;
    const std::size_t end = std::min<std::size_t>(e.byte > 0 ? e.byte - 1 : 0, text.size());
    for (std::size_t i = 0; i < end; ++i) {
      if (text[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string what = e.what();
    // nlohmann's text: "[json.exception.parse_error.101] parse error at line L, column C: ..."
    const std::size_t colon = what.find(": ", what.find("parse error"));
    if (colon != std::string::npos) what = what.substr(colon + 2);
    std::ostringstream os;
    os << file << ":" << line << ":" << column << ": malformed JSON: " << what;
    throw InputError(os.str());
  } catch (const json::exception& e) {
    // e.g. out_of_range.406 for a number that overflows a double (JSON has no
    // infinity): no position is reported by the parser.
    throw InputError(file + ": malformed JSON: " + e.what() + " (expected finite numbers)");
  }
}

json parse_file(const std::filesystem::path& path) { return parse_text(read_text_file(path), path.string()); }

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
std::string join(const std::string& path, std::size_t index) { return path + "[" + std::to_string(index) + "]"; }

void fail(const Context& ctx, const std::string& path, const std::string& what) {
  throw InputError(ctx.file + ": " + (path.empty() ? std::string("(root)") : path) + ": " + what);
}

namespace {
std::string type_name(const json& j) { return j.type_name(); }
}  // namespace

void expect_object(const Context& ctx, const json& j, const std::string& path,
                   std::initializer_list<const char*> known) {
  expect_object(ctx, j, path, std::vector<std::string>(known.begin(), known.end()));
}

void expect_object(const Context& ctx, const json& j, const std::string& path,
                   const std::vector<std::string>& known) {
  if (!j.is_object()) fail(ctx, path, "expected an object, got " + type_name(j));
  for (auto it = j.begin(); it != j.end(); ++it) {
    bool ok = false;
    for (const std::string& k : known) ok = ok || it.key() == k;
    if (!ok && ctx.warnings) {
      ctx.warnings->push_back(ctx.file + ": " + join(path, it.key()) + ": unknown key (ignored)");
    }
  }
}

const json& require(const Context& ctx, const json& obj, const std::string& path,
                    const std::string& key, const std::string& expected) {
  const auto it = obj.find(key);
  if (it == obj.end()) fail(ctx, join(path, key), "missing required field (expected " + expected + ")");
  return *it;
}

const json* optional(const json& obj, const std::string& key) {
  const auto it = obj.find(key);
  return it == obj.end() ? nullptr : &*it;
}

double number(const Context& ctx, const json& j, const std::string& path) {
  if (!j.is_number()) fail(ctx, path, "expected a number, got " + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(ctx, path, "expected a finite number");
  return v;
}

double number_or(const Context& ctx, const json& obj, const std::string& path, const std::string& key,
                 double fallback) {
  const json* j = optional(obj, key);
  return j ? number(ctx, *j, join(path, key)) : fallback;
}

int integer(const Context& ctx, const json& j, const std::string& path) {
  if (!j.is_number_integer()) fail(ctx, path, "expected an integer, got " + type_name(j));
  const auto v = j.get<long long>();
  if (v < -2147483647LL || v > 2147483647LL) fail(ctx, path, "integer out of range");
  return static_cast<int>(v);
}

int integer_or(const Context& ctx, const json& obj, const std::string& path, const std::string& key,
               int fallback) {
  const json* j = optional(obj, key);
  return j ? integer(ctx, *j, join(path, key)) : fallback;
}

bool boolean_or(const Context& ctx, const json& obj, const std::string& path, const std::string& key,
                bool fallback) {
  const json* j = optional(obj, key);
  if (!j) return fallback;
  if (!j->is_boolean()) fail(ctx, join(path, key), "expected true or false, got " + type_name(*j));
  return j->get<bool>();
}

std::string string(const Context& ctx, const json& j, const std::string& path) {
  if (!j.is_string()) fail(ctx, path, "expected a string, got " + type_name(j));
  return j.get<std::string>();
}

std::string string_or(const Context& ctx, const json& obj, const std::string& path, const std::string& key,
                      const std::string& fallback) {
  const json* j = optional(obj, key);
  return j ? string(ctx, *j, join(path, key)) : fallback;
}

std::vector<double> numbers(const Context& ctx, const json& j, const std::string& path, int size) {
  if (!j.is_array()) fail(ctx, path, "expected an array of " + (size >= 0 ? std::to_string(size) + " " : std::string()) + "numbers, got " + type_name(j));
  if (size >= 0 && static_cast<int>(j.size()) != size) {
    fail(ctx, path, "expected " + std::to_string(size) + " numbers, got " + std::to_string(j.size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < j.size(); ++i) out.push_back(number(ctx, j[i], join(path, i)));
  return out;
}

Vec3 vec3(const Context& ctx, const json& j, const std::string& path) {
  const std::vector<double> v = numbers(ctx, j, path, 3);
  return Vec3(v[0], v[1], v[2]);
}

Vec3 direction(const Context& ctx, const json& j, const std::string& path) {
  const Vec3 d = vec3(ctx, j, path);
  if (d.norm() < 1e-12) fail(ctx, path, "expected a non-zero direction, got [0, 0, 0]");
  return d.normalized();
}

SE3 rigid_row_major(const Context& ctx, const json& j, const std::string& path) {
  const std::vector<double> v = numbers(ctx, j, path, 16);
  Mat4 m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = v[static_cast<std::size_t>(4 * r + c)];
  const Mat3 R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() > 1e-6 || R.determinant() < 0) {
    fail(ctx, path, "expected a rigid motion: the top-left 3x3 block must be a rotation (orthonormal, det +1)");
  }
  if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9) {
    fail(ctx, path, "expected the last row of a rigid motion to be [0, 0, 0, 1]");
  }
  SE3 T = SE3::Identity();
  T.matrix() = m;
  return T;
}

SE3 pose(const Context& ctx, const json& j, const std::string& path) {
  expect_object(ctx, j, path, {"position_m", "rpy_deg", "matrix"});
  if (const json* m = optional(j, "matrix")) {
    if (optional(j, "position_m") || optional(j, "rpy_deg")) {
      fail(ctx, path, "expected either \"matrix\" or \"position_m\"/\"rpy_deg\", not both");
    }
    return rigid_row_major(ctx, *m, join(path, "matrix"));
  }
  SE3 T = SE3::Identity();
  if (const json* p = optional(j, "position_m")) T.translation() = vec3(ctx, *p, join(path, "position_m"));
  if (const json* r = optional(j, "rpy_deg")) {
    const Vec3 rpy = vec3(ctx, *r, join(path, "rpy_deg")) * (M_PI / 180.0);
    T.linear() = rotation_from_rpy(rpy);
  }
  return T;
}

namespace {
void dump_into(const nlohmann::ordered_json& j, int indent, std::string& out) {
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (j.is_object()) {
    if (j.empty()) {
      out += "{}";
      return;
    }
    out += "{\n";
    std::size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      out += pad + "  " + nlohmann::ordered_json(it.key()).dump() + ": ";
      dump_into(it.value(), indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "}";
  } else if (j.is_array()) {
    bool flat = true;
    for (const auto& e : j) flat = flat && !e.is_structured();
    if (flat) {
      out += j.dump();
      return;
    }
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad + "  ";
      dump_into(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += pad + "]";
  } else {
    out += j.dump();
  }
}
}  // namespace

std::string dump_pretty(const nlohmann::ordered_json& j) {
  std::string out;
  dump_into(j, 0, out);
  return out + "\n";
}

json to_row_major(const SE3& T) {
  json a = json::array();
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) a.push_back(T.matrix()(r, c));
  return a;
}

json to_pose(const SE3& T) { return json{{"matrix", to_row_major(T)}}; }

json to_array(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

}  // namespace lct::json_read
