// synth's manifests: in progress from the first write, complete with every
// file and its size at the end; --resume continues an interrupted run to the
// bytes of an uninterrupted one (real rendering, real files).
#include "synth/synthesizer.hpp"
#include "tests/synth/synth_test_util.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "core/error.hpp"
#include "scenarios/sequence_manifest.hpp"

using namespace lct;
namespace fs = std::filesystem;
using Catch::Contains;

namespace {

const fs::path& kPiston = test::kPistonScenario;

fs::path scratch(const std::string& name) { return test::scratch("synth_manifest", name); }

Scenario tiny_piston(int frames) {
  Scenario s = load_scenario(kPiston);
  synth::SynthOverrides o;
  o.frames = frames;
  o.width = 96;
  o.height = 72;
  o.noise_sigma = 3.0;  // the noise is seeded per frame and camera: a resumed frame draws the same
  synth::apply_overrides(s, o);
  return s;
}

/// Thrown from the progress callback: the run stops there, as a killed one
/// would, with the frames submitted so far written.
struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

/// Runs synth into options.out and stops it after `frames` frames.
void interrupted_run(const Scenario& s, const synth::SynthOptions& options, int frames) {
  const auto stop = [frames](const synth::SynthProgress& p) {
    if (p.frames_done == frames) throw Interrupted();
  };
  CHECK_THROWS_AS(synth::synthesize(s, options, stop), Interrupted);
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("synth: the complete manifest lists every file written with its size", "[synth][manifest]") {
  const Scenario s = tiny_piston(3);
  synth::SynthOptions opt;
  opt.out = scratch("complete");
  opt.threads = 1;
  synth::synthesize(s, opt);
  const SequenceManifest m = read_manifest(opt.out / "manifest.json");
  CHECK(m.status == ManifestStatus::kComplete);
  CHECK(m.frames_total == 3);
  CHECK(m.shard_count == 1);
  CHECK(m.frames_in_shard == 3);
  // Every file of the directory but the manifest itself, each once, with its size.
  std::map<std::string, std::string> files = test::tree_without_manifests(opt.out);
  CHECK(files.count("cam1/000002.png") == 1);
  CHECK(files.count("meshes/rod_rod.glb") + files.count("meshes/crank_crank.glb") >= 1);
  REQUIRE(m.files.size() == files.size());
  for (const ManifestFile& f : m.files) {
    INFO(f.path);
    REQUIRE(files.count(f.path) == 1);
    CHECK(files.at(f.path).size() == f.bytes);
  }
  CHECK(m.files.front().path == "scenario.json");
  const SequenceCompleteness c = check_sequence_complete(opt.out);
  CHECK(c.marked);
  CHECK(c.frames_total == 3);
}

TEST_CASE("synth: the manifest says in progress while frames are written and after an interruption", "[synth][manifest]") {
  const Scenario s = tiny_piston(6);
  synth::SynthOptions opt;
  opt.out = scratch("in_progress");
  opt.threads = 1;
  bool seen = false;
  synth::synthesize(s, opt, [&](const synth::SynthProgress& p) {
    if (p.frames_done != 1) return;
    seen = true;
    CHECK(read_manifest(opt.out / "manifest.json").status == ManifestStatus::kInProgress);
    CHECK_THAT(error_of([&] { check_sequence_complete(opt.out); }), Contains("in progress: synth did not finish") && Contains("of 6 frames"));
  });
  CHECK(seen);
  CHECK(read_manifest(opt.out / "manifest.json").status == ManifestStatus::kComplete);

  const fs::path dir = scratch("interrupted");
  synth::SynthOptions cut = opt;
  cut.out = dir;
  interrupted_run(s, cut, 2);
  CHECK(read_manifest(dir / "manifest.json").status == ManifestStatus::kInProgress);
  CHECK_THAT(error_of([&] { check_sequence_complete(dir); }), Contains((dir / "manifest.json").string()) && Contains("2 of 6 frames"));
}

TEST_CASE("synth --resume continues an interrupted run to the bytes of an uninterrupted one", "[synth][manifest]") {
  const Scenario s = tiny_piston(7);
  synth::SynthOptions whole;
  whole.out = scratch("resume_reference");
  whole.threads = 2;
  synth::synthesize(s, whole);

  synth::SynthOptions opt = whole;
  opt.out = scratch("resumed");
  interrupted_run(s, opt, 3);
  // What a kill -9 can leave besides: a temporary of a frame being encoded, and a frame of which
  // only some files were renamed into place.
  std::ofstream(opt.out / "cam0" / "000004.png.tmp.4242.7") << "half an encoded PNG";
  fs::remove(opt.out / "mask1" / "000002.png");
  REQUIRE(fs::exists(opt.out / "cam0" / "000002.png"));
  opt.resume = true;
  const synth::SynthSummary summary = synth::synthesize(s, opt);
  CHECK(summary.frames_skipped == 2);  // frames 0 and 1; frame 2 lacks a mask
  CHECK(summary.frames_written == 5);
  CHECK_THAT(summary.one_line(), Contains("wrote 5 of 7 frames") && Contains("2 frames already present, skipped"));
  CHECK(test::tree(opt.out) == test::tree(whole.out));
  CHECK(check_sequence_complete(opt.out).marked);

  // Resuming a complete sequence writes nothing and says so.
  const auto before = fs::last_write_time(opt.out / "manifest.json");
  const synth::SynthSummary again = synth::synthesize(s, opt);
  CHECK(again.already_complete);
  CHECK(again.frames_written == 0);
  CHECK_THAT(again.one_line(), Contains("says complete: nothing to resume"));
  CHECK(fs::last_write_time(opt.out / "manifest.json") == before);
}

TEST_CASE("synth --resume of one shard completes the sharded directory", "[synth][manifest]") {
  const Scenario s = tiny_piston(5);
  synth::SynthOptions single;
  single.out = scratch("shard_reference");
  synth::synthesize(s, single);
  const fs::path dir = scratch("shards");
  synth::SynthOptions shard;
  shard.out = dir;
  shard.shard_count = 2;
  shard.shard_index = 0;
  synth::synthesize(s, shard);
  shard.shard_index = 1;
  interrupted_run(s, shard, 1);
  CHECK_THAT(error_of([&] { check_sequence_complete(dir); }), Contains("manifest.shard-1-of-2.json: status: in progress") &&
                                                                   Contains("1 of shard 1/2's 2 frames"));
  // The other shard's manifest is not this shard's to resume from.
  fs::rename(dir / "manifest.shard-1-of-2.json", dir / "kept.json");
  shard.resume = true;
  CHECK_THAT(error_of([&] { synth::synthesize(s, shard); }),
             Contains("--resume: " + (dir / "manifest.shard-1-of-2.json").string() + ": missing") && Contains("shard 1/2"));
  fs::rename(dir / "kept.json", dir / "manifest.shard-1-of-2.json");
  CHECK(synth::synthesize(s, shard).frames_skipped == 1);
  CHECK(check_sequence_complete(dir).manifests == 2);
  CHECK(test::tree_without_manifests(dir) == test::tree_without_manifests(single.out));
}

TEST_CASE("synth --resume refuses a directory it cannot continue, naming what differs", "[synth][manifest]") {
  const Scenario s = tiny_piston(4);
  synth::SynthOptions opt;
  opt.out = scratch("refused");
  opt.threads = 1;
  interrupted_run(s, opt, 1);
  opt.resume = true;
  SECTION("another scenario") {
    const Scenario longer = tiny_piston(5);
    CHECK_THAT(error_of([&] { synth::synthesize(longer, opt); }),
               Contains("--resume: " + (opt.out / "scenario.json").string() + ": differs from this run's scenario: motion.frames: 4, expected 5"));
  }
  SECTION("with --force") {
    opt.force = true;
    CHECK_THAT(error_of([&] { synth::synthesize(s, opt); }), Contains("--resume: not with --force"));
  }
  SECTION("no manifest") {
    fs::remove(opt.out / "manifest.json");
    CHECK_THAT(error_of([&] { synth::synthesize(s, opt); }),
               Contains("--resume: " + (opt.out / "manifest.json").string() + ": missing") && Contains("nothing to resume"));
  }
  SECTION("no directory") {
    opt.out = scratch("refused_none");
    CHECK_THAT(error_of([&] { synth::synthesize(s, opt); }), Contains("no such directory"));
  }
}

TEST_CASE("synth --force clears the manifests of an earlier run", "[synth][manifest]") {
  const Scenario s = tiny_piston(2);
  const fs::path dir = scratch("force");
  CHECK(test::synthesize_in_shards(s, dir, 2) == std::vector<int>{1, 1});
  synth::SynthOptions opt;
  opt.out = dir;
  opt.force = true;
  synth::synthesize(tiny_piston(3), opt);
  CHECK_FALSE(fs::exists(dir / "manifest.shard-0-of-2.json"));
  CHECK_FALSE(fs::exists(dir / "manifest.shard-1-of-2.json"));
  CHECK(check_sequence_complete(dir).frames_total == 3);
  // A run in shards of another count replaces the single run's manifest.
  CHECK(test::synthesize_in_shards(tiny_piston(3), dir, 3) == std::vector<int>{1, 1, 1});
  CHECK_FALSE(fs::exists(dir / "manifest.json"));
  CHECK(check_sequence_complete(dir).manifests == 3);
}
