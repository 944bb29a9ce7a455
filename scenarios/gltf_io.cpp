#include "scenarios/gltf_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <set>
#include <sstream>

// Debian's libtinygltf is a shared library: the implementation is in it, so
// TINYGLTF_IMPLEMENTATION must NOT be defined here (nor any option macro that
// would change the declarations against the compiled library).
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"
#include "scenarios/mesh_io.hpp"

namespace lct {
namespace {

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw InputError(path.string() + ": " + what);
}

Eigen::Matrix4d node_local_matrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[static_cast<std::size_t>(c * 4 + r)];  // column-major
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3) t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4) {
    t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  }
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t.matrix();
}

/// Checks that `count` elements of `elem` bytes, `stride` bytes apart, from
/// byteOffset `begin` of the buffer view fit in the view and the view in its
/// buffer, in arithmetic that cannot wrap (a count of 2^62 would make
/// begin + stride * (count - 1) overflow and pass).
void check_accessor_bounds(const tinygltf::BufferView& view, std::size_t buffer_size, std::size_t accessor_offset,
                           std::size_t count, std::size_t elem, std::size_t stride, const std::filesystem::path& path,
                           const std::string& what) {
  const auto past_end = [&](const std::string& why) { fail(path, what + ": " + why); };
  if (view.byteOffset > buffer_size || view.byteLength > buffer_size - view.byteOffset) {
    past_end("buffer view runs past the end of its buffer");
  }
  if (count == 0) return;
  if (stride < elem) past_end("byteStride " + std::to_string(stride) + " is smaller than an element (" + std::to_string(elem) + " bytes)");
  const std::size_t size = view.byteLength;
  if (accessor_offset > size || elem > size - accessor_offset) past_end("accessor runs past the end of its buffer view");
  // The last element starts at accessor_offset + stride * (count - 1) <= size - elem.
  if (count - 1 > (size - accessor_offset - elem) / stride) {
    past_end("accessor count " + std::to_string(count) + " runs past the end of its buffer view (" + std::to_string(size) + " bytes)");
  }
}

const tinygltf::BufferView& checked_view(const tinygltf::Model& model, int index, const std::vector<unsigned char>** data,
                                        const std::filesystem::path& path, const std::string& what) {
  if (index < 0 || index >= static_cast<int>(model.bufferViews.size())) fail(path, what + ": missing buffer view");
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(index)];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) fail(path, what + ": missing buffer");
  *data = &model.buffers[static_cast<std::size_t>(view.buffer)].data;
  return view;
}

/// The accessor's `count` elements of `elem` bytes, tightly packed: read
/// from its buffer view (zeros when it has none, which only a sparse
/// accessor may), then the sparse substitution applied (values[i] replaces
/// element indices[i]). Every range is checked before it is read, and no
/// more than `max_count` elements (a mesh limit) are allocated.
std::vector<unsigned char> accessor_bytes(const tinygltf::Model& model, const tinygltf::Accessor& acc, std::size_t elem,
                                          long long max_count, const std::filesystem::path& path, const std::string& what) {
  if (acc.count > static_cast<std::size_t>(max_count)) {
    fail(path, what + ": accessor count " + std::to_string(acc.count) + " exceeds the mesh limit (expected at most " + std::to_string(max_count) + ")");
  }
  const std::size_t count = acc.count;
  std::vector<unsigned char> out(count * elem, 0);
  if (acc.bufferView >= 0) {
    const std::vector<unsigned char>* data = nullptr;
    const tinygltf::BufferView& view = checked_view(model, acc.bufferView, &data, path, what);
    const std::size_t stride = view.byteStride ? static_cast<std::size_t>(view.byteStride) : elem;
    check_accessor_bounds(view, data->size(), acc.byteOffset, count, elem, stride, path, what);
    const std::size_t begin = view.byteOffset + acc.byteOffset;
    for (std::size_t i = 0; i < count; ++i) std::memcpy(&out[i * elem], &(*data)[begin + i * stride], elem);
  } else if (!acc.sparse.isSparse) {
    fail(path, what + ": missing buffer view (only a sparse accessor may have none)");
  }
  if (!acc.sparse.isSparse) return out;

  const std::string sp = what + ".sparse";
  if (acc.sparse.count < 1 || static_cast<std::size_t>(acc.sparse.count) > count) {
    fail(path, sp + ": count " + std::to_string(acc.sparse.count) + " (expected 1.." + std::to_string(count) + ", the accessor's count)");
  }
  const auto n = static_cast<std::size_t>(acc.sparse.count);
  std::size_t index_size = 0;
  switch (acc.sparse.indices.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: index_size = 1; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: index_size = 2; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: index_size = 4; break;
    default: fail(path, sp + ".indices: expected unsigned byte, short or int components");
  }
  if (acc.sparse.indices.byteOffset < 0) fail(path, sp + ".indices: negative byteOffset");
  if (acc.sparse.values.byteOffset < 0) fail(path, sp + ".values: negative byteOffset");
  // Sparse indices and values are tightly packed (their buffer views have no byteStride).
  const std::vector<unsigned char>* idata = nullptr;
  const tinygltf::BufferView& iview = checked_view(model, acc.sparse.indices.bufferView, &idata, path, sp + ".indices");
  const auto ioffset = static_cast<std::size_t>(acc.sparse.indices.byteOffset);
  check_accessor_bounds(iview, idata->size(), ioffset, n, index_size, index_size, path, sp + ".indices");
  const std::vector<unsigned char>* vdata = nullptr;
  const tinygltf::BufferView& vview = checked_view(model, acc.sparse.values.bufferView, &vdata, path, sp + ".values");
  const auto voffset = static_cast<std::size_t>(acc.sparse.values.byteOffset);
  check_accessor_bounds(vview, vdata->size(), voffset, n, elem, elem, path, sp + ".values");
  const unsigned char* indices = idata->data() + iview.byteOffset + ioffset;
  const unsigned char* values = vdata->data() + vview.byteOffset + voffset;
  for (std::size_t i = 0; i < n; ++i) {
    std::uint32_t target = 0;
    if (index_size == 1) target = indices[i];
    if (index_size == 2) { std::uint16_t v; std::memcpy(&v, indices + 2 * i, 2); target = v; }
    if (index_size == 4) std::memcpy(&target, indices + 4 * i, 4);
    if (target >= count) {
      fail(path, sp + ".indices: index " + std::to_string(target) + " out of range (" + std::to_string(count) + " elements)");
    }
    std::memcpy(&out[target * elem], values + i * elem, elem);
  }
  return out;
}

