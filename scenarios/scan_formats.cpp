#include "scenarios/scan_formats.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "core/error.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/mesh_io.hpp"

static_assert(std::endian::native == std::endian::little, "the PLY and STL readers assume a little-endian host");

namespace lct {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw InputError(path.string() + ": " + what);
}

/// The words of a text, separated by blanks (space, tab, CR, LF), one at a
/// time: no copy and no list of them, so a line of a gigabyte costs no more
/// than the words read from it. line() is the line of the last word (from 1).
class Words {
 public:
  explicit Words(std::string_view text) : text_(text) {}
  /// The next word; empty at the end of the text.
  std::string_view next() {
    while (pos_ < text_.size() && is_blank(text_[pos_])) line_ += text_[pos_++] == '\n';
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_blank(text_[pos_])) ++pos_;
    return text_.substr(start, pos_ - start);
  }
  /// Reads up to N words into *out; returns how many (N: there may be more).
  template <std::size_t N>
  std::size_t next(std::array<std::string_view, N>* out) {
    std::size_t n = 0;
    while (n < N && !((*out)[n] = next()).empty()) ++n;
    return n;
  }
  /// Skips what is left of the current line.
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }
  long long line() const { return line_; }

 private:
  static bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }
  std::string_view text_;
  std::size_t pos_ = 0;
  long long line_ = 1;
};

/// A whole word as a number (std::from_chars: no locale); nullopt when the
/// word is not one, or only begins with one.
std::optional<double> whole_number(std::string_view w) {
  double x = 0.0;
  const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), x);
  if (ec != std::errc() || end != w.data() + w.size() || w.empty()) return std::nullopt;
  return x;
}

/// The largest coordinate magnitude a mesh file may give: a float holds up
/// to 3.4e38, and this leaves room for an edge's difference of two of them.
constexpr double kMaxCoordinate = 3e38;

/// A whole word as a finite coordinate of at most kMaxCoordinate.
std::optional<float> finite_float(std::string_view w) {
  const std::optional<double> x = whole_number(w);
  if (!x || !std::isfinite(*x) || std::abs(*x) > kMaxCoordinate) return std::nullopt;
  return static_cast<float>(*x);
}

/// A PLY scalar type: its byte size (0 for an unknown name) and whether it
/// is an integer type.
struct PlyType {
  int size = 0;
  bool integer = true;
  bool is_signed = true;
};

PlyType ply_type(std::string_view t) {
  if (t == "char" || t == "int8") return {1, true, true};
  if (t == "uchar" || t == "uint8") return {1, true, false};
  if (t == "short" || t == "int16") return {2, true, true};
  if (t == "ushort" || t == "uint16") return {2, true, false};
  if (t == "int" || t == "int32") return {4, true, true};
  if (t == "uint" || t == "uint32") return {4, true, false};
  if (t == "float" || t == "float32") return {4, false, true};
  if (t == "double" || t == "float64") return {8, false, true};
  return {};
}

struct PlyProperty {
  std::string name;
  PlyType type;        // the value's, or a list's items'
  PlyType count_type;  // size 0: not a list
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> properties;
};

/// Reads the values of a PLY body one after the other, binary (either byte
/// order) or ascii (numbers separated by blanks and line ends), each read
/// checked against the end of the file.
class PlyBody {
 public:
  PlyBody(const std::filesystem::path& path, const std::string& bytes, std::size_t begin, int format)
      : path_(path), bytes_(bytes), pos_(begin), format_(format), words_(std::string_view(bytes).substr(begin)) {}

  /// What a value is, for an error: "face 3's vertex_indices count".
  struct Where {
    const std::string& element;
    long long instance;
    const std::string& property;
    bool count;
    std::string str() const { return element + " " + std::to_string(instance) + "'s " + property + (count ? " count" : ""); }
  };

