#include "scenarios/urdf_import.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <optional>
#include <sstream>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include "core/error.hpp"
#include "core/se3.hpp"
#include "scenarios/gltf_io.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"
#include "scenarios/mechanism_io.hpp"
#include "scenarios/mechanism_json.hpp"
#include "scenarios/mesh_io.hpp"
#include "scenarios/mesh_primitives.hpp"

namespace lct {
namespace {

namespace fs = std::filesystem;
namespace jr = json_read;
using nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr double kDeg = M_PI / 180.0;
constexpr int kPrimitiveSegments = 48;

[[noreturn]] void fail(const fs::path& file, const std::string& what) { throw InputError(file.string() + ": " + what); }

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

/// urdfdom reports through console_bridge; its messages are collected here
/// (one parse at a time: the handler is process-wide).
class CapturedLog : public console_bridge::OutputHandler {
 public:
  std::vector<std::string> errors;
  std::vector<std::string> warnings;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) errors.push_back(trimmed(text));
    else if (level == console_bridge::CONSOLE_BRIDGE_LOG_WARN) warnings.push_back(trimmed(text));
  }
};

std::mutex& urdfdom_mutex() {
  static std::mutex m;
  return m;
}

/// Refuses, before TinyXML sees the text, anything but UTF-8 text, XML nested deeper than
/// limits::kMaxXmlDepth and more <link> (or <joint>) elements than limits::kMaxUrdfLinks.
/// A scan of the tags: comments, CDATA and declarations are skipped, quoted
/// attribute values too; a processing instruction ends at its first '>', as
/// TinyXML ends it (any other end would let TinyXML see tags the scan hid).
void check_xml_shape(const std::string& xml, const fs::path& file) {
  // TinyXML 2.6 skips a UTF-8 sequence by its lead byte's length without
  // looking: a lead byte at the end of the text walks it past the string's
  // end (a heap read overflow, fuzz_urdf). Only well-formed UTF-8 without
  // NUL bytes goes on.
  for (std::size_t i = 0; i < xml.size();) {
    const auto b = static_cast<unsigned char>(xml[i]);
    const std::size_t n = b < 0x80 ? 1 : (b >= 0xC2 && b <= 0xDF) ? 2 : (b >= 0xE0 && b <= 0xEF) ? 3 : (b >= 0xF0 && b <= 0xF4) ? 4 : 0;
    bool ok = n != 0 && b != 0 && i + n <= xml.size();
    for (std::size_t k = 1; ok && k < n; ++k) ok = (static_cast<unsigned char>(xml[i + k]) & 0xC0) == 0x80;
    if (!ok) fail(file, "byte " + std::to_string(i) + ": not UTF-8 text (expected a URDF in UTF-8, without NUL bytes)");
    i += n;
  }
  int depth = 0, links = 0, joints = 0;
  const auto skip_to = [&](std::size_t from, const char* end) {
    const std::size_t e = xml.find(end, from);
    return e == std::string::npos ? xml.size() : e + std::strlen(end);
  };
  for (std::size_t i = xml.find('<'); i < xml.size(); i = xml.find('<', i)) {
    if (xml.compare(i, 4, "<!--") == 0) { i = skip_to(i + 4, "-->"); continue; }
    if (xml.compare(i, 9, "<![CDATA[") == 0) { i = skip_to(i + 9, "]]>"); continue; }
    if (xml.compare(i, 2, "<?") == 0) { i = skip_to(i + 2, ">"); continue; }  // TinyXML ends it at the first '>'
    if (xml.compare(i, 2, "<!") == 0) { i = skip_to(i + 2, ">"); continue; }
    if (xml.compare(i, 2, "</") == 0) {
      depth = std::max(0, depth - 1);
      i = skip_to(i + 2, ">");
      continue;
    }
    if (xml.compare(i, 5, "<link") == 0 && ++links > limits::kMaxUrdfLinks) {
      fail(file, "more than " + std::to_string(limits::kMaxUrdfLinks) + " <link> elements (expected at most that many links)");
    }
    // A tree has fewer joints than links; the joint checks below are quadratic in them.
    if (xml.compare(i, 6, "<joint") == 0 && ++joints > limits::kMaxUrdfLinks) {
      fail(file, "more than " + std::to_string(limits::kMaxUrdfLinks) + " <joint> elements (expected at most that many joints)");
    }
    // The tag's end, outside quoted attribute values; "/>" closes it at once.
    std::size_t j = i + 1;
    char quote = 0;
    for (; j < xml.size(); ++j) {
      const char c = xml[j];
      if (quote) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '>') {
        break;
      }
    }
    if (j >= xml.size()) break;  // unterminated: TinyXML reports it
    if (xml[j - 1] != '/' && ++depth > limits::kMaxXmlDepth) {
      fail(file, "XML nested more than " + std::to_string(limits::kMaxXmlDepth) + " elements deep (expected a URDF, a few levels deep)");
    }
    i = j + 1;
  }
}