/// Reads `count` elements of `components` floats from an accessor (plain or sparse).
std::vector<float> read_float_accessor(const tinygltf::Model& model, int index, int components,
                                       const std::filesystem::path& path, const std::string& what) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) fail(path, what + ": accessor index out of range");
  const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(index)];
  if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) fail(path, what + ": expected float components");
  if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)) != components) {
    fail(path, what + ": expected " + std::to_string(components) + " components per element");
  }
  const std::vector<unsigned char> bytes =
      accessor_bytes(model, acc, sizeof(float) * static_cast<std::size_t>(components), limits::kMaxMeshVertices, path, what);
  std::vector<float> out(bytes.size() / sizeof(float));
  if (!out.empty()) std::memcpy(out.data(), bytes.data(), bytes.size());
  return out;
}

/// Reads a TEXCOORD_n accessor (VEC2 of floats, or of normalized unsigned
/// bytes or shorts, as the glTF spec allows) as floats.
std::vector<float> read_texcoord_accessor(const tinygltf::Model& model, int index, const std::filesystem::path& path,
                                          const std::string& what) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) fail(path, what + ": accessor index out of range");
  const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(index)];
  if (acc.type != TINYGLTF_TYPE_VEC2) fail(path, what + ": expected a VEC2 accessor");
  if (acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) return read_float_accessor(model, index, 2, path, what);
  std::size_t size = 0;
  if (acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE) size = 1;
  if (acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT) size = 2;
  if (size == 0 || !acc.normalized) {
    fail(path, what + ": expected float, or normalized unsigned byte or short components");
  }
  const std::vector<unsigned char> bytes = accessor_bytes(model, acc, 2 * size, limits::kMaxMeshVertices, path, what);
  std::vector<float> out(2 * acc.count);
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (size == 1) {
      out[i] = static_cast<float>(bytes[i]) / 255.0f;
    } else {
      std::uint16_t v;
      std::memcpy(&v, &bytes[2 * i], 2);
      out[i] = static_cast<float>(v) / 65535.0f;
    }
  }
  return out;
}

std::vector<std::uint32_t> read_index_accessor(const tinygltf::Model& model, int index,
                                               const std::filesystem::path& path) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) fail(path, "indices: accessor index out of range");
  const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(index)];
  if (acc.type != TINYGLTF_TYPE_SCALAR) fail(path, "indices: expected a scalar accessor");
  std::size_t size = 0;
  switch (acc.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: size = 4; break;
    default: fail(path, "indices: expected unsigned byte, short or int components");
  }
  const std::vector<unsigned char> bytes = accessor_bytes(model, acc, size, 3 * limits::kMaxMeshTriangles, path, "indices");
  std::vector<std::uint32_t> out(acc.count);
  for (std::size_t i = 0; i < acc.count; ++i) {
    const unsigned char* p = &bytes[i * size];
    if (size == 1) out[i] = *p;
    if (size == 2) { std::uint16_t v; std::memcpy(&v, p, 2); out[i] = v; }
    if (size == 4) std::memcpy(&out[i], p, 4);
  }
  return out;
}

/// The glTF's JSON text: the whole .gltf, or a .glb's first (JSON) chunk
/// (empty when the header is malformed: tinygltf reports that). Nesting is
/// checked first, as tinygltf converts extras and extensions recursively.
std::string gltf_json(const std::filesystem::path& path, const std::string& bytes) {
  if (mesh_extension(path) == ".gltf") {
    json_read::check_nesting(bytes, path.string());
    return bytes;
  }
  if (bytes.size() >= 20 && bytes.compare(0, 4, "glTF") == 0 && bytes.compare(16, 4, "JSON") == 0) {
    std::uint32_t json_length = 0;
    std::memcpy(&json_length, bytes.data() + 12, 4);  // little-endian, as glTF and our targets are
    std::string text = bytes.substr(20, json_length);
    json_read::check_nesting(text, path.string() + " (JSON chunk)");
    return text;
  }
  return {};
}