  /// The next value of type `t`.
  double next(const PlyType& t, const Where& what) {
    if (format_ == 0) return next_ascii(t, what);
    if (pos_ + static_cast<std::size_t>(t.size) > bytes_.size()) {
      fail(path_, "not a loadable PLY file: the file ends inside " + what.str() + " (expected the body the header announces)");
    }
    unsigned char b[8];
    std::memcpy(b, bytes_.data() + pos_, static_cast<std::size_t>(t.size));
    pos_ += static_cast<std::size_t>(t.size);
    if (format_ == 2) std::reverse(b, b + t.size);  // big endian (the host is little-endian, as the build checks)
    const auto as = [&](auto v) {
      std::memcpy(&v, b, sizeof(v));
      return static_cast<double>(v);
    };
    if (!t.integer) return t.size == 4 ? as(float{}) : as(double{});
    switch (t.size) {
      case 1: return t.is_signed ? as(std::int8_t{}) : as(std::uint8_t{});
      case 2: return t.is_signed ? as(std::int16_t{}) : as(std::uint16_t{});
      default: return t.is_signed ? as(std::int32_t{}) : as(std::uint32_t{});
    }
  }

 private:
  double next_ascii(const PlyType& t, const Where& what) {
    const std::string_view word = words_.next();
    if (word.empty()) fail(path_, "not a loadable PLY file: the file ends before " + what.str() + " (expected the body the header announces)");
    const std::optional<double> x = whole_number(word);
    const double bits = 8.0 * t.size;  // an integer type's range
    const double lo = t.is_signed ? -std::exp2(bits - 1) : 0.0, hi = t.is_signed ? std::exp2(bits - 1) - 1 : std::exp2(bits) - 1;
    if (!x || (t.integer && (*x != std::floor(*x) || *x < lo || *x > hi))) {
      fail(path_, "not a loadable PLY file: " + what.str() + " is '" + std::string(word.substr(0, 32)) + "' (expected " +
                      (t.integer ? "an integer in " + std::to_string(static_cast<long long>(lo)) + ".." + std::to_string(static_cast<long long>(hi))
                                 : std::string("a number")) + ")");
    }
    return *x;
  }

  const std::filesystem::path& path_;
  const std::string& bytes_;
  std::size_t pos_;  // binary
  int format_;       // 0 ascii, 1 binary little endian, 2 binary big endian
  Words words_;      // ascii
};

/// A file's normal as a unit vector (normalised in double), or none when it
/// is not finite or has no direction.
std::optional<Eigen::Vector3f> unit_normal(const Eigen::Vector3f& n) {
  const Eigen::Vector3d d = n.cast<double>();
  const double len = d.norm();
  if (!std::isfinite(len) || !(len > 0.0)) return std::nullopt;
  return (d / len).cast<float>();
}

/// A reader's last step: identical vertices joined, the structure checked
/// (indices in range), normals computed when the file gave none.
TriMesh finished(TriMesh mesh, const std::filesystem::path& path) {
  join_identical_vertices(mesh);
  check_mesh(mesh, path.string());
  if (mesh.normals.empty()) compute_vertex_normals(mesh);
  return mesh;
}

}  // namespace

/// Merges vertices with the same position, normal and texture coordinates
/// (bit for bit): an STL or a triangle soup gives every triangle its own
/// three; a texture seam (one position, two texture coordinates) stays two.
void join_identical_vertices(TriMesh& mesh) {
  struct Key {
    std::array<float, 8> v;
    bool operator==(const Key& o) const { return std::memcmp(v.data(), o.v.data(), sizeof(v)) == 0; }
  };
  struct Hash {
    std::size_t operator()(const Key& k) const {
      std::size_t h = 1469598103934665603ull;
      const auto* b = reinterpret_cast<const unsigned char*>(k.v.data());
      for (std::size_t i = 0; i < sizeof(k.v); ++i) h = (h ^ b[i]) * 1099511628211ull;
      return h;
    }
  };
  const bool normals = mesh.normals.size() == mesh.positions.size();
  const bool texcoords = mesh.texcoords.size() == mesh.positions.size();
  std::unordered_map<Key, std::uint32_t, Hash> index;
  index.reserve(mesh.positions.size());
  std::vector<std::uint32_t> remap(mesh.positions.size());
  TriMesh out;
  out.base_color = mesh.base_color;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    Key key{};
    for (int c = 0; c < 3; ++c) key.v[static_cast<std::size_t>(c)] = mesh.positions[i][c];
    if (normals) for (int c = 0; c < 3; ++c) key.v[static_cast<std::size_t>(3 + c)] = mesh.normals[i][c];
    if (texcoords) for (int c = 0; c < 2; ++c) key.v[static_cast<std::size_t>(6 + c)] = mesh.texcoords[i][c];
    const auto [it, added] = index.emplace(key, static_cast<std::uint32_t>(out.positions.size()));
    if (added) {
      out.positions.push_back(mesh.positions[i]);
      if (normals) out.normals.push_back(mesh.normals[i]);
      if (texcoords) out.texcoords.push_back(mesh.texcoords[i]);
    }
    remap[i] = it->second;
  }
  out.indices.reserve(mesh.indices.size());
  for (const std::uint32_t idx : mesh.indices) out.indices.push_back(remap[idx]);
  mesh = std::move(out);
}

