#pragma once
/// CHECK_THROWS_BUG(expr): expr throws a programming error — std::logic_error
/// but not lct::InputError (bad input, a std::invalid_argument), so that the
/// CLI says "internal error" (exit 1) and never blames the user's files.
#include <catch2/catch.hpp>

#include <stdexcept>
#include <string>

namespace lct::test {

struct IsBug : Catch::MatcherBase<std::logic_error> {
  bool match(const std::logic_error& e) const override {
    return dynamic_cast<const std::invalid_argument*>(&e) == nullptr;
  }
  std::string describe() const override { return "is a programming error (std::logic_error, not lct::InputError)"; }
};

}  // namespace lct::test

#define CHECK_THROWS_BUG(expr) CHECK_THROWS_MATCHES(expr, std::logic_error, ::lct::test::IsBug())