/// A URI decoded as tinygltf decodes it before opening the file ('+' is a
/// space, %XX a byte).
std::string decode_uri(const std::string& uri) {
  const auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return 0;
  };
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '+') {
      out += ' ';
    } else if (uri[i] == '%' && i + 2 < uri.size()) {
      out += static_cast<char>((hex(uri[i + 1]) << 4) | hex(uri[i + 2]));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

struct ExternalFile {
  std::filesystem::path relative;  ///< as named by the glTF, decoded, normalised
  std::filesystem::path absolute;  ///< lexically normal
};
struct ExternalFiles {
  std::set<std::string> files;  ///< absolute, lexically normal: what tinygltf may read
};

/// The glTF's external files (buffers[*].uri and images[*].uri that are not
/// data: URIs), each checked: relative, inside the glTF's folder (also after
/// following symbolic links), a regular file.
std::vector<ExternalFile> external_files(const std::filesystem::path& path, const std::string& bytes) {
  const std::string text = gltf_json(path, bytes);
  if (text.empty()) return {};
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (!j.is_object()) return {};  // tinygltf reports the syntax error
  const std::filesystem::path dir = std::filesystem::absolute(path).parent_path().lexically_normal();
  std::vector<ExternalFile> out;
  for (const char* array : {"buffers", "images"}) {
    const auto it = j.find(array);
    if (it == j.end() || !it->is_array()) continue;
    for (std::size_t i = 0; i < it->size(); ++i) {
      const nlohmann::json& item = (*it)[i];
      if (!item.is_object() || !item.contains("uri") || !item["uri"].is_string()) continue;
      const std::string uri = item["uri"].get<std::string>();
      if (uri.rfind("data:", 0) == 0) continue;
      const std::string at = std::string(array) + "[" + std::to_string(i) + "].uri '" + uri + "'";
      const std::filesystem::path rel = std::filesystem::path(decode_uri(uri)).lexically_normal();
      if (rel.empty() || decode_uri(uri).find('\0') != std::string::npos) fail(path, at + ": expected a file name");
      if (rel.has_root_path()) fail(path, at + ": an absolute path (expected a file relative to the glTF's folder)");
      if (*rel.begin() == "..") fail(path, at + ": leaves the glTF's folder (expected a file in it or below it)");
      const std::filesystem::path abs = (dir / rel).lexically_normal();
      std::error_code ec;
      if (!std::filesystem::exists(abs, ec)) fail(path, at + ": file not found: " + abs.string());
      if (!std::filesystem::is_regular_file(abs, ec)) fail(path, at + ": not a regular file (expected a buffer or image file, not a device or folder)");
      const std::filesystem::path real = std::filesystem::canonical(abs, ec);
      const std::filesystem::path real_dir = std::filesystem::canonical(dir, ec);
      if (ec || std::mismatch(real_dir.begin(), real_dir.end(), real.begin(), real.end()).first != real_dir.end()) {
        fail(path, at + ": a symbolic link out of the glTF's folder (expected a file in it or below it)");
      }
      out.push_back({rel, abs});
    }
  }
  return out;
}

std::uint32_t big_endian(const unsigned char* p, int bytes) {
  std::uint32_t v = 0;
  for (int i = 0; i < bytes; ++i) v = (v << 8) | p[i];
  return v;
}

/// The pixel size a PNG or JPEG image's header claims, read before anything
/// is decoded (a header may claim any size: the decoder would allocate it),
/// or what is wrong with the header.
struct ImageHeader {
  int width = 0;
  int height = 0;
  std::string problem;  ///< empty: width and height are set
};

ImageHeader image_header(const std::string& bytes) {
  ImageHeader h;
  const auto* b = reinterpret_cast<const unsigned char*>(bytes.data());
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::uint32_t width = 0, height = 0;
  if (bytes.size() >= 8 && std::memcmp(b, kPng, 8) == 0) {
    // Signature, then the 13-byte IHDR chunk: length, "IHDR", width, height, ...
    if (bytes.size() < 8 + 8 + 13 + 4 || big_endian(b + 8, 4) != 13 || std::memcmp(b + 12, "IHDR", 4) != 0) {
      h.problem = "truncated PNG header (no IHDR chunk)";
      return h;
    }
    width = big_endian(b + 16, 4);
    height = big_endian(b + 20, 4);
  } else if (bytes.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) {
    // JPEG: segments FF xx <16-bit length> up to a start-of-frame (SOF0..SOF15
    // but DHT C4, JPG C8 and DAC CC), whose payload is precision, height, width.
    std::size_t i = 2;
    bool found = false;
    while (i + 4 <= bytes.size() && !found) {
      if (b[i] != 0xFF) break;
      const unsigned char marker = b[i + 1];
      if (marker == 0xFF) {  // fill byte
        ++i;
        continue;
      }
      const std::uint32_t length = big_endian(b + i + 2, 2);
      if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
        if (length < 7 || i + 2 + 7 > bytes.size()) break;
        height = big_endian(b + i + 5, 2);
        width = big_endian(b + i + 7, 2);
        found = true;
        // A JPEG cut short still decodes (libjpeg fills the rest with grey):
        // its end-of-image marker must follow (FF D9 cannot occur inside the
        // entropy-coded data, where an FF is followed by 00 or a restart marker).
        if (bytes.find("\xFF\xD9", i) == std::string::npos) {
          h.problem = "truncated JPEG image (no end-of-image marker)";
          return h;
        }
      } else if (marker == 0xD9 || marker == 0xDA || length < 2) {
        break;  // end of image, or the scan, before any frame header
      } else {
        i += 2 + length;
      }
    }
    if (!found) {
      h.problem = "truncated JPEG header (no frame header)";
      return h;
    }
  } else {
    h.problem = "not a PNG or JPEG image (" + std::to_string(bytes.size()) + " bytes)";
    return h;
  }
  if (width < 1 || height < 1 || width > limits::kMaxImageSide || height > limits::kMaxImageSide) {
    h.problem = "its header claims " + std::to_string(width) + "x" + std::to_string(height) + " pixels (1.." +
                std::to_string(limits::kMaxImageSide) + " per side at most)";
    return h;
  }
  h.width = static_cast<int>(width);
  h.height = static_cast<int>(height);
  return h;
}

