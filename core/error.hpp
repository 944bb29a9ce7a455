#pragma once
/// Bad input or configuration (tier 2 of STYLE.md): the message names the
/// file, the field and what was expected. The CLI turns it into exit code 2.
#include <stdexcept>
#include <string>

namespace lct {

class InputError : public std::invalid_argument {
 public:
  explicit InputError(const std::string& what) : std::invalid_argument(what) {}
};

}  // namespace lct