/// Wavefront OBJ, read by lctrack itself (assimp 5.2's OBJ reader crashed on
/// malformed files, docs/reliability.md). Geometry only: `v` (x y z, an
/// optional w or vertex colour ignored), `vn`, and `f` with the corner forms
/// v, v/vt, v//vn and v/vt/vn, indices 1-based or negative (relative);
/// polygons are fanned into triangles. Texture coordinates, groups,
/// materials (an .mtl is never read), smoothing groups, points, lines and
/// free-form statements are skipped; any other statement is an error naming
/// its line. Normals are kept when every corner names one, else computed.
TriMesh load_obj_mesh(const std::filesystem::path& path) {
  const std::string bytes = read_mesh_bytes(path);
  std::vector<Eigen::Vector3f> positions, normals;
  struct Corner {
    long long v, n;  // 0-based; n = -1 without a normal
  };
  std::vector<Corner> corners;  // 3 per triangle
  long long line_no = 0;
  const auto bad = [&](const std::string& what) { fail(path, "not a loadable Wavefront OBJ file: line " + std::to_string(line_no) + ": " + what); };
  const auto number = [&](std::string_view w, const char* what) {
    const std::optional<float> x = finite_float(w);  // kept as a float
    if (!x) bad("'" + std::string(w.substr(0, 32)) + "' is not a finite number (expected the " + what + ")");
    return *x;
  };
  // An index as written (1-based, or negative counting back from the last
  // one defined so far) to a 0-based one; range-checked at the end.
  const auto index = [&](std::string_view w, std::size_t defined, const char* what) -> long long {
    long long k = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), k);
    if (ec != std::errc() || end != w.data() + w.size() || k == 0) {
      bad("'" + std::string(w.substr(0, 32)) + "' is not a " + what + " index (expected 1, 2, ... or -1, -2, ...)");
    }
    if (k < 0) {
      if (k < -static_cast<long long>(defined)) bad(std::string(what) + " index " + std::to_string(k) + " reaches before the first " + what);
      return static_cast<long long>(defined) + k;
    }
    return k - 1;
  };
  static const std::array<std::string_view, 37> kSkipped = {
      "vt", "vp", "o", "g", "s", "mg", "usemtl", "mtllib", "p", "l", "cstype", "deg", "bmat", "step", "curv",
      "curv2", "surf", "parm", "trim", "hole", "scrv", "sp", "end", "con", "lod", "bevel", "c_interp", "d_interp", "shadow_obj",
      "trace_obj", "maplib", "usemap", "ctech", "stech", "call", "csh", "res"};
  std::vector<Corner> face;
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string::npos) eol = bytes.size();
    std::string_view line(bytes.data() + pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (const std::size_t hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    Words words(line);
    const std::string_view statement = words.next();
    if (statement.empty()) continue;
    if (statement == "v") {
      std::array<std::string_view, 8> w;  // x y z [w | r g b [a]]: 3 to 7
      const std::size_t n = words.next(&w);
      if (n < 3 || n > 7) bad("'v' takes x y z (and an optional w or r g b), not " + (n > 7 ? std::string("more than 7") : std::to_string(n)) + " numbers");
      if (static_cast<long long>(positions.size()) >= limits::kMaxMeshVertices) {
        bad("more than " + std::to_string(limits::kMaxMeshVertices) + " vertices (the mesh limit)");
      }
      positions.emplace_back(number(w[0], "x coordinate"), number(w[1], "y coordinate"), number(w[2], "z coordinate"));
      for (std::size_t i = 3; i < n; ++i) number(w[i], "w or colour");
    } else if (statement == "vn") {
      std::array<std::string_view, 4> w;
      if (words.next(&w) != 3) bad("'vn' takes x y z");
      if (static_cast<long long>(normals.size()) >= limits::kMaxMeshVertices) bad("more normals than the mesh limit of vertices");
      normals.emplace_back(number(w[0], "normal's x"), number(w[1], "normal's y"), number(w[2], "normal's z"));
    } else if (statement == "f") {
      face.clear();
      for (std::string_view c = words.next(); !c.empty(); c = words.next()) {
        // Checked as the corners come: a face line of a gigabyte is refused
        // before its corners take more memory than the mesh limit allows.
        if (static_cast<long long>(corners.size() / 3 + face.size()) >= limits::kMaxMeshTriangles + 2) {
          bad("more than " + std::to_string(limits::kMaxMeshTriangles) + " triangles (the mesh limit)");
        }
        const std::size_t s1 = c.find('/');
        Corner corner{index(c.substr(0, s1), positions.size(), "vertex"), -1};
        if (s1 != std::string_view::npos) {
          const std::size_t s2 = c.find('/', s1 + 1);
          if (s2 != std::string_view::npos) {
            if (c.find('/', s2 + 1) != std::string_view::npos) bad("'" + std::string(c.substr(0, 32)) + "' has more than v/vt/vn");
            corner.n = index(c.substr(s2 + 1), normals.size(), "normal");
          }
        }
        face.push_back(corner);
      }
      if (face.size() < 3) bad("a face has at least 3 corners, this one " + std::to_string(face.size()));
      for (std::size_t k = 1; k + 1 < face.size(); ++k) corners.insert(corners.end(), {face[0], face[k], face[k + 1]});
    } else if (std::find(kSkipped.begin(), kSkipped.end(), statement) == kSkipped.end()) {
      bad("unknown statement '" + std::string(statement.substr(0, 32)) + "' (expected v, vn, f or another OBJ statement)");
    }
  }
  if (corners.empty()) fail(path, "the Wavefront OBJ file holds no triangle mesh (expected at least one face 'f')");
  bool with_normals = true;
  for (const Corner& c : corners) {
    if (c.v >= static_cast<long long>(positions.size())) {
      fail(path, "not a loadable Wavefront OBJ file: a face uses vertex " + std::to_string(c.v + 1) + " of " + std::to_string(positions.size()) +
                     " (expected indices in range)");
    }
    if (c.n >= static_cast<long long>(normals.size())) {
      fail(path, "not a loadable Wavefront OBJ file: a face uses normal " + std::to_string(c.n + 1) + " of " + std::to_string(normals.size()) +
                     " (expected indices in range)");
    }
    with_normals = with_normals && c.n >= 0 && unit_normal(normals[static_cast<std::size_t>(c.n)]).has_value();
  }
  // One vertex per corner, then identical ones joined: a vertex with two
  // normals (a sharp edge) stays two vertices.
  TriMesh mesh;
  mesh.positions.reserve(corners.size());
  mesh.indices.reserve(corners.size());
  for (const Corner& c : corners) {
    mesh.indices.push_back(static_cast<std::uint32_t>(mesh.positions.size()));
    mesh.positions.push_back(positions[static_cast<std::size_t>(c.v)]);
    if (with_normals) mesh.normals.push_back(*unit_normal(normals[static_cast<std::size_t>(c.n)]));
  }
  return finished(std::move(mesh), path);
}