/// The encoded bytes of each image, as tinygltf hands them to its image
/// loader (from a buffer view, a data: URI or a checked external file):
/// decoded by lctrack afterwards, with its own checks and messages, and only
/// the images a base colour texture uses.
struct ImageBytes {
  std::map<int, std::string> by_index;
};

bool keep_image_bytes(tinygltf::Image*, const int index, std::string*, std::string*, int, int, const unsigned char* bytes,
                      int size, void* user) {
  static_cast<ImageBytes*>(user)->by_index[index].assign(reinterpret_cast<const char*>(bytes), static_cast<std::size_t>(std::max(size, 0)));
  return true;
}

/// images[index] decoded: CV_8UC3 BGR, sRGB-encoded as the glTF spec has base
/// colour textures (alpha dropped, grey expanded, 16 bits scaled to 8).
cv::Mat decode_image(const tinygltf::Model& model, const ImageBytes& images, int index, const std::filesystem::path& path) {
  const tinygltf::Image& image = model.images[static_cast<std::size_t>(index)];
  std::string where = "images[" + std::to_string(index) + "]";
  if (!image.uri.empty() && image.uri.rfind("data:", 0) != 0) {
    where += " (" + (std::filesystem::absolute(path).parent_path() / decode_uri(image.uri)).lexically_normal().string() + ")";
  }
  constexpr const char* kExpected = "expected a PNG or JPEG base colour texture";
  const auto it = images.by_index.find(index);
  if (it == images.by_index.end() || it->second.empty()) fail(path, where + ": no image data (" + kExpected + ")");
  const ImageHeader header = image_header(it->second);
  if (!header.problem.empty()) fail(path, where + ": unreadable texture image: " + header.problem + " (" + kExpected + ")");
  const cv::Mat buffer(1, static_cast<int>(it->second.size()), CV_8UC1, const_cast<char*>(it->second.data()));
  cv::Mat decoded;
  try {
    // glTF texture coordinates address the stored pixels: an EXIF orientation is not applied.
    decoded = cv::imdecode(buffer, cv::IMREAD_COLOR | cv::IMREAD_IGNORE_ORIENTATION);
  } catch (const cv::Exception&) {
    decoded.release();
  }
  if (decoded.empty() || decoded.cols != header.width || decoded.rows != header.height) {
    fail(path, where + ": unreadable texture image: truncated or corrupt image data (" + kExpected + ")");
  }
  return decoded;
}

/// What the triangle primitives say about a base colour texture: the image
/// used by the textured ones (one per file: a link is one mesh with one
/// texture), and how many are textured and how many not (all or none).
struct TextureUse {
  int image = -1;
  int wrap_s = TINYGLTF_TEXTURE_WRAP_REPEAT;
  int wrap_t = TINYGLTF_TEXTURE_WRAP_REPEAT;
  std::string first_textured;  ///< e.g. "meshes[0].primitives[1]"
  std::string first_plain;
};

