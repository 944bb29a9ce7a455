#include <catch2/catch.hpp>

#include <unistd.h>

#include "scenarios/io_util.hpp"

using namespace lct;

TEST_CASE("parse_temporary_name reads back what temporary_path_for writes", "[scenarios][io]") {
  const std::filesystem::path tmp = temporary_path_for("/some/dir/000042.png");
  CHECK(tmp.parent_path() == "/some/dir");
  const std::optional<TemporaryName> parsed = parse_temporary_name(tmp.filename().string());
  REQUIRE(parsed.has_value());
  CHECK(parsed->final_name == "000042.png");
  CHECK(parsed->pid == static_cast<long>(::getpid()));
  // Two temporaries of one path differ (the counter).
  CHECK(temporary_path_for("/some/dir/000042.png") != tmp);
}

TEST_CASE("parse_temporary_name takes the last marker and refuses other names", "[scenarios][io]") {
  const auto nested = parse_temporary_name("gt.json.tmp.12.3.tmp.45.6");
  REQUIRE(nested.has_value());
  CHECK(nested->final_name == "gt.json.tmp.12.3");
  CHECK(nested->pid == 45);
  for (const char* name : {"gt.json", "gt.json.tmp.", "gt.json.tmp.12", "gt.json.tmp.12.", "gt.json.tmp.x.3",
                           "gt.json.tmp.12.3x", "gt.json.tmp.0.3", "gt.json.tmp.-4.3",
                           "gt.json.tmp.4294967295.0", "gt.json.tmp.4294967296.0", "gt.json.tmp.99999999999999999999.0", ".tmp.12.3", "plan.tmp.json"}) {
    INFO(name);
    CHECK_FALSE(parse_temporary_name(name).has_value());
  }
}
