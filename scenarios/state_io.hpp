#pragma once
/// State files of the contract ("lctrack-state/1": gt.json, init.json,
/// track.json; init.json may also be the minimal "lctrack-init/1",
/// read_initial_state): per frame the base pose, the joint values, every link's world
/// pose and the constraint deviation, plus any further per-frame fields the
/// tracker adds (time_ms, iterations, correspondences[], lost, ...), which
/// round-trip through FrameExtras.
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "core/mechanism.hpp"

namespace lct {

inline constexpr const char* kStateFormat = "lctrack-state/1";
/// The minimal init format: the base pose and the joint values that are
/// known (read_initial_state).
inline constexpr const char* kInitFormat = "lctrack-init/1";

/// Extra per-frame fields: a number, a flag, an array of numbers or a
/// string, by key. track.json's fields are typed by TrackFrameInfo
/// (scenarios/track_extras.hpp); FrameExtras round-trips any of them.
class FrameExtras {
 public:
  using Value = std::variant<double, bool, std::vector<double>, std::string>;

  void set(const std::string& key, double value) { values_[key] = value; }
  void set(const std::string& key, bool value) { values_[key] = value; }
  void set(const std::string& key, std::vector<double> value) { values_[key] = std::move(value); }
  void set(const std::string& key, std::string value) { values_[key] = std::move(value); }
  /// A string literal is a string (without this it would convert to bool).
  void set(const std::string& key, const char* value) { values_[key] = std::string(value); }
  /// The number / flag / array under key, or nothing when absent or of another type.
  std::optional<double> number(const std::string& key) const;
  std::optional<bool> flag(const std::string& key) const;
  std::optional<std::vector<double>> array(const std::string& key) const;
  std::optional<std::string> text(const std::string& key) const;
  bool contains(const std::string& key) const { return values_.count(key) != 0; }
  const std::map<std::string, Value>& values() const { return values_; }
  bool operator==(const FrameExtras& other) const { return values_ == other.values_; }

 private:
  std::map<std::string, Value> values_;
};

struct StateFrame {
  int index = 0;
  SE3 T_world_base = SE3::Identity();
  VecX joints;                      ///< in the order of StateFile::joints (rad or m)
  std::vector<SE3> T_world_link;    ///< in the order of StateFile::links
  double constraint_deviation_m = 0.0;
  FrameExtras extras;               ///< further fields (track.json)
};

struct StateFile {
  std::string mechanism;            ///< the mechanism's name
  std::vector<std::string> joints;  ///< joint names
  std::vector<std::string> links;   ///< link names
  /// The tracker's profile that wrote it (track.json: `lctrack track
  /// --profile`); empty in other state files, and then not written.
  std::string profile;
  std::vector<StateFrame> frames;
};

/// The header (names) of a state file for a mechanism, with no frames.
StateFile make_state_file(const Mechanism& mechanism);

/// A frame of `state`: forward kinematics for T_world_link and the constraint
/// deviation (DESIGN.md) computed from the model.
StateFrame make_state_frame(const Mechanism& mechanism, const State& state, int index);

/// The State (base pose, joints) of a frame.
State to_state(const StateFrame& frame);

/// Reads and validates a state file: format, names, sizes (16 numbers per
/// pose, one value per joint, a pose for every link), finiteness, rigid
/// poses. Throws InputError naming the file and the JSON path.
StateFile read_state_file(const std::filesystem::path& path);

/// Frame 0's start as an init file gives it, in the mechanism's joint order.
struct InitialState {
  SE3 T_world_base = SE3::Identity();
  VecX joints;              ///< per joint of the mechanism (rad or m); 0 where not known
  std::vector<bool> known;  ///< per joint: the file gives its value

  bool complete() const;
  /// The base pose and the joints (the unknown ones 0).
  State state() const;
};

/// The start for the mechanism from an init file of either format:
/// - a state file (lctrack-state/1, e.g. a gt.json): its frame 0, every
///   joint known; its joint names must be the mechanism's, in order;
/// - the minimal init format (lctrack-init/1):
///     {"format": "lctrack-init/1", "mechanism": NAME (optional, checked),
///      "base": POSE ({"position_m", "rpy_deg"} or {"matrix"}),
///      "joints_deg": {REVOLUTE JOINT: degrees, ...},   (optional)
///      "joints_mm": {PRISMATIC JOINT: mm, ...}}        (optional)
///   joints by name, any subset; every other key is an error.
/// Throws InputError naming the file and the JSON path.
InitialState read_initial_state(const std::filesystem::path& path, const Mechanism& mechanism);

/// Writes a state file (temporary name, then rename). Numbers round-trip
/// exactly (17 significant digits).
void write_state_file(const StateFile& file, const std::filesystem::path& path);

}  // namespace lct