/// The TEXCOORD_n accessor of a primitive whose material has a
/// baseColorTexture, or -1 when it has none; records the image in `use`.
int texture_accessor(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& where,
                     const std::filesystem::path& path, TextureUse& use) {
  if (prim.material < 0 || prim.material >= static_cast<int>(model.materials.size())) {
    if (use.first_plain.empty()) use.first_plain = where;
    return -1;
  }
  const std::string mat = "materials[" + std::to_string(prim.material) + "]";
  const tinygltf::TextureInfo& info = model.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness.baseColorTexture;
  if (info.index < 0) {
    if (use.first_plain.empty()) use.first_plain = where;
    return -1;
  }
  const std::string at = mat + ".pbrMetallicRoughness.baseColorTexture";
  if (!info.extensions.empty()) {
    fail(path, at + ": extension " + info.extensions.begin()->first +
                   " is not supported (expected a plain texture reference: the texture would be drawn wrong)");
  }
  if (info.index >= static_cast<int>(model.textures.size())) fail(path, at + ".index: texture index out of range");
  const std::string tex_at = "textures[" + std::to_string(info.index) + "]";
  const tinygltf::Texture& texture = model.textures[static_cast<std::size_t>(info.index)];
  if (!texture.extensions.empty()) {
    fail(path, tex_at + ": extension " + texture.extensions.begin()->first + " is not supported (expected a PNG or JPEG source)");
  }
  if (texture.source < 0 || texture.source >= static_cast<int>(model.images.size())) {
    fail(path, tex_at + ".source: image index out of range (expected a PNG or JPEG image)");
  }
  if (use.image >= 0 && use.image != texture.source) {
    fail(path, where + " uses images[" + std::to_string(texture.source) + "] as its base colour texture and " + use.first_textured +
                   " uses images[" + std::to_string(use.image) +
                   "] (expected one texture image per mesh file: a link is drawn with one texture)");
  }
  int wrap_s = TINYGLTF_TEXTURE_WRAP_REPEAT, wrap_t = TINYGLTF_TEXTURE_WRAP_REPEAT;
  if (texture.sampler >= 0 && texture.sampler < static_cast<int>(model.samplers.size())) {
    wrap_s = model.samplers[static_cast<std::size_t>(texture.sampler)].wrapS;
    wrap_t = model.samplers[static_cast<std::size_t>(texture.sampler)].wrapT;
  }
  if (use.image >= 0 && (wrap_s != use.wrap_s || wrap_t != use.wrap_t)) {
    fail(path, where + ": its texture's sampler wraps differently from " + use.first_textured + "'s (expected one sampler per mesh file)");
  }
  use.image = texture.source;
  use.wrap_s = wrap_s;
  use.wrap_t = wrap_t;
  if (use.first_textured.empty()) use.first_textured = where;
  const std::string attribute = "TEXCOORD_" + std::to_string(info.texCoord);
  const auto it = prim.attributes.find(attribute);
  if (it == prim.attributes.end()) {
    fail(path, where + ": no " + attribute + " attribute (expected texture coordinates for " + at + ")");
  }
  return it->second;
}

void append_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim, const std::string& where,
                      const Eigen::Matrix4d& M, const std::filesystem::path& path, TriMesh& mesh,
                      bool& color_set, TextureUse& texture_use) {
  const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
  if (mode != TINYGLTF_MODE_TRIANGLES) return;  // points / lines carry no surface
  const auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end()) fail(path, "a triangle primitive has no POSITION attribute");
  const std::vector<float> pos = read_float_accessor(model, pos_it->second, 3, path, "POSITION");
  const std::size_t n = pos.size() / 3;
  std::vector<float> nrm;
  const auto n_it = prim.attributes.find("NORMAL");
  if (n_it != prim.attributes.end()) {
    nrm = read_float_accessor(model, n_it->second, 3, path, "NORMAL");
    if (nrm.size() != pos.size()) fail(path, "NORMAL: expected as many normals as positions");
  }
  std::vector<float> uv;
  const int uv_accessor = texture_accessor(model, prim, where, path, texture_use);
  if (uv_accessor >= 0) {
    const std::string what = where + " TEXCOORD";
    uv = read_texcoord_accessor(model, uv_accessor, path, what);
    if (uv.size() / 2 != n) fail(path, what + ": expected as many texture coordinates as positions");
    for (float v : uv)
      if (!std::isfinite(v)) fail(path, what + ": non-finite texture coordinate");
  }
  std::vector<std::uint32_t> idx;
  if (prim.indices >= 0) {
    idx = read_index_accessor(model, prim.indices, path);
  } else {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = static_cast<std::uint32_t>(i);
  }
  if (idx.size() % 3 != 0) fail(path, "triangle indices: expected a multiple of 3");
  for (std::uint32_t i : idx)
    if (i >= n) fail(path, "triangle indices: index " + std::to_string(i) + " out of range (" + std::to_string(n) + " vertices)");

  const Eigen::Matrix3d normal_matrix = M.topLeftCorner<3, 3>().inverse().transpose();
  const auto offset = static_cast<std::uint32_t>(mesh.positions.size());
  // A primitive without normals gets computed ones; mixing with given ones
  // is resolved per primitive below.
  TriMesh part;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector4d p = M * Eigen::Vector4d(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1.0);
    part.positions.emplace_back(p.head<3>().cast<float>());
    if (!nrm.empty()) {
      Eigen::Vector3d q = normal_matrix * Eigen::Vector3d(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
      const double len = q.norm();
      part.normals.emplace_back((len > 0 ? Eigen::Vector3d(q / len) : Eigen::Vector3d::UnitZ()).cast<float>());
    }
  }
  for (std::size_t i = 0; i < uv.size() / 2; ++i) part.texcoords.emplace_back(uv[2 * i], uv[2 * i + 1]);
  part.indices = idx;
  // A mirroring transform flips the winding.
  if (M.topLeftCorner<3, 3>().determinant() < 0) {
    for (std::size_t t = 0; t + 2 < part.indices.size(); t += 3) std::swap(part.indices[t + 1], part.indices[t + 2]);
  }
  if (part.normals.empty()) compute_vertex_normals(part);
  mesh.positions.insert(mesh.positions.end(), part.positions.begin(), part.positions.end());
  mesh.normals.insert(mesh.normals.end(), part.normals.begin(), part.normals.end());
  mesh.texcoords.insert(mesh.texcoords.end(), part.texcoords.begin(), part.texcoords.end());
  for (std::uint32_t i : part.indices) mesh.indices.push_back(i + offset);

  if (!color_set && prim.material >= 0 && prim.material < static_cast<int>(model.materials.size())) {
    const std::vector<double>& c = model.materials[static_cast<std::size_t>(prim.material)].pbrMetallicRoughness.baseColorFactor;
    if (c.size() >= 3) {
      mesh.base_color = Eigen::Vector3f(static_cast<float>(c[0]), static_cast<float>(c[1]), static_cast<float>(c[2]));
      color_set = true;
    }
  }
}

}  // namespace