urdf::ModelInterfaceSharedPtr parse_urdf(const std::string& xml, const fs::path& file, std::vector<std::string>& warnings) {
  std::lock_guard<std::mutex> lock(urdfdom_mutex());
  CapturedLog log;
  const console_bridge::LogLevel level = console_bridge::getLogLevel();
  console_bridge::useOutputHandler(&log);
  console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_WARN);
  urdf::ModelInterfaceSharedPtr model;
  std::string thrown;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    thrown = e.what();
  }
  console_bridge::restorePreviousOutputHandler();
  console_bridge::setLogLevel(level);
  for (const auto& w : log.warnings) warnings.push_back(file.string() + ": urdfdom: " + w);
  if (!model) {
    std::string why = thrown;
    for (const auto& e : log.errors) why += (why.empty() ? "" : "; ") + e;
    if (why.empty()) why = "urdfdom gave no reason";
    fail(file, "not a loadable URDF: " + why + " (expected a <robot> of links and joints forming one tree)");
  }
  return model;
}

/// The joints must form a tree, checked on the XML before urdfdom reads it:
/// urdfdom links a link under every joint naming it as the child (its own
/// included) and only then looks for the root, so a loop becomes shared
/// pointers it never frees. (Joints without a parent or child are left to
/// urdfdom's own message.)
void check_joint_tree(const std::string& xml, const fs::path& file) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  if (!robot) return;
  std::map<std::string, std::pair<std::string, std::string>> parent_of;  // child -> (parent, joint)
  for (const TiXmlElement* j = robot->FirstChildElement("joint"); j; j = j->NextSiblingElement("joint")) {
    const char* name = j->Attribute("name");
    const TiXmlElement* p = j->FirstChildElement("parent");
    const TiXmlElement* c = j->FirstChildElement("child");
    const char* parent = p ? p->Attribute("link") : nullptr;
    const char* child = c ? c->Attribute("link") : nullptr;
    if (!name || !parent || !child) continue;
    if (std::string(parent) == child) fail(file, "joint '" + std::string(name) + "': link '" + child + "' is its own parent (expected one tree of links)");
    if (auto [it, fresh] = parent_of.emplace(child, std::make_pair(std::string(parent), std::string(name))); !fresh) {
      fail(file, "link '" + std::string(child) + "' is the child of joints '" + it->second.second + "' and '" + name +
                     "' (expected one tree of links: URDF cannot close a loop, the extras file's constraints can)");
    }
  }
  for (const auto& start : parent_of) {
    std::string link = start.first;
    for (std::size_t steps = 0; parent_of.count(link); ++steps) {
      if (steps > parent_of.size()) {
        fail(file, "the joints above link '" + start.first + "' form a loop (expected one tree of links: URDF cannot close a loop, "
                   "the extras file's constraints can)");
      }
      link = parent_of.at(link).first;
    }
  }
}

/// The order of the <link> elements in the file, so that the mechanism lists
/// links as the URDF does (urdfdom keeps them in maps by name).
std::map<std::string, int> link_file_order(const std::string& xml) {
  std::map<std::string, int> order;
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  const TiXmlElement* robot = doc.FirstChildElement("robot");
  int i = 0;
  for (const TiXmlElement* l = robot ? robot->FirstChildElement("link") : nullptr; l; l = l->NextSiblingElement("link")) {
    if (const char* name = l->Attribute("name")) order.emplace(name, i++);
  }
  return order;
}

