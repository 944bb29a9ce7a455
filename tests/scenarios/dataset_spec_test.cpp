#include "scenarios/dataset_spec.hpp"

#include <filesystem>
#include <fstream>
#include <string>

#include <catch2/catch.hpp>

#include "core/error.hpp"

using namespace lct;
namespace fs = std::filesystem;

namespace {

fs::path write_spec(const std::string& name, const std::string& text) {
  const fs::path dir = fs::path(LCTRACK_TEST_TMP) / "dataset_spec";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

const std::string kPiston = std::string(LCTRACK_SOURCE_DIR) + "/scenarios/piston/scenario.json";

}  // namespace

TEST_CASE("a dataset spec reads every key, and its variations become synth flags in a fixed order", "[dataset]") {
  const fs::path p = write_spec("full.json", R"({
    "format": "lctrack-dataset-spec/1", "name": "full",
    "scenarios": [{"scenario": ")" + kPiston + R"("}, {"scenario": ")" + kPiston + R"(", "preset": "piston", "name": "p2", "frames": 9}],
    "seeds": {"from": 5, "count": 3},
    "variations": [{"name": "clean"},
                   {"name": "all", "synth_args": {"depth": true, "size": "320x240", "distortion": [0.1, -0.25, 0, 0, 1e-05],
                                                  "blur": 0.5, "noise": 3, "occluder": false, "distractors": 2, "background": "clutter",
                                                  "typo": 1}}],
    "frames": 4, "shards": 2, "threads": 0})");
  const DatasetSpec spec = read_dataset_spec(p);
  CHECK(spec.name == "full");
  REQUIRE(spec.scenarios.size() == 2);
  CHECK(spec.scenarios[0].name == "piston");  // the file's folder
  CHECK(spec.scenarios[1].name == "p2");
  CHECK(spec.scenarios[1].preset == "piston");
  CHECK(spec.scenarios[1].frames == 9);
  CHECK(spec.seeds == std::vector<std::int64_t>{5, 6, 7});
  CHECK(spec.frames == 4);
  CHECK(spec.shards == 2);
  CHECK(spec.threads == 0);
  CHECK(spec.job_count() == 2 * 2 * 3 * 2);
  CHECK(spec.variations[0].args.flags().empty());
  CHECK(spec.variations[1].args.flags() ==
        std::vector<std::string>{"--background", "clutter", "--distractors", "2", "--occluder", "off", "--noise", "3", "--blur", "0.5",
                                 "--distortion", "0.1,-0.25,0,0,1e-05", "--size", "320x240", "--depth"});
  REQUIRE(spec.warnings.size() == 1);
  CHECK(spec.warnings[0] == p.string() + ": variations[1].synth_args.typo: unknown key (ignored)");
}

TEST_CASE("a dataset spec's errors name the file, the JSON path and what was expected", "[dataset]") {
  const auto error_of = [](const std::string& body) {
    const fs::path p = write_spec("bad.json", R"({"format": "lctrack-dataset-spec/1", "scenarios": [{"scenario": ")" + kPiston +
                                                  R"("}], )" + body + "}");
    try {
      read_dataset_spec(p);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string f = (fs::path(LCTRACK_TEST_TMP) / "dataset_spec" / "bad.json").string();
  CHECK(error_of(R"("seeds": [0], "variations": [{"name": "a"}], "shards": 0)") ==
        f + ": shards: expected an integer in [1, 100000], got 0");
  CHECK(error_of(R"("seeds": [-1], "variations": [{"name": "a"}])") == f + ": seeds[0]: expected a seed, an integer in [0, 2^53), got -1");
  CHECK(error_of(R"("seeds": [0], "variations": [{"name": "a", "synth_args": {"occluder": "on"}}])") ==
        f + ": variations[0].synth_args.occluder: expected true or false, got string");
  CHECK(error_of(R"("seeds": [0], "variations": [{"name": "a", "synth_args": {"distortion": [1, 2, 3]}}])") ==
        f + ": variations[0].synth_args.distortion: expected 4, 5, 8, 12 or 14 OpenCV distortion coefficients, got 3");
  CHECK(error_of(R"("variations": [{"name": "a"}])") == f + ": seeds: missing required field (expected an array of seeds or {\"from\": S, \"count\": N})");
  CHECK(error_of(R"("seeds": {"from": 0, "count": 100000}, "variations": [{"name": "a"}, {"name": "b"}])") ==
        f + ": (root): 1 scenarios x 2 variations x 100000 seeds x 1 shards = 200000 jobs: expected at most 100000 jobs in one plan "
            "(split the dataset into several specs)");
}

TEST_CASE("a plan's text reads back as the same plan, and a plan with a sequence outside its folder is refused", "[dataset]") {
  DatasetPlan plan;
  plan.name = "x";
  plan.spec = "/a/spec.json";
  plan.lctrack = "/b/lctrack";
  for (int i = 0; i < 3; ++i) {
    DatasetJob j;
    j.id = i;
    j.sequence = "seqs/s" + std::to_string(i / 2);
    j.shard_index = i % 2;
    j.shard_count = 2;
    j.argv = {"/b/lctrack", "synth", "--out", "it's \"quoted\""};
    plan.jobs.push_back(j);
  }
  const std::string text = dataset_plan_text(plan);
  const fs::path p = write_spec("plan.json", text);
  const DatasetPlan back = read_dataset_plan(p);
  CHECK(dataset_plan_text(back) == text);
  REQUIRE(back.jobs.size() == 3);
  CHECK(back.jobs[2].sequence == "seqs/s1");
  CHECK(back.jobs[1].shard_index == 1);
  CHECK(back.jobs[0].argv[3] == "it's \"quoted\"");

  plan.jobs[1].sequence = "../elsewhere";
  const fs::path q = write_spec("plan_outside.json", dataset_plan_text(plan));
  CHECK_THROWS_WITH(read_dataset_plan(q), q.string() + ": jobs[1].sequence: expected a folder inside the plan's folder, got \"../elsewhere\"");
}