/// Stanford PLY, ascii or binary (either byte order), read by lctrack
/// (assimp 5.2's reader crashed on malformed files, docs/reliability.md).
/// The element "vertex" gives x, y, z (and nx, ny, nz when all three are
/// there), the element "face" its list "vertex_indices" (or
/// "vertex_index"); polygons are fanned into triangles, faces of fewer than
/// 3 corners skipped; other elements and properties are read past.
TriMesh load_ply_mesh(const std::filesystem::path& path) {
  const std::string bytes = read_mesh_bytes(path);
  // The header ends at the line "end_header" (CR LF tolerated).
  std::size_t end = 0, body = std::string::npos;
  while ((end = bytes.find("\nend_header", end)) != std::string::npos && end <= 65536) {
    ++end;  // the line's first byte
    const std::size_t after = end + 10;
    if (after == bytes.size() || bytes[after] == '\n') body = std::min(after + 1, bytes.size());
    else if (bytes.compare(after, 2, "\r\n") == 0) body = after + 2;
    if (body != std::string::npos) break;
  }
  if (body == std::string::npos) fail(path, "not a loadable PLY file: no end_header line in the first 64 KiB");
  const std::string_view header(bytes.data(), end);
  int format = 0;
  std::vector<PlyElement> elements;
  int n = 0;
  const auto bad = [&](const std::string& expected) {
    fail(path, "not a loadable PLY file: header line " + std::to_string(n) + ": expected " + expected);
  };
  for (std::size_t pos = 0; pos < header.size();) {
    std::size_t eol = header.find('\n', pos);
    if (eol == std::string_view::npos) eol = header.size();
    std::string_view line = header.substr(pos, eol - pos);
    pos = eol + 1;
    ++n;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    std::array<std::string_view, 6> w;  // the longest line of the grammar has 5 words
    Words words(line);
    const std::size_t nw = words.next(&w);
    if (n == 1) {
      if (line != "ply") bad("'ply'");
      continue;
    }
    if (n == 2) {
      if (nw != 3 || w[0] != "format" || w[2] != "1.0" || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian")) {
        bad("'format ascii|binary_little_endian|binary_big_endian 1.0'");
      }
      format = w[1] == "ascii" ? 0 : w[1] == "binary_little_endian" ? 1 : 2;
      continue;
    }
    if (nw == 0 || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "element") {
      if (nw != 3 || w[2].size() > 10 || w[2].find_first_not_of("0123456789") != std::string_view::npos) bad("'element NAME COUNT'");
      PlyElement e{std::string(w[1]), std::stoll(std::string(w[2])), {}};
      if (e.count > limits::kMaxMeshTriangles) bad("at most " + std::to_string(limits::kMaxMeshTriangles) + " instances of an element");
      elements.push_back(std::move(e));
      continue;
    }
    if (w[0] == "property") {
      if (elements.empty()) bad("an element before its properties");
      if (nw >= 2 && w[1] == "list") {
        const PlyType count = ply_type(nw == 5 ? w[2] : ""), item = ply_type(nw == 5 ? w[3] : "");
        if (count.size == 0 || !count.integer || item.size == 0) bad("'property list COUNT_TYPE ITEM_TYPE NAME', COUNT_TYPE an integer type");
        elements.back().properties.push_back({std::string(w[4]), item, count});
      } else {
        if (nw != 3 || ply_type(w[1]).size == 0) bad("'property TYPE NAME' with a PLY scalar type");
        elements.back().properties.push_back({std::string(w[2]), ply_type(w[1]), {}});
      }
      continue;
    }
    bad("comment, obj_info, element, property or end_header");
  }
  if (n < 2) fail(path, "not a loadable PLY file: expected the lines 'ply' and 'format ...' first");

  // The body, element by element in the header's order.
  PlyBody in(path, bytes, body, format);
  std::vector<Eigen::Vector3f> positions, normals;
  std::vector<long long> corners;  // 3 per triangle
  long long vertex_count = -1;
  std::vector<double> values;
  std::vector<long long> polygon;
  for (const PlyElement& e : elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int xyz[3] = {-1, -1, -1}, nxyz[3] = {-1, -1, -1}, indices = -1;
    for (std::size_t p = 0; p < e.properties.size(); ++p) {
      const PlyProperty& prop = e.properties[p];
      const bool list = prop.count_type.size != 0;
      static constexpr std::array<std::string_view, 3> kXyz = {"x", "y", "z"}, kNxyz = {"nx", "ny", "nz"};
      for (std::size_t k = 0; k < 3; ++k) {
        if (!list && prop.name == kXyz[k]) xyz[k] = static_cast<int>(p);
        if (!list && prop.name == kNxyz[k]) nxyz[k] = static_cast<int>(p);
      }
      if (list && (prop.name == "vertex_indices" || prop.name == "vertex_index")) {
        if (!prop.type.integer) fail(path, "not a loadable PLY file: face." + prop.name + " has items of a floating-point type (expected an integer type)");
        indices = static_cast<int>(p);
      }
    }
    if (is_vertex) {
      if (xyz[0] < 0 || xyz[1] < 0 || xyz[2] < 0) fail(path, "not a loadable PLY file: the element vertex has no property x, y or z");
      if (vertex_count >= 0) fail(path, "not a loadable PLY file: two elements 'vertex'");
      if (e.count > limits::kMaxMeshVertices) fail(path, std::to_string(e.count) + " vertices (expected at most " + std::to_string(limits::kMaxMeshVertices) + ")");
      vertex_count = e.count;
    }
    if (is_face && indices < 0) fail(path, "not a loadable PLY file: the element face has no list vertex_indices");
    const bool with_normals = is_vertex && nxyz[0] >= 0 && nxyz[1] >= 0 && nxyz[2] >= 0;
    if (e.properties.empty()) continue;  // nothing to read, however many instances it counts
    values.assign(e.properties.size(), 0.0);
    for (long long i = 0; i < e.count; ++i) {
      for (std::size_t p = 0; p < e.properties.size(); ++p) {
        const PlyProperty& prop = e.properties[p];
        if (prop.count_type.size == 0) {
          values[p] = in.next(prop.type, {e.name, i, prop.name, false});
          continue;
        }
        const double count = in.next(prop.count_type, {e.name, i, prop.name, true});
        if (count < 0 || count > 1e6) fail(path, "not a loadable PLY file: " + PlyBody::Where{e.name, i, prop.name, false}.str() + " has " + std::to_string(static_cast<long long>(count)) + " items (expected 0 to 1000000)");
        const bool keep = is_face && static_cast<int>(p) == indices;
        if (keep) polygon.clear();
        for (long long k = 0; k < static_cast<long long>(count); ++k) {
          const double v = in.next(prop.type, {e.name, i, prop.name, false});
          if (keep) polygon.push_back(static_cast<long long>(v));
        }
      }
      if (is_vertex) {
        const Eigen::Vector3d p(values[static_cast<std::size_t>(xyz[0])], values[static_cast<std::size_t>(xyz[1])], values[static_cast<std::size_t>(xyz[2])]);
        if (!p.allFinite() || p.cwiseAbs().maxCoeff() > kMaxCoordinate) {
          fail(path, "vertex " + std::to_string(i) + " has a non-finite coordinate (expected finite numbers)");
        }
        positions.push_back(p.cast<float>());
        if (with_normals) {
          normals.emplace_back(static_cast<float>(values[static_cast<std::size_t>(nxyz[0])]), static_cast<float>(values[static_cast<std::size_t>(nxyz[1])]),
                               static_cast<float>(values[static_cast<std::size_t>(nxyz[2])]));
        }
      }
      if (is_face && polygon.size() >= 3) {
        if (static_cast<long long>(corners.size() / 3 + polygon.size() - 2) > limits::kMaxMeshTriangles) {
          fail(path, "more than " + std::to_string(limits::kMaxMeshTriangles) + " triangles (the mesh limit)");
        }
        for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
          for (const long long v : {polygon[0], polygon[k], polygon[k + 1]}) {
            if (v < 0 || v >= vertex_count) {
              fail(path, "face " + std::to_string(i) + " uses vertex " + std::to_string(v) + " of " + std::to_string(std::max(vertex_count, 0LL)) +
                             " (expected indices in range, after the element vertex)");
            }
            corners.push_back(v);
          }
        }
      }
    }
  }
  if (corners.empty()) fail(path, "the PLY file holds no triangle mesh (expected an element face with at least one triangle)");
  TriMesh mesh;
  mesh.positions = std::move(positions);
  mesh.indices.reserve(corners.size());
  for (const long long c : corners) mesh.indices.push_back(static_cast<std::uint32_t>(c));
  bool normals_ok = !normals.empty();
  for (auto& q : normals) {
    const std::optional<Eigen::Vector3f> n = unit_normal(q);
    if (!n) normals_ok = false;
    else q = *n;
  }
  if (normals_ok) mesh.normals = std::move(normals);
  return finished(std::move(mesh), path);
}

