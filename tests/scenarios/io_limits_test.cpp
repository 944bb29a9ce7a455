// The JSON nesting limit and the atomic writer's error texts (issue 14).
#include <catch2/catch.hpp>

#include <string>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"
#include "test_util.hpp"

using namespace lct;
namespace jr = lct::json_read;

namespace {
std::string nested(int depth) { return std::string(static_cast<std::size_t>(depth), '[') + std::string(static_cast<std::size_t>(depth), ']'); }
}  // namespace

TEST_CASE("JSON nested up to the limit parses, one level more names the file, the position and the limit", "[scenarios]") {
  CHECK_NOTHROW(jr::parse_text(nested(limits::kMaxJsonDepth), "ok.json"));
  const std::string deep = "{\"a\":\n" + nested(limits::kMaxJsonDepth) + "}";
  CHECK_THROWS_MATCHES(jr::parse_text(deep, "deep.json"), InputError,
                       Catch::Matchers::Message("deep.json:2:64: JSON nested too deep: expected at most 64 levels of arrays and objects"));
}

TEST_CASE("brackets inside strings and comments do not count towards the nesting limit", "[scenarios]") {
  const std::string brackets = std::string(200, '[') + std::string(200, '{');
  const std::string text = "// " + brackets + "\n/* " + brackets + " */ {\"s\": \"" + brackets + "\\\"" + brackets +
                           "\", \"t\": [1]}";
  const auto j = jr::parse_text(text, "strings.json");
  CHECK(j["s"].get<std::string>() == brackets + "\"" + brackets);
  CHECK(j["t"][0] == 1);
}

TEST_CASE("a failed rename reports the rename's error, not the cleanup's", "[scenarios]") {
  const auto dir = test::scratch("commit_temporary");
  const auto tmp = dir / "file.tmp";
  test::write_file(tmp, "x");
  test::write_file(dir / "file" / "keep", "a non-empty directory where the file goes");
  try {
    commit_temporary(tmp, dir / "file");
    FAIL("expected the rename to fail");
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    CHECK(what.find("cannot rename") != std::string::npos);
    CHECK(what.find("Success") == std::string::npos);
    CHECK((what.find("Is a directory") != std::string::npos || what.find("Directory not empty") != std::string::npos));
  }
  CHECK_FALSE(std::filesystem::exists(tmp));
}

TEST_CASE("check_output_directory accepts a folder to be created and names the file in the way", "[scenarios]") {
  const auto dir = test::scratch("check_output_directory");
  CHECK_NOTHROW(check_output_directory(dir / "new" / "deeper", "--out"));
  CHECK_FALSE(std::filesystem::exists(dir / "new"));  // nothing is created
  test::write_file(dir / "file", "x");
  CHECK_THROWS_MATCHES(check_output_directory(dir / "file" / "sub", "--plots"), InputError,
                       Catch::Matchers::Message("--plots: " + (dir / "file").string() +
                                                ": exists and is not a directory (expected a directory to create " +
                                                (dir / "file" / "sub").string() + " in)"));
}
