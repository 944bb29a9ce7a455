#include "scenarios/gltf_io.hpp"

#include <cmath>
#include <cstring>
#include <sstream>

// Debian's libtinygltf is a shared library: the implementation is in it, so
// TINYGLTF_IMPLEMENTATION must NOT be defined here (nor any option macro that
// would change the declarations against the compiled library).
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include "core/error.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"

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

/// Reads `count` elements of `components` floats from an accessor.
std::vector<float> read_float_accessor(const tinygltf::Model& model, int index, int components,
                                       const std::filesystem::path& path, const std::string& what) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) fail(path, what + ": accessor index out of range");
  const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(index)];
  if (acc.sparse.isSparse) fail(path, what + ": sparse accessors are not supported (expected plain float data)");
  if (acc.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT) fail(path, what + ": expected float components");
  if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)) != components) {
    fail(path, what + ": expected " + std::to_string(components) + " components per element");
  }
  if (acc.bufferView < 0 || acc.bufferView >= static_cast<int>(model.bufferViews.size())) fail(path, what + ": missing buffer view");
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(acc.bufferView)];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) fail(path, what + ": missing buffer");
  const std::vector<unsigned char>& data = model.buffers[static_cast<std::size_t>(view.buffer)].data;
  const std::size_t elem = sizeof(float) * static_cast<std::size_t>(components);
  const std::size_t stride = view.byteStride ? view.byteStride : elem;
  check_accessor_bounds(view, data.size(), acc.byteOffset, acc.count, elem, stride, path, what);
  const std::size_t begin = view.byteOffset + acc.byteOffset;
  std::vector<float> out(acc.count * static_cast<std::size_t>(components));
  for (std::size_t i = 0; i < acc.count; ++i) {
    std::memcpy(&out[i * static_cast<std::size_t>(components)], &data[begin + i * stride], elem);
  }
  return out;
}

std::vector<std::uint32_t> read_index_accessor(const tinygltf::Model& model, int index,
                                               const std::filesystem::path& path) {
  if (index < 0 || index >= static_cast<int>(model.accessors.size())) fail(path, "indices: accessor index out of range");
  const tinygltf::Accessor& acc = model.accessors[static_cast<std::size_t>(index)];
  if (acc.type != TINYGLTF_TYPE_SCALAR || acc.sparse.isSparse) fail(path, "indices: expected a plain scalar accessor");
  if (acc.bufferView < 0 || acc.bufferView >= static_cast<int>(model.bufferViews.size())) fail(path, "indices: missing buffer view");
  const tinygltf::BufferView& view = model.bufferViews[static_cast<std::size_t>(acc.bufferView)];
  if (view.buffer < 0 || view.buffer >= static_cast<int>(model.buffers.size())) fail(path, "indices: missing buffer");
  const std::vector<unsigned char>& data = model.buffers[static_cast<std::size_t>(view.buffer)].data;
  std::size_t size = 0;
  switch (acc.componentType) {
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: size = 1; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: size = 2; break;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: size = 4; break;
    default: fail(path, "indices: expected unsigned byte, short or int components");
  }
  const std::size_t stride = view.byteStride ? view.byteStride : size;
  check_accessor_bounds(view, data.size(), acc.byteOffset, acc.count, size, stride, path, "indices");
  const std::size_t begin = view.byteOffset + acc.byteOffset;
  std::vector<std::uint32_t> out(acc.count);
  for (std::size_t i = 0; i < acc.count; ++i) {
    const unsigned char* p = &data[begin + i * stride];
    if (size == 1) out[i] = *p;
    if (size == 2) { std::uint16_t v; std::memcpy(&v, p, 2); out[i] = v; }
    if (size == 4) std::memcpy(&out[i], p, 4);
  }
  return out;
}

void append_primitive(const tinygltf::Model& model, const tinygltf::Primitive& prim,
                      const Eigen::Matrix4d& M, const std::filesystem::path& path, TriMesh& mesh,
                      bool& color_set) {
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
  part.indices = idx;
  // A mirroring transform flips the winding.
  if (M.topLeftCorner<3, 3>().determinant() < 0) {
    for (std::size_t t = 0; t + 2 < part.indices.size(); t += 3) std::swap(part.indices[t + 1], part.indices[t + 2]);
  }
  if (part.normals.empty()) compute_vertex_normals(part);
  mesh.positions.insert(mesh.positions.end(), part.positions.begin(), part.positions.end());
  mesh.normals.insert(mesh.normals.end(), part.normals.begin(), part.normals.end());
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
  if (mesh.indices.empty()) throw InputError(what + ": the mesh has no triangles (expected at least one)");
  if (mesh.indices.size() % 3 != 0) throw InputError(what + ": expected 3 indices per triangle");
  for (std::uint32_t i : mesh.indices)
    if (i >= mesh.positions.size()) throw InputError(what + ": triangle index " + std::to_string(i) + " out of range");
  for (const auto& p : mesh.positions)
    if (!p.allFinite()) throw InputError(what + ": non-finite vertex position (expected finite metres)");
  if (!mesh.normals.empty() && mesh.normals.size() != mesh.positions.size()) {
    throw InputError(what + ": expected one normal per vertex");
  }
  if (!mesh.base_color.allFinite()) throw InputError(what + ": non-finite base colour");
}

TriMesh load_mesh(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "mesh file does not exist (expected a .glb or .gltf file)");
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  const std::string ext = path.extension().string();
  bool ok = false;
  if (ext != ".glb" && ext != ".gltf") fail(path, "unsupported mesh extension '" + ext + "' (expected .glb or .gltf)");
  // tinygltf converts the JSON's extras and extensions recursively: nesting
  // is checked first (a .glb's JSON is its first chunk; a malformed header is
  // left to tinygltf to report).
  const std::string bytes = read_text_file(path);
  if (ext == ".gltf") {
    json_read::check_nesting(bytes, path.string());
  } else if (bytes.size() >= 20 && bytes.compare(0, 4, "glTF") == 0 && bytes.compare(16, 4, "JSON") == 0) {
    std::uint32_t json_length = 0;
    std::memcpy(&json_length, bytes.data() + 12, 4);  // little-endian, as glTF and our targets are
    json_read::check_nesting(bytes.substr(20, json_length), path.string() + " (JSON chunk)");
  }
  if (ext == ".glb") {
    ok = loader.LoadBinaryFromFile(&model, &err, &warn, path.string());
  } else {
    ok = loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  }
  if (!ok) fail(path, "not a loadable glTF 2.0 file: " + (err.empty() ? warn : err));

  TriMesh mesh;
  bool color_set = false;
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
        for (const auto& prim : model.meshes[static_cast<std::size_t>(node.mesh)].primitives) {
          append_primitive(model, prim, M, path, mesh, color_set);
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
  check_mesh(mesh, path.string());
  return mesh;
}

void save_mesh_glb(const TriMesh& mesh, const std::filesystem::path& path) {
  check_mesh(mesh, "save_mesh_glb(" + path.string() + ")");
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
  model.buffers.push_back(buffer);
  tinygltf::Material material;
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