SE3 to_se3(const urdf::Pose& p, const fs::path& file, const std::string& what) {
  const Eigen::Quaterniond q(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  const Vec3 t(p.position.x, p.position.y, p.position.z);
  if (!t.allFinite() || !q.coeffs().allFinite() || q.norm() < 0.5) {
    fail(file, what + ": origin: expected finite xyz and rpy");
  }
  SE3 T = SE3::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = t;
  return T;
}

/// Letters, digits, '_', '-', '.' (a link name also names its mesh's copy in a sequence).
std::string safe_link_name(const std::string& name) {
  std::string s = name;
  for (char& ch : s)
    if (!is_link_name_char(ch)) ch = '_';
  if (!s.empty() && s[0] == '.') s[0] = '_';
  return s;
}

/// Written with the rounding of the frame products removed: an entry below
/// 1e-12 of the vector's size (or of 1) is 0 (and -0 is 0).
/// `v` with the rounding noise of the URDF's rpy and frame compositions
/// (below 1e-12 of its largest entry, or of 1) set to 0.
Vec3 snap_tiny(Vec3 v) {
  const double tiny = 1e-12 * std::max(1.0, v.cwiseAbs().maxCoeff());
  for (double& x : v) x = std::abs(x) < tiny ? 0.0 : x;
  return v;
}

ojson array3(const Vec3& v) {
  const Vec3 s = snap_tiny(v);
  return ojson::array({s.x(), s.y(), s.z()});
}

/// A pose as a mechanism file writes it: position and roll-pitch-yaw.
ojson pose_json(const SE3& T) {
  ojson j;
  j["position_m"] = array3(T.translation());
  j["rpy_deg"] = array3(rpy_from_rotation(T.linear()) / kDeg);
  return j;
}

struct Visual {
  urdf::VisualSharedPtr visual;
  SE3 T_owner_visual;        ///< the visual's origin in the owning mechanism link's frame
  std::string urdf_link;     ///< the URDF link it belongs to
  std::size_t index = 0;     ///< within that link's visuals
};

/// A mechanism link: a URDF link with the links merged into it by fixed joints.
struct OwnedLink {
  std::string urdf_name;
  std::string name;  ///< safe for a mechanism
  int parent = -1;   ///< mechanism index
  SE3 T_base_link = SE3::Identity();
  urdf::JointConstSharedPtr joint;  ///< to the parent (null for the base)
  std::vector<Visual> visuals;
};

class Converter {
 public:
  Converter(const fs::path& urdf, const fs::path& out, const UrdfImportOptions& options)
      : urdf_(urdf), urdf_dir_(fs::absolute(urdf).parent_path()), out_(fs::absolute(out)), options_(options) {}

  UrdfConversion run() {
    const std::string xml = read_file_bounded(urdf_, static_cast<std::uintmax_t>(limits::kMaxUrdfFileBytes), [&](const FileRefusal& r) {
      switch (r.kind) {
        case FileRefusal::kMissing: fail(urdf_, "URDF file does not exist (expected a robot description, .urdf)");
        case FileRefusal::kNotRegular: fail(urdf_, "not a regular file (expected a robot description, .urdf)");
        case FileRefusal::kTooLarge:
          fail(urdf_, std::to_string(r.size) + " bytes (expected a URDF of at most " + std::to_string(limits::kMaxUrdfFileBytes) + " bytes)");
        case FileRefusal::kCannotOpen: break;
      }
      fail(urdf_, "cannot open the file for reading (expected a readable file)");
    });
    check_xml_shape(xml, urdf_);  // first: TinyXML below must not see what it mishandles
    check_joint_tree(xml, urdf_);
    const urdf::ModelInterfaceSharedPtr model = parse_urdf(xml, urdf_, result_.warnings);
    // urdfdom links a link under every joint that names it as child, its own
    // included: a loop of shared pointers that would never be freed. Each
    // link's children are let go when the model is, on every path.
    struct TreeRelease {
      const urdf::ModelInterface& model;
      ~TreeRelease() {
        for (const auto& [name, link] : model.links_)
          if (link) link->child_links.clear();
      }
    } release{*model};
    order_ = link_file_order(xml);
    result_.urdf_links = static_cast<int>(model->links_.size());
    const urdf::LinkConstSharedPtr root = model->getRoot();
    if (!root) fail(urdf_, "the URDF has no root link (expected one tree of links)");
    add_link(root, -1, SE3::Identity(), nullptr);
    check_names();
    read_extras();
    build(model->getName());
    return std::move(result_);
  }

 private:
  /// Depth first, children in file order; a fixed joint's child joins its parent's owner.
  void add_link(const urdf::LinkConstSharedPtr& link, int parent, const SE3& T_base_link, const urdf::JointConstSharedPtr& joint) {
    const int self = static_cast<int>(links_.size());
    OwnedLink owned;
    owned.urdf_name = link->name;
    owned.name = safe_link_name(link->name);
    owned.parent = parent;
    owned.T_base_link = T_base_link;
    owned.joint = joint;
    links_.push_back(owned);
    owner_[link->name] = {self, SE3::Identity()};
    collect(link, self, SE3::Identity());
  }

  /// Visuals of `link` (at T_owner_link in its owner's frame) and of its fixed
  /// descendants go to the owner; its other children become links.
  void collect(const urdf::LinkConstSharedPtr& link, int owner, const SE3& T_owner_link) {
    for (std::size_t v = 0; v < link->visual_array.size(); ++v) {
      const urdf::VisualSharedPtr& visual = link->visual_array[v];
      if (!visual) continue;
      const std::string what = "link '" + link->name + "': visual[" + std::to_string(v) + "]";
      const SE3 T_owner_visual = T_owner_link * to_se3(visual->origin, urdf_, what);
      if (!T_owner_visual.matrix().allFinite()) fail(urdf_, what + ": origin: overflows in its link's frame (expected finite xyz)");
      links_[static_cast<std::size_t>(owner)].visuals.push_back({visual, T_owner_visual, link->name, v});
    }
    std::vector<urdf::LinkSharedPtr> children = link->child_links;
    std::sort(children.begin(), children.end(), [this](const urdf::LinkSharedPtr& a, const urdf::LinkSharedPtr& b) {
      return file_order(a->name) < file_order(b->name);
    });
    for (const urdf::LinkSharedPtr& child : children) {
      const urdf::JointConstSharedPtr joint = child->parent_joint;
      if (!joint) fail(urdf_, "link '" + child->name + "' has no parent joint (expected one tree of links)");
      const std::string what = "joint '" + joint->name + "'";
      if (owner_.count(child->name)) {  // urdfdom builds the tree without checking this
        fail(urdf_, "link '" + child->name + "' is reached twice, through " + what + " (expected one tree of links: each link the child of one joint, no loop)");
      }
      const SE3 T_link_child = to_se3(joint->parent_to_joint_origin_transform, urdf_, what);
      const SE3 T_owner_child = T_owner_link * T_link_child;
      if (!T_owner_child.matrix().allFinite() || !(links_[static_cast<std::size_t>(owner)].T_base_link * T_owner_child).matrix().allFinite()) {
        fail(urdf_, what + ": origin: the link's pose in the root's frame overflows (expected finite xyz)");
      }
      switch (joint->type) {
        case urdf::Joint::FIXED:
          owner_[child->name] = {owner, T_owner_child};
          ++result_.merged_links;
          collect(child, owner, T_owner_child);
          break;
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
        case urdf::Joint::PRISMATIC:
          add_link(child, owner, links_[static_cast<std::size_t>(owner)].T_base_link * T_owner_child, joint);
          break;
        case urdf::Joint::FLOATING:
        case urdf::Joint::PLANAR:
        default:
          fail(urdf_, what + ": type " + (joint->type == urdf::Joint::FLOATING ? "floating" : joint->type == urdf::Joint::PLANAR ? "planar" : "unknown") +
                          " (expected revolute, continuous, prismatic or fixed; a free base is the tracker's \"fix_base\": false)");
      }
    }
  }

  int file_order(const std::string& name) const {
    const auto it = order_.find(name);
    return it == order_.end() ? static_cast<int>(order_.size()) : it->second;
  }

  void check_names() {
    std::map<std::string, std::string> seen;
    for (const OwnedLink& l : links_) {
      if (l.name.size() > 64) fail(urdf_, "link '" + l.urdf_name + "': expected a name of at most 64 characters");
      if (auto [it, fresh] = seen.emplace(l.name, l.urdf_name); !fresh) {
        fail(urdf_, "links '" + it->second + "' and '" + l.urdf_name + "' both become '" + l.name +
                        "' (expected link names that differ in letters, digits, '_', '-' or '.')");
      }
      if (l.name != l.urdf_name) {
        result_.warnings.push_back(urdf_.string() + ": link '" + l.urdf_name + "' is named '" + l.name +
                                   "' in the mechanism (letters, digits, '_', '-' and '.' only)");
      }
    }
  }

  // --- package:// and file names ------------------------------------------
  std::optional<fs::path> find_package(const std::string& name) const {
    if (const auto it = options_.packages.find(name); it != options_.packages.end()) return it->second;
    std::error_code ec;
    const auto in = [&](const fs::path& dir) -> std::optional<fs::path> {
      if (dir.filename() == name && fs::is_directory(dir, ec)) return dir;
      if (fs::is_directory(dir / name, ec)) return dir / name;
      return std::nullopt;
    };
    std::stringstream ros(options_.ros_package_path);
    for (std::string dir; std::getline(ros, dir, ':');) {
      if (dir.empty()) continue;
      if (auto p = in(fs::path(dir))) return p;
    }
    for (fs::path dir = urdf_dir_;; dir = dir.parent_path()) {
      if (auto p = in(dir)) return p;
      if (dir == dir.parent_path()) break;
    }
    return std::nullopt;
  }

  fs::path resolve(const std::string& uri, const std::string& what) const {
    static const std::string kPackage = "package://", kFile = "file://";
    if (uri.rfind(kPackage, 0) == 0) {
      const std::string rest = uri.substr(kPackage.size());
      const auto slash = rest.find('/');
      if (slash == std::string::npos || slash == 0) fail(urdf_, what + ": '" + uri + "': expected package://NAME/PATH");
      const std::string name = rest.substr(0, slash);
      const std::optional<fs::path> dir = find_package(name);
      if (!dir) {
        fail(urdf_, what + ": '" + uri + "': package '" + name + "' not found (expected --package " + name +
                        "=DIR, a folder '" + name + "' in ROS_PACKAGE_PATH, or a folder '" + name + "' above or beside " +
                        urdf_dir_.string() + ")");
      }
      return (fs::absolute(*dir) / rest.substr(slash + 1)).lexically_normal();
    }
    if (uri.rfind(kFile, 0) == 0) return fs::path(uri.substr(kFile.size())).lexically_normal();
    if (uri.find("://") != std::string::npos) {
      fail(urdf_, what + ": '" + uri + "': unsupported URI scheme (expected package://, file:// or a path relative to the URDF)");
    }
    return (urdf_dir_ / uri).lexically_normal();
  }

  // --- the side file ------------------------------------------------------
  void read_extras() {
    if (options_.extras.empty()) return;
    const std::string text = read_file_bounded(options_.extras, static_cast<std::uintmax_t>(limits::kMaxUrdfFileBytes), [&](const FileRefusal& r) {
      const std::string f = options_.extras.string();
      switch (r.kind) {
        case FileRefusal::kMissing: throw InputError(f + ": extras file does not exist (expected a \"" + std::string(kUrdfExtrasFormat) + "\" file)");
        case FileRefusal::kNotRegular: throw InputError(f + ": not a regular file (expected a \"" + std::string(kUrdfExtrasFormat) + "\" file)");
        case FileRefusal::kTooLarge:
          throw InputError(f + ": " + std::to_string(r.size) + " bytes (expected at most " + std::to_string(limits::kMaxUrdfFileBytes) + " bytes)");
        case FileRefusal::kCannotOpen: break;
      }
      throw InputError(f + ": cannot open the file for reading (expected a readable file)");
    });
    extras_ = jr::parse_text(text, options_.extras.string());
    // The same text kept in its key order for the output (comments allowed as parse_text allows them).
    extras_ordered_ = ojson::parse(text, nullptr, true, true);
    const jr::Context ctx{options_.extras.string(), &result_.warnings};
    jr::expect_object(ctx, extras_, "", {"format", "name", "planar", "description", "links", "constraints", "assembly"});
    const std::string format = jr::string(ctx, jr::require(ctx, extras_, "", "format", std::string("\"") + kUrdfExtrasFormat + "\""), "format");
    if (format != kUrdfExtrasFormat) jr::fail(ctx, "format", std::string("expected \"") + kUrdfExtrasFormat + "\", got \"" + format + "\"");
    if (const json* n = jr::optional(extras_, "name")) name_override_ = jr::string(ctx, *n, "name");
    if (const json* p = jr::optional(extras_, "planar")) {
      if (!p->is_boolean()) jr::fail(ctx, "planar", "expected true or false");
    }
    if (const json* ls = jr::optional(extras_, "links")) {
      if (!ls->is_object()) jr::fail(ctx, "links", "expected an object {URDF link name: {\"role\", \"color\"}}");
      for (auto it = ls->begin(); it != ls->end(); ++it) {
        const std::string p = jr::join("links", it.key());
        const auto own = owner_.find(it.key());
        if (own == owner_.end()) jr::fail(ctx, p, "no link '" + it.key() + "' in " + urdf_.string());
        const OwnedLink& target = links_[static_cast<std::size_t>(own->second.first)];
        if (target.urdf_name != it.key()) {
          jr::fail(ctx, p, "link '" + it.key() + "' is merged into '" + target.urdf_name + "' by a fixed joint (expected its settings on '" +
                               target.urdf_name + "')");
        }
        jr::expect_object(ctx, it.value(), p, {"role", "color"});
        if (jr::optional(it.value(), "role")) {
          const LinkRole parsed = parse_link_role(ctx, it.value(), p);
          const std::string role = link_role_name(parsed);
          if (parsed != LinkRole::kHidden && target.visuals.empty()) {
            jr::fail(ctx, jr::join(p, "role"), "link '" + it.key() + "' has no visual in " + urdf_.string() +
                                                   " (expected \"hidden\": only a link with a mesh can be " + role + ")");
          }
          roles_[target.name] = role;
        }
        if (const json* c = jr::optional(it.value(), "color")) {
          colors_[target.name] = parse_link_color(ctx, *c, jr::join(p, "color"));
        }
      }
    }
  }

  /// A constraint's link reference moved to its owner: the point (and the
  /// line's point and direction) carried into the owner's frame.
  void rehome(ojson& link_ref, ojson* point, ojson* direction) const {
    if (!link_ref.is_string()) return;
    const auto own = owner_.find(link_ref.get<std::string>());
    if (own == owner_.end()) return;  // the mechanism parser names the unknown link
    const auto& [index, T] = own->second;
    link_ref = links_[static_cast<std::size_t>(index)].name;
    const auto vec = [](const ojson* j) -> std::optional<Vec3> {
      if (!j || !j->is_array() || j->size() != 3) return std::nullopt;
      for (const ojson& x : *j)
        if (!x.is_number()) return std::nullopt;
      return Vec3((*j)[0].get<double>(), (*j)[1].get<double>(), (*j)[2].get<double>());
    };
    if (const auto p = vec(point)) *point = array3(T * *p);
    if (const auto d = vec(direction)) *direction = array3(T.linear() * *d);
  }

  ojson constraints() const {
    if (!extras_ordered_.contains("constraints")) return ojson::array();
    ojson out = extras_ordered_["constraints"];
    if (!out.is_array()) return out;  // the mechanism parser says what was expected
    for (ojson& c : out) {
      if (!c.is_object()) continue;
      if (c.contains("link")) rehome(c["link"], c.contains("point_m") ? &c["point_m"] : nullptr, nullptr);
      if (c.contains("line") && c["line"].is_object() && c["line"].contains("link")) {
        ojson& line = c["line"];
        rehome(line["link"], line.contains("point_m") ? &line["point_m"] : nullptr, line.contains("direction") ? &line["direction"] : nullptr);
      }
      if (c.contains("other") && c["other"].is_object() && c["other"].contains("link")) {
        ojson& other = c["other"];
        rehome(other["link"], other.contains("point_m") ? &other["point_m"] : nullptr, nullptr);
      }
    }
    return out;
  }

  // --- meshes ---------------------------------------------------------------
  TriMesh visual_mesh(const Visual& v, MeshTransform& transform, fs::path* file) const {
    const std::string what = "link '" + v.urdf_link + "': visual[" + std::to_string(v.index) + "]";
    const urdf::GeometrySharedPtr& g = v.visual->geometry;
    if (!g) fail(urdf_, what + ": no geometry (expected a mesh, box, cylinder or sphere)");
    transform.translation_m = v.T_owner_visual.translation();
    transform.rotation_rpy_deg = rpy_from_rotation(v.T_owner_visual.linear()) / kDeg;
    transform.scale = Eigen::Vector3d::Ones();
    TriMesh mesh;
    switch (g->type) {
      case urdf::Geometry::MESH: {
        const auto& m = static_cast<const urdf::Mesh&>(*g);
        transform.scale = Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z);
        if (!transform.scale.allFinite() || !(transform.scale.array() > 0.0).all()) {
          fail(urdf_, what + ": mesh scale: expected three positive factors");
        }
        const fs::path path = resolve(m.filename, what + ": mesh");
        try {
          mesh = load_mesh(path);
        } catch (const InputError& e) {
          fail(urdf_, what + ": mesh '" + m.filename + "': " + e.what());
        }
        if (file) *file = path;
        break;
      }
      case urdf::Geometry::BOX: {
        const auto& b = static_cast<const urdf::Box&>(*g);
        const Vec3 size(b.dim.x, b.dim.y, b.dim.z);
        if (!size.allFinite() || !(size.array() > 0.0).all()) fail(urdf_, what + ": box size: expected three positive lengths in metres");
        meshgen::add_box(mesh, Vec3::Zero(), size);
        break;
      }
      case urdf::Geometry::CYLINDER: {
        const auto& c = static_cast<const urdf::Cylinder&>(*g);
        if (!(c.radius > 0.0 && c.length > 0.0 && std::isfinite(c.radius) && std::isfinite(c.length))) {
          fail(urdf_, what + ": cylinder: expected a positive radius and length in metres");
        }
        meshgen::add_cylinder(mesh, Vec3(0, 0, -c.length / 2), Vec3(0, 0, c.length / 2), c.radius, kPrimitiveSegments);
        break;
      }
      case urdf::Geometry::SPHERE: {
        const auto& s = static_cast<const urdf::Sphere&>(*g);
        if (!(s.radius > 0.0 && std::isfinite(s.radius))) fail(urdf_, what + ": sphere: expected a positive radius in metres");
        meshgen::add_sphere(mesh, Vec3::Zero(), s.radius, kPrimitiveSegments);
        break;
      }
      default:
        fail(urdf_, what + ": unsupported geometry (expected a mesh, box, cylinder or sphere)");
    }
    return mesh;
  }

  std::optional<Vec3> visual_color(const Visual& v) {
    const urdf::MaterialSharedPtr& m = v.visual->material;
    if (!m) return std::nullopt;
    if (!m->texture_filename.empty()) {
      result_.warnings.push_back(urdf_.string() + ": link '" + v.urdf_link + "': material '" + m->name + "': texture '" +
                                 m->texture_filename + "' not drawn (its colour is used)");
    }
    const Vec3 rgb(m->color.r, m->color.g, m->color.b);
    if (!rgb.allFinite() || (rgb.array() < 0.0).any() || (rgb.array() > 1.0).any()) {
      fail(urdf_, "link '" + v.urdf_link + "': material '" + m->name + "': color: expected rgba components in [0, 1]");
    }
    return rgb;
  }

  /// A mesh file as the mechanism names it: relative to the output's folder,
  /// unless the two share no folder but the root (then absolute).
  std::string mesh_name(const fs::path& file) const {
    const fs::path dir = out_.parent_path();
    auto a = file.begin(), b = dir.begin();
    int common = 0;
    for (; a != file.end() && b != dir.end() && *a == *b; ++a, ++b) ++common;
    return common > 1 ? fs::proximate(file, dir).generic_string() : file.generic_string();
  }

  /// The link's "mesh" (and "mesh_transform", "color") entries.
  void mesh_entries(const OwnedLink& l, ojson& lj) {
    if (l.visuals.empty()) return;
    std::optional<Vec3> color;
    for (const Visual& v : l.visuals) {
      const std::optional<Vec3> c = visual_color(v);
      if (c && color && (*c - *color).norm() > 1e-9) {
        result_.warnings.push_back(urdf_.string() + ": link '" + l.urdf_name + "': visuals of different colours joined in one mesh (the first's colour is used)");
        break;
      }
      if (c && !color) color = c;
    }
    const bool single_file = l.visuals.size() == 1 && l.visuals[0].visual->geometry &&
                             l.visuals[0].visual->geometry->type == urdf::Geometry::MESH;
    if (single_file) {
      MeshTransform t;
      fs::path file;
      visual_mesh(l.visuals[0], t, &file);
      lj["mesh"] = mesh_name(file);
      t.rotation_rpy_deg = snap_tiny(t.rotation_rpy_deg);
      t.translation_m = snap_tiny(t.translation_m);
      const ojson mt = mesh_transform_to_json(t);
      if (!mt.empty()) lj["mesh_transform"] = mt;
    } else {
      TriMesh joined;
      bool normals = true;
      for (const Visual& v : l.visuals) {
        MeshTransform t;
        TriMesh part = visual_mesh(v, t, nullptr);
        apply_mesh_transform(t, part);
        if (!part.texcoords.empty()) {
          result_.warnings.push_back(urdf_.string() + ": link '" + v.urdf_link + "': visual[" + std::to_string(v.index) +
                                     "]: its mesh's texture is not kept when visuals are joined into one mesh (its colour is used)");
        }
        if (joined.positions.empty()) joined.base_color = part.base_color;
        normals = normals && part.normals.size() == part.positions.size();
        const auto offset = static_cast<std::uint32_t>(joined.positions.size());
        joined.positions.insert(joined.positions.end(), part.positions.begin(), part.positions.end());
        joined.normals.insert(joined.normals.end(), part.normals.begin(), part.normals.end());
        for (const std::uint32_t i : part.indices) joined.indices.push_back(offset + i);
      }
      if (!normals) compute_vertex_normals(joined);
      try {
        check_mesh(joined, "link '" + l.urdf_name + "': its visuals joined");
      } catch (const InputError& e) {
        fail(urdf_, e.what());
      }
      const fs::path file = out_.parent_path() / (out_.stem().string() + "_meshes") / (l.name + ".glb");
      lj["mesh"] = fs::proximate(file, out_.parent_path()).generic_string();
      result_.joined_meshes.emplace_back(file, std::move(joined));
    }
    if (color) lj["color"] = array3(*color);
  }

  // --- joints ---------------------------------------------------------------
  ojson joint_entry(const OwnedLink& l) {
    const urdf::Joint& j = *l.joint;
    const std::string what = "joint '" + j.name + "'";
    const Vec3 axis_local(j.axis.x, j.axis.y, j.axis.z);
    if (!axis_local.allFinite() || axis_local.norm() < 1e-12) fail(urdf_, what + ": axis: expected a non-zero finite xyz");
    const Vec3 axis = l.T_base_link.linear() * axis_local.normalized();
    ojson jj;
    jj["name"] = j.name;
    const bool revolute = j.type != urdf::Joint::PRISMATIC;
    jj["type"] = revolute ? "revolute" : "prismatic";
    jj["axis"] = array3(axis);
    if (revolute) jj["point_m"] = array3(l.T_base_link.translation());
    if (j.mimic) {
      result_.warnings.push_back(urdf_.string() + ": " + what + ": mimics '" + j.mimic->joint_name +
                                 "': imported as an independent joint (a constraint in the extras file can couple it)");
    }
    if (j.type != urdf::Joint::CONTINUOUS && j.limits) {
      const double lo = j.limits->lower, hi = j.limits->upper;
      if (!std::isfinite(lo) || !std::isfinite(hi) || lo > hi) fail(urdf_, what + ": limit: expected finite lower <= upper");
      if (lo == 0.0 && hi == 0.0) {
        result_.warnings.push_back(urdf_.string() + ": " + what + ": limit lower = upper = 0 (not given?): imported without limits");
      } else {
        const double scale = revolute ? 1.0 / kDeg : 1e3;
        jj[revolute ? "limits_deg" : "limits_mm"] = ojson::array({lo * scale, hi * scale});
      }
    }
    return jj;
  }

  void build(const std::string& robot_name) {
    ojson m;
    m["format"] = kMechanismFormat;
    m["name"] = name_override_.empty() ? robot_name : name_override_;
    m["description"] = "imported from " + urdf_.filename().string() + " by lctrack import-urdf (" +
                       std::to_string(result_.urdf_links) + " URDF links, " + std::to_string(result_.merged_links) +
                       " merged into their parents by fixed joints)";
    if (const json* p = jr::optional(extras_, "planar")) m["planar"] = p->get<bool>();
    ojson links = ojson::array();
    for (const OwnedLink& l : links_) {
      ojson lj;
      lj["name"] = l.name;
      if (l.parent >= 0) lj["parent"] = links_[static_cast<std::size_t>(l.parent)].name;
      const auto role = roles_.find(l.name);
      lj["role"] = role != roles_.end() ? role->second : l.visuals.empty() ? "hidden" : "tracked";
      mesh_entries(l, lj);
      if (const auto c = colors_.find(l.name); c != colors_.end()) lj["color"] = array3(c->second);
      if (!l.T_base_link.isApprox(SE3::Identity(), 0.0)) lj["pose_zero"] = pose_json(l.T_base_link);
      if (l.joint) lj["joint"] = joint_entry(l);
      links.push_back(lj);
    }
    m["links"] = links;
    m["constraints"] = constraints();
    if (extras_ordered_.contains("assembly")) m["assembly"] = extras_ordered_["assembly"];
    result_.mechanism = std::move(m);
  }

  fs::path urdf_;
  fs::path urdf_dir_;
  fs::path out_;
  const UrdfImportOptions& options_;
  UrdfConversion result_;
  std::map<std::string, int> order_;
  std::vector<OwnedLink> links_;
  /// URDF link name -> (mechanism link index, pose in that link's frame).
  std::map<std::string, std::pair<int, SE3>> owner_;
  json extras_ = json::object();
  ojson extras_ordered_ = ojson::object();
  std::string name_override_;
  std::map<std::string, std::string> roles_;
  std::map<std::string, Vec3> colors_;
};

}  // namespace