void compute_vertex_normals(TriMesh& mesh) {
  std::vector<Eigen::Vector3d> acc(mesh.positions.size(), Eigen::Vector3d::Zero());
  for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const std::uint32_t a = mesh.indices[t], b = mesh.indices[t + 1], c = mesh.indices[t + 2];
    const Eigen::Vector3d pa = mesh.positions[a].cast<double>();
    const Eigen::Vector3d n = (mesh.positions[b].cast<double>() - pa).cross(mesh.positions[c].cast<double>() - pa);
    acc[a] += n;  // |n| = 2 × area: area weighting
    acc[b] += n;
    acc[c] += n;
  }
  mesh.normals.resize(mesh.positions.size());
  for (std::size_t i = 0; i < acc.size(); ++i) {
    const double len = acc[i].norm();
    mesh.normals[i] = (len > 0 ? Eigen::Vector3d(acc[i] / len) : Eigen::Vector3d::UnitZ()).cast<float>();
  }
}

void check_mesh(const TriMesh& mesh, const std::string& what) {
  if (mesh.positions.size() > static_cast<std::size_t>(limits::kMaxMeshVertices) ||
      mesh.num_triangles() > static_cast<std::size_t>(limits::kMaxMeshTriangles)) {
    throw InputError(what + ": " + std::to_string(mesh.positions.size()) + " vertices and " + std::to_string(mesh.num_triangles()) +
                     " triangles (expected at most " + std::to_string(limits::kMaxMeshVertices) + " and " +
                     std::to_string(limits::kMaxMeshTriangles) + ")");
  }
  if (mesh.indices.empty()) throw InputError(what + ": the mesh has no triangles (expected at least one)");
  if (mesh.indices.size() % 3 != 0) throw InputError(what + ": expected 3 indices per triangle");
  for (std::uint32_t i : mesh.indices)
    if (i >= mesh.positions.size()) throw InputError(what + ": triangle index " + std::to_string(i) + " out of range");
  for (const auto& p : mesh.positions)
    if (!p.allFinite()) throw InputError(what + ": non-finite vertex position (expected finite metres)");
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size()) {
    throw InputError(what + ": expected one normal per vertex");
  }
  if (!mesh.texcoords.empty() && mesh.texcoords.size() != mesh.positions.size()) {
    throw InputError(what + ": expected one texture coordinate per vertex (or none)");
  }
  for (const auto& t : mesh.texcoords)
    if (!t.allFinite()) throw InputError(what + ": non-finite texture coordinate");
  if (!mesh.base_color.allFinite()) throw InputError(what + ": non-finite base colour");
}

