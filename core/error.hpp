#pragma once
/// Bad input or configuration (tier 2 of STYLE.md): the message names the
/// file, the field and what was expected. The CLI turns it into exit code 2.
#include <cmath>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>

namespace lct {

class InputError : public std::invalid_argument {
 public:
  explicit InputError(const std::string& what) : std::invalid_argument(what) {}
};

/// An option out of range, found by an options struct's check(): `key` is
/// the option's name in its file format (a JSON path below the struct's
/// object, e.g. "segmentation.window_px"), `expected` says what it is and
/// what it must be ("expected an odd integer in [3, 4096], got 30"). Readers add
/// the file and the path above it.
struct OptionError {
  std::string key;
  std::string expected;
  /// "key: expected ..." as one line.
  std::string message() const { return key + ": " + expected; }
};

/// An OptionError "expected <expected>, got <value>" for `key` (an
/// integral value written in full: "got 2000000000", not "2e+09").
inline OptionError option_error(const std::string& key, double value, const std::string& expected) {
  std::ostringstream os;
  os << "expected " << expected << ", got ";
  if (std::abs(value) < 1e15 && value == static_cast<double>(static_cast<long long>(value))) os << static_cast<long long>(value);
  else os << value;
  return OptionError{key, os.str()};
}

/// The is_valid(why) of an options struct from its check(): false and
/// *why = "<type>.<key>: expected ..." (when why is not null) on an error.
inline bool valid_or_explain(const std::optional<OptionError>& error, const char* type, std::string* why) {
  if (error && why) *why = std::string(type) + "." + error->message();
  return !error;
}

}  // namespace lct