UrdfConversion convert_urdf(const fs::path& urdf, const fs::path& out, const UrdfImportOptions& options) {
  return Converter(urdf, out, options).run();
}

UrdfConversion import_urdf(const fs::path& urdf, const fs::path& out, const UrdfImportOptions& options) {
  UrdfConversion c = convert_urdf(urdf, out, options);
  const fs::path abs_out = fs::absolute(out);
  const fs::path dir = abs_out.parent_path();
  // The joined meshes are staged in a folder of their own and checked there
  // with the mechanism: a failed import must not replace (nor delete) the
  // meshes of an earlier one, which its mechanism file still names.
  fs::path staging;
  json staged = json::parse(c.mechanism.dump());
  try {
    if (!c.joined_meshes.empty()) {
      staging = temporary_path_for(c.joined_meshes.front().first.parent_path());
      fs::create_directories(staging);
      for (const auto& [file, mesh] : c.joined_meshes) {
        const fs::path staged_file = staging / file.filename();
        save_mesh_glb(mesh, staged_file);
        const std::string name = fs::proximate(file, dir).generic_string();
        for (json& link : staged["links"]) {
          if (link.contains("mesh") && link["mesh"] == name) link["mesh"] = fs::proximate(staged_file, dir).generic_string();
        }
      }
    }
    // The mechanism parser's checks, before anything is in place: constraint
    // and assembly errors name the extras file (their JSON paths are the same).
    const fs::path& named = options.extras.empty() ? urdf : options.extras;
    parse_mechanism_json(jr::Context{named.string(), &c.warnings}, staged, "", dir);
  } catch (...) {
    std::error_code ec;
    if (!staging.empty()) fs::remove_all(staging, ec);
    throw;
  }
  if (!staging.empty()) {
    fs::create_directories(c.joined_meshes.front().first.parent_path());
    for (const auto& joined : c.joined_meshes) commit_temporary(staging / joined.first.filename(), joined.first);
    std::error_code ec;
    fs::remove(staging, ec);
  }
  write_text_atomic(abs_out, jr::dump_pretty(c.mechanism));
  return c;
}

}  // namespace lct