TriMesh load_gltf_mesh(const std::filesystem::path& path, cv::Mat* texture) {
  const std::string ext = mesh_extension(path);
  if (ext != ".glb" && ext != ".gltf") fail(path, "unsupported glTF extension '" + path.extension().string() + "' (expected .glb or .gltf)");
  const std::string bytes = read_mesh_bytes(path);
  // Every external file is checked (and recorded) first; tinygltf then reads
  // through file system callbacks that open those files and nothing else.
  ExternalFiles allowed;
  for (const ExternalFile& f : external_files(path, bytes)) allowed.files.insert(f.absolute.string());
  tinygltf::FsCallbacks fs{};
  fs.FileExists = [](const std::string& file, void* user) {
    return static_cast<ExternalFiles*>(user)->files.count(std::filesystem::path(file).lexically_normal().string()) > 0;
  };
  fs.ExpandFilePath = [](const std::string& file, void*) { return file; };  // no shell expansion
  fs.ReadWholeFile = [](std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
    const std::filesystem::path p = std::filesystem::path(file).lexically_normal();
    if (!static_cast<ExternalFiles*>(user)->files.count(p.string())) {
      if (err) *err += "refused to read " + file + " (not a checked file of this glTF)\n";
      return false;
    }
    try {
      const std::string data = read_mesh_bytes(p);
      out->assign(data.begin(), data.end());
      return true;
    } catch (const InputError& e) {
      if (err) *err += std::string(e.what()) + "\n";
      return false;
    }
  };
  fs.WriteWholeFile = [](std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
    if (err) *err += "writing is not allowed while loading a mesh\n";
    return false;
  };
  fs.user_data = &allowed;
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(fs);
  ImageBytes image_bytes;
  loader.SetImageLoader(keep_image_bytes, &image_bytes);
  std::string err, warn;
  const std::string base_dir = std::filesystem::absolute(path).parent_path().lexically_normal().string();
  if (bytes.size() > std::numeric_limits<unsigned int>::max()) fail(path, "file too large for tinygltf");
  const bool ok = ext == ".glb"
                      ? loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                                    static_cast<unsigned int>(bytes.size()), base_dir)
                      : loader.LoadASCIIFromString(&model, &err, &warn, bytes.data(), static_cast<unsigned int>(bytes.size()), base_dir);
  if (!ok) fail(path, "not a loadable glTF 2.0 file: " + (err.empty() ? warn : err));

  TriMesh mesh;
  bool color_set = false;
  TextureUse texture_use;
  // Depth-first over each scene's node trees, without recursion (a file's
  // hierarchy may be arbitrarily deep). glTF requires disjoint strict trees:
  // a node reached twice within one scene (a cycle, or two parents) is an
  // error, and would otherwise recurse forever or blow up exponentially.
  struct Pending {
    int node;
    Eigen::Matrix4d parent;
  };
  const auto node_name = [&](int index) {
    const std::string& name = model.nodes[static_cast<std::size_t>(index)].name;
    return "nodes[" + std::to_string(index) + "]" + (name.empty() ? std::string() : " ('" + name + "')");
  };
  const auto visit_scene = [&](const std::vector<int>& roots, const std::string& where) {
    std::vector<int> parent_of(model.nodes.size(), -2);  // -2: not reached, -1: a root
    std::vector<Pending> stack;
    for (auto r = roots.rbegin(); r != roots.rend(); ++r) {
      if (*r < 0 || *r >= static_cast<int>(model.nodes.size())) fail(path, where + ": node index " + std::to_string(*r) + " out of range");
      stack.push_back({*r, Eigen::Matrix4d::Identity()});
      if (parent_of[static_cast<std::size_t>(*r)] != -2) fail(path, where + ": " + node_name(*r) + " is listed twice (expected each root once)");
      parent_of[static_cast<std::size_t>(*r)] = -1;
    }
    while (!stack.empty()) {
      const Pending item = stack.back();
      stack.pop_back();
      const tinygltf::Node& node = model.nodes[static_cast<std::size_t>(item.node)];
      const Eigen::Matrix4d M = item.parent * node_local_matrix(node);
      if (!M.allFinite()) fail(path, node_name(item.node) + ": non-finite node transform");
      if (node.mesh >= 0) {
        if (node.mesh >= static_cast<int>(model.meshes.size())) fail(path, node_name(item.node) + ".mesh: mesh index out of range");
        const auto& prims = model.meshes[static_cast<std::size_t>(node.mesh)].primitives;
        for (std::size_t p = 0; p < prims.size(); ++p) {
          const std::string where = "meshes[" + std::to_string(node.mesh) + "].primitives[" + std::to_string(p) + "]";
          append_primitive(model, prims[p], where, M, path, mesh, color_set, texture_use);
        }
      }
      for (auto c = node.children.rbegin(); c != node.children.rend(); ++c) {
        const int child = *c;
        const std::string at = node_name(item.node) + ".children";
        if (child < 0 || child >= static_cast<int>(model.nodes.size())) fail(path, at + ": node index " + std::to_string(child) + " out of range");
        const int seen = parent_of[static_cast<std::size_t>(child)];
        if (seen != -2) {
          // Is the child an ancestor of this node (or the node itself)? Then the hierarchy has a cycle.
          bool ancestor = false;
          for (int a = item.node; a >= 0 && !ancestor; a = parent_of[static_cast<std::size_t>(a)]) ancestor = a == child;
          fail(path, at + ": " + node_name(child) +
                         (ancestor ? " is its own ancestor: the node hierarchy has a cycle (expected a tree)"
                                   : " has more than one parent (expected each node in one tree, once)"));
        }
        parent_of[static_cast<std::size_t>(child)] = item.node;
        stack.push_back({child, M});
      }
    }
  };
  if (model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size())) {
    visit_scene(model.scenes[static_cast<std::size_t>(model.defaultScene)].nodes, "scenes[" + std::to_string(model.defaultScene) + "]");
  } else {
    for (std::size_t s = 0; s < model.scenes.size(); ++s) visit_scene(model.scenes[s].nodes, "scenes[" + std::to_string(s) + "]");
  }
  if (texture) texture->release();
  if (texture_use.image >= 0) {
    if (!texture_use.first_plain.empty()) {
      fail(path, texture_use.first_plain + " has no base colour texture and " + texture_use.first_textured +
                     " has one (expected all triangle primitives of a mesh file textured, or none)");
    }
    // The renderer repeats a texture (glTF's default wrap); clamping or
    // mirroring only agree with it inside [0, 1].
    if (texture_use.wrap_s != TINYGLTF_TEXTURE_WRAP_REPEAT || texture_use.wrap_t != TINYGLTF_TEXTURE_WRAP_REPEAT) {
      for (const Eigen::Vector2f& t : mesh.texcoords) {
        if (t.minCoeff() < 0.0f || t.maxCoeff() > 1.0f) {
          fail(path, texture_use.first_textured + ": texture coordinates outside [0, 1] with a clamping or mirroring sampler "
                                                  "(expected coordinates in [0, 1], or the default repeat wrap)");
        }
      }
    }
    cv::Mat image = decode_image(model, image_bytes, texture_use.image, path);
    if (texture) *texture = std::move(image);
  }
  check_mesh(mesh, path.string());
  return mesh;
}