/// STL, binary or ascii, read by lctrack (assimp's readers were not safe on
/// malformed files). A file is binary when its size is what its triangle
/// count says (84 + 50 per triangle), even if its header starts with
/// "solid" as some exporters write; else ascii when it starts with "solid".
/// Each triangle keeps its facet normal (flat shading): the normal from its
/// winding, the file's own normal being often zero or stale. Degenerate
/// (zero-area) triangles are dropped.
TriMesh load_stl_mesh(const std::filesystem::path& path) {
  const std::string bytes = read_mesh_bytes(path);
  std::vector<Eigen::Vector3f> corners;  // 3 per triangle
  std::uint32_t count = 0;
  if (bytes.size() >= 84) std::memcpy(&count, bytes.data() + 80, 4);  // little-endian, as the format says (and the host)
  const bool binary = bytes.size() >= 84 && 84 + 50ull * count == bytes.size();
  if (binary) {
    if (count > limits::kMaxMeshTriangles) fail(path, std::to_string(count) + " triangles (expected at most " + std::to_string(limits::kMaxMeshTriangles) + ")");
    corners.reserve(3ull * count);
    for (std::uint32_t t = 0; t < count; ++t) {
      float v[9];
      std::memcpy(v, bytes.data() + 84 + 50ull * t + 12, sizeof(v));
      for (int k = 0; k < 3; ++k) corners.emplace_back(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    }
  } else if (bytes.compare(0, 5, "solid") == 0) {
    // solid [name] { facet normal x y z  outer loop  vertex x y z (3 or more)  endloop  endfacet } endsolid [name]
    Words words(bytes);
    const auto word = [&] { return words.next(); };
    const auto rest_of_line = [&] { words.skip_line(); };
    const auto bad = [&](const std::string& expected, std::string_view got) {
      fail(path, "not a loadable STL file: line " + std::to_string(words.line()) + ": expected " + expected + ", got " +
                     (got.empty() ? std::string("the end of the file") : "'" + std::string(got.substr(0, 32)) + "'"));
    };
    const auto expect = [&](const char* w) {  // w quoted, as bad() shows it
      const std::string_view got = word();
      if (got != std::string_view(w + 1, std::strlen(w) - 2)) bad(w, got);
    };
    const auto number = [&] {
      const std::string_view w = word();
      const std::optional<float> x = finite_float(w);
      if (!x) bad("a finite number", w);
      return *x;
    };
    std::vector<Eigen::Vector3f> loop;
    while (true) {
      std::string_view w = word();
      if (w.empty()) break;
      if (w != "solid") bad("'solid'", w);
      rest_of_line();  // the name
      while (true) {
        w = word();
        if (w.empty()) break;  // no endsolid: the end of the file ends the solid, as assimp read it
        if (w == "endsolid") {
          rest_of_line();
          break;
        }
        if (w != "facet") bad("'facet' or 'endsolid'", w);
        expect("'normal'");
        for (int k = 0; k < 3; ++k) word();  // the file's normal: not used (exporters write nan or -1.#IND for degenerate facets)
        expect("'outer'");
        expect("'loop'");
        loop.clear();
        while ((w = word()) == "vertex") {
          const float x = number(), y = number(), z = number();
          loop.emplace_back(x, y, z);
        }
        if (w != "endloop") bad("'vertex' or 'endloop'", w);
        if (loop.size() < 3) bad("at least 3 vertices in a loop", "endloop");
        expect("'endfacet'");
        if (static_cast<long long>(corners.size() / 3 + loop.size() - 2) > limits::kMaxMeshTriangles) {
          fail(path, "more than " + std::to_string(limits::kMaxMeshTriangles) + " triangles (the mesh limit)");
        }
        for (std::size_t k = 1; k + 1 < loop.size(); ++k) corners.insert(corners.end(), {loop[0], loop[k], loop[k + 1]});
      }
    }
  } else {
    fail(path, "not a loadable STL file: " + std::to_string(bytes.size()) + " bytes, neither ascii ('solid' ...) nor binary (" +
                   (bytes.size() < 84 ? std::string("at least 84 bytes") : "84 + 50 bytes per triangle, " + std::to_string(84 + 50ull * count) + " for the " +
                                                                                  std::to_string(count) + " its header counts") + ")");
  }
  TriMesh mesh;
  for (std::size_t t = 0; t + 2 < corners.size(); t += 3) {
    const Eigen::Vector3f& a = corners[t];
    const Eigen::Vector3f& b = corners[t + 1];
    const Eigen::Vector3f& c = corners[t + 2];
    if (!a.allFinite() || !b.allFinite() || !c.allFinite()) fail(path, "triangle " + std::to_string(t / 3) + " has a non-finite coordinate (expected finite numbers)");
    const Eigen::Vector3f n = (b - a).cross(c - a);
    if (!(n.norm() > 0.0f) || !n.allFinite()) continue;  // degenerate
    for (const Eigen::Vector3f* p : {&a, &b, &c}) {
      mesh.indices.push_back(static_cast<std::uint32_t>(mesh.positions.size()));
      mesh.positions.push_back(*p);
      mesh.normals.push_back(n.normalized());
    }
  }
  if (mesh.indices.empty()) fail(path, "the STL file holds no triangle mesh (expected at least one triangle of non-zero area)");
  return finished(std::move(mesh), path);  // has its facet normals
}

std::string encode_mesh_ply(const TriMesh& mesh, const std::string& what, const std::vector<VertexColor>& colors) {
  check_mesh(mesh, what);
  if (!colors.empty() && colors.size() != mesh.positions.size()) {
    throw InputError(what + ": " + std::to_string(colors.size()) + " vertex colours for " +
                     std::to_string(mesh.positions.size()) + " vertices (expected none or one per vertex)");
  }
  static_assert(std::endian::native == std::endian::little, "the PLY writer writes the host's bytes as little-endian");
  const bool normals = !mesh.normals.empty();
  const bool colored = !colors.empty();
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by lctrack\nelement vertex " +
                    std::to_string(mesh.positions.size()) + "\nproperty float x\nproperty float y\nproperty float z\n";
  if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
  if (colored) out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(mesh.num_triangles()) + "\nproperty list uchar int vertex_indices\nend_header\n";
  const std::size_t header = out.size();
  const std::size_t vertex_bytes = (normals ? 6 : 3) * sizeof(float) + (colored ? 3 : 0);
  out.resize(header + mesh.positions.size() * vertex_bytes + mesh.num_triangles() * (1 + 3 * sizeof(std::int32_t)));
  char* p = out.data() + header;
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    char* v = p;
    std::memcpy(v, mesh.positions[i].data(), 3 * sizeof(float));
    v += 3 * sizeof(float);
    if (normals) {
      std::memcpy(v, mesh.normals[i].data(), 3 * sizeof(float));
      v += 3 * sizeof(float);
    }
    if (colored) std::memcpy(v, colors[i].data(), 3);
    p += vertex_bytes;
  }
  for (std::size_t t = 0; t < mesh.num_triangles(); ++t) {
    *p++ = 3;
    for (int c = 0; c < 3; ++c) {
      const auto index = static_cast<std::int32_t>(mesh.indices[3 * t + static_cast<std::size_t>(c)]);
      std::memcpy(p, &index, sizeof(index));
      p += sizeof(index);
    }
  }
  return out;
}

void save_mesh_ply(const TriMesh& mesh, const std::filesystem::path& path, const std::vector<VertexColor>& colors) {
  const std::string bytes = encode_mesh_ply(mesh, "save_mesh_ply(" + path.string() + ")", colors);
  write_bytes_atomic(path, bytes.data(), bytes.size());
}

}  // namespace lct