std::vector<std::filesystem::path> gltf_dependencies(const std::filesystem::path& path) {
  std::vector<std::filesystem::path> out;
  for (const ExternalFile& f : external_files(path, read_mesh_bytes(path))) {
    if (std::find(out.begin(), out.end(), f.relative) == out.end()) out.push_back(f.relative);
  }
  return out;
}

void save_mesh_glb(const TriMesh& mesh, const std::filesystem::path& path, const cv::Mat& texture) {
  const std::string what = "save_mesh_glb(" + path.string() + ")";
  check_mesh(mesh, what);
  if (texture.empty() != mesh.texcoords.empty()) {
    throw InputError(what + ": expected texture coordinates with a texture image, and neither without");
  }
  if (!texture.empty() && texture.type() != CV_8UC3) throw InputError(what + ": expected a CV_8UC3 BGR texture image");
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "lctrack";
  tinygltf::Buffer buffer;
  auto append = [&buffer](const void* data, std::size_t bytes) {
    const std::size_t offset = buffer.data.size();
    buffer.data.resize(offset + bytes);
    std::memcpy(buffer.data.data() + offset, data, bytes);
    while (buffer.data.size() % 4) buffer.data.push_back(0);
    return offset;
  };
  // One buffer view and one accessor over `bytes` of `data`; the accessor's index.
  auto add_accessor = [&](const void* data, std::size_t bytes, int target, int component_type,
                          int type, std::size_t count) {
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = append(data, bytes);
    view.byteLength = bytes;
    view.target = target;
    model.bufferViews.push_back(view);
    tinygltf::Accessor acc;
    acc.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
    acc.componentType = component_type;
    acc.type = type;
    acc.count = count;
    model.accessors.push_back(acc);
    return static_cast<int>(model.accessors.size()) - 1;
  };
  const std::size_t nv = mesh.positions.size();
  auto add_vec3 = [&](const std::vector<Eigen::Vector3f>& values) {
    std::vector<float> flat(nv * 3);
    for (std::size_t i = 0; i < nv; ++i) {
      for (int k = 0; k < 3; ++k) flat[3 * i + static_cast<std::size_t>(k)] = values[i][k];
    }
    return add_accessor(flat.data(), flat.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER,
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
  };
  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  Eigen::Vector3f lo = mesh.positions[0], hi = mesh.positions[0];
  for (const Eigen::Vector3f& p : mesh.positions) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int position = add_vec3(mesh.positions);
  model.accessors[static_cast<std::size_t>(position)].minValues = {lo.x(), lo.y(), lo.z()};
  model.accessors[static_cast<std::size_t>(position)].maxValues = {hi.x(), hi.y(), hi.z()};
  prim.attributes["POSITION"] = position;
  if (!mesh.normals.empty()) prim.attributes["NORMAL"] = add_vec3(mesh.normals);
  prim.indices = add_accessor(mesh.indices.data(), mesh.indices.size() * 4,
                              TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER,
                              TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR,
                              mesh.indices.size());
  std::vector<unsigned char> png;
  if (!texture.empty()) {
    std::vector<float> flat(nv * 2);
    for (std::size_t i = 0; i < nv; ++i) {
      flat[2 * i] = mesh.texcoords[i].x();
      flat[2 * i + 1] = mesh.texcoords[i].y();
    }
    prim.attributes["TEXCOORD_0"] = add_accessor(flat.data(), flat.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER,
                                                 TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
    if (!cv::imencode(".png", texture, png)) throw std::runtime_error("cannot encode the texture of " + path.string() + " as PNG");
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = append(png.data(), png.size());
    view.byteLength = png.size();
    model.bufferViews.push_back(view);
    tinygltf::Image image;
    image.bufferView = static_cast<int>(model.bufferViews.size()) - 1;
    image.mimeType = "image/png";
    model.images.push_back(image);
    tinygltf::Texture gl_texture;
    gl_texture.source = 0;
    model.textures.push_back(gl_texture);
  }
  model.buffers.push_back(buffer);
  tinygltf::Material material;
  if (!texture.empty()) material.pbrMetallicRoughness.baseColorTexture.index = 0;
  material.pbrMetallicRoughness.baseColorFactor = {mesh.base_color.x(), mesh.base_color.y(), mesh.base_color.z(), 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.8;
  model.materials.push_back(material);
  prim.material = 0;
  tinygltf::Mesh gl_mesh;
  gl_mesh.primitives.push_back(prim);
  model.meshes.push_back(gl_mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  // Encoded in memory, written by the one atomic writer (OS reason on failure).
  std::ostringstream glb;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, glb, false, true)) throw std::runtime_error("cannot encode glTF " + path.string());
  const std::string bytes = glb.str();
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  write_bytes_atomic(path, bytes.data(), bytes.size());
}

}  // namespace lct
