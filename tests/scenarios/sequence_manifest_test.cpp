// The sequence manifest's reader (check_sequence_complete) on directories
// written here: the files are real, their contents arbitrary (the reader
// only stats them).
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "scenarios/sequence_manifest.hpp"
#include "tests/scenarios/test_util.hpp"

namespace lct {
namespace {
namespace fs = std::filesystem;
using Catch::Contains;

std::string frame(int f) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d.png", f);
  return buf;
}

/// A directory as a shard of synth would leave it: common files, cam0/,
/// cam1/, mask0/ of its frames with distinct sizes; returns its complete manifest
/// (written).
SequenceManifest write_shard(const fs::path& dir, int frames, int index = 0, int count = 1) {
  SequenceManifest m;
  m.status = ManifestStatus::kComplete;
  m.frames_total = frames;
  m.shard_index = index;
  m.shard_count = count;
  m.frames_in_shard = shard_frame_count(frames, index, count);
  const auto add = [&](const std::string& rel, std::size_t bytes) {
    test::write_file(dir / rel, std::string(bytes, 'x'));
    m.files.push_back({rel, bytes});
  };
  add("scenario.json", 40);
  add("gt.json", 30);
  add("meshes/rod_rod.glb", 20);
  for (int f = index; f < frames; f += count) {
    add("cam0/" + frame(f), 100 + f);
    add("cam1/" + frame(f), 200 + f);
    add("mask0/" + frame(f), 50 + f);
  }
  write_manifest(m, dir);
  return m;
}

std::string error_of(const fs::path& dir) {
  try {
    check_sequence_complete(dir);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST_CASE("sequence manifest: a complete sequence is accepted, an unmarked directory too", "[scenarios][manifest]") {
  const fs::path dir = test::scratch("manifest_complete");
  const SequenceManifest written = write_shard(dir, 3);
  const SequenceCompleteness c = check_sequence_complete(dir);
  CHECK(c.marked);
  CHECK(c.manifests == 1);
  CHECK(c.frames_total == 3);
  const SequenceManifest back = read_manifest(dir / "manifest.json");
  CHECK(back.status == ManifestStatus::kComplete);
  CHECK(back.frames_in_shard == 3);
  REQUIRE(back.files.size() == written.files.size());
  CHECK(back.files[3].path == "cam0/000000.png");
  CHECK(back.files[3].bytes == 100);

  fs::remove(dir / "manifest.json");
  const SequenceCompleteness unmarked = check_sequence_complete(dir);
  CHECK_FALSE(unmarked.marked);
  CHECK(unmarked.manifests == 0);
}

TEST_CASE("sequence manifest: an in-progress sequence is refused with the frames present", "[scenarios][manifest]") {
  const fs::path dir = test::scratch("manifest_in_progress");
  SequenceManifest m = write_shard(dir, 5);
  fs::remove(dir / "cam0" / frame(3));
  fs::remove(dir / "cam0" / frame(4));
  m.status = ManifestStatus::kInProgress;
  m.files.clear();
  write_manifest(m, dir);
  const std::string e = error_of(dir);
  CHECK_THAT(e, Contains((dir / "manifest.json").string()) && Contains("in progress: synth did not finish") &&
                    Contains("3 of 5 frames") && Contains("--resume"));
}

TEST_CASE("sequence manifest: a listed file missing or of another size is named", "[scenarios][manifest]") {
  SECTION("a deleted frame") {
    const fs::path dir = test::scratch("manifest_deleted");
    write_shard(dir, 4);
    fs::remove(dir / "cam1" / frame(2));
    CHECK_THAT(error_of(dir), Contains((dir / "cam1" / frame(2)).string() + ": missing") && Contains("manifest.json lists it with 202 bytes"));
  }
  SECTION("a truncated frame") {
    const fs::path dir = test::scratch("manifest_truncated");
    write_shard(dir, 4);
    fs::resize_file(dir / "mask0" / frame(1), 7);
    CHECK_THAT(error_of(dir), Contains((dir / "mask0" / frame(1)).string() + ": 7 bytes, " + (dir / "manifest.json").string() + " says 51"));
  }
  SECTION("a common file changed") {
    const fs::path dir = test::scratch("manifest_gt_changed");
    write_shard(dir, 2);
    test::write_file(dir / "gt.json", "{}");
    CHECK_THAT(error_of(dir), Contains((dir / "gt.json").string() + ": 2 bytes") && Contains("says 30"));
  }
}

TEST_CASE("sequence manifest: shards are checked together", "[scenarios][manifest]") {
  SECTION("all shards complete") {
    const fs::path dir = test::scratch("manifest_shards");
    for (int i = 0; i < 3; ++i) write_shard(dir, 7, i, 3);
    CHECK(check_sequence_complete(dir).manifests == 3);
  }
  SECTION("a missing shard manifest") {
    const fs::path dir = test::scratch("manifest_shard_missing");
    write_shard(dir, 7, 0, 3);
    write_shard(dir, 7, 2, 3);
    CHECK_THAT(error_of(dir), Contains(dir.string()) && Contains("shard 1/3 has no manifest") && Contains("manifest.shard-1-of-3.json"));
  }
  SECTION("one shard in progress") {
    const fs::path dir = test::scratch("manifest_shard_in_progress");
    write_shard(dir, 7, 0, 2);
    SequenceManifest m = write_shard(dir, 7, 1, 2);
    m.status = ManifestStatus::kInProgress;
    write_manifest(m, dir);
    CHECK_THAT(error_of(dir), Contains("manifest.shard-1-of-2.json: status: in progress") && Contains("3 of shard 1/2's 3 frames"));
  }
  SECTION("mixed shard counts") {
    const fs::path dir = test::scratch("manifest_mixed");
    write_shard(dir, 4);
    write_shard(dir, 4, 0, 2);
    CHECK_THAT(error_of(dir), Contains("manifests of different shard counts") && Contains("manifest.json") &&
                                  Contains("manifest.shard-0-of-2.json"));
  }
  SECTION("different sequence lengths") {
    const fs::path dir = test::scratch("manifest_lengths");
    write_shard(dir, 4, 0, 2);
    write_shard(dir, 6, 1, 2);
    CHECK_THAT(error_of(dir), Contains("frames_total") && Contains("says 4"));
  }
}

TEST_CASE("sequence manifest: malformed manifests are named with the JSON path", "[scenarios][manifest]") {
  const fs::path dir = test::scratch("manifest_malformed");
  write_shard(dir, 3);
  const std::string good = [&] {
    std::ifstream in(dir / "manifest.json");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  const auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const std::size_t at = t.find(from);
    REQUIRE(at != std::string::npos);
    t.replace(at, from.size(), to);
    test::write_file(dir / "manifest.json", t);
    return error_of(dir);
  };
  const std::string file = (dir / "manifest.json").string();
  CHECK_THAT(with("\"complete\"", "\"done\""), Contains(file + ": status: expected \"in_progress\" or \"complete\", got \"done\""));
  CHECK_THAT(with("lctrack-manifest/1", "lctrack-manifest/2"), Contains(file + ": format: expected \"lctrack-manifest/1\""));
  CHECK_THAT(with("\"frames_in_shard\": 3", "\"frames_in_shard\": 2"), Contains(file + ": frames_in_shard: expected 3"));
  CHECK_THAT(with("\"bytes\": 40", "\"bytes\": -40"), Contains(file + ": files[0].bytes: expected a size in bytes"));
  CHECK_THAT(with("\"scenario.json\"", "\"../scenario.json\""), Contains(file + ": files[0].path: expected a '/'-separated path inside"));
  CHECK_THAT(with("\"index\": 0", "\"index\": 1"), Contains(file + ": shard.index: expected 0..0, got 1"));
  CHECK_THAT(with("{", "["), Contains(file + ":") && Contains("malformed JSON"));
  // Frames that do not cover 0..frames_total-1.
  CHECK_THAT(with("\"frames_total\": 3", "\"frames_total\": 4"), Contains(file + ": frames_in_shard: expected 4"));
  test::write_file(dir / "manifest.json", good);
  CHECK(error_of(dir).empty());
  test::write_file(dir / "manifest.shard-x.json", good);
  CHECK_THAT(error_of(dir), Contains("manifest.shard-x.json: not a manifest name"));
}

TEST_CASE("sequence manifest: every image folder must list frames 0..frames_total-1", "[scenarios][manifest]") {
  const fs::path dir = test::scratch("manifest_coverage");
  SequenceManifest m = write_shard(dir, 3);
  std::erase_if(m.files, [](const ManifestFile& f) { return f.path == "cam1/000001.png"; });
  write_manifest(m, dir);
  CHECK_THAT(error_of(dir), Contains((dir / "manifest.json").string() + ": files: lists no cam1/000001.png") && Contains("frames 0..2"));
  std::erase_if(m.files, [](const ManifestFile& f) { return f.path.rfind("cam0/", 0) == 0; });
  write_manifest(m, dir);
  CHECK_THAT(error_of(dir), Contains("lists no frame of cam0/"));
}

TEST_CASE("sequence manifest: a frame no manifest lists is refused, other files are not", "[scenarios][manifest]") {
  const fs::path dir = test::scratch("manifest_extra");
  write_shard(dir, 3);
  test::write_file(dir / "cam0" / "notes.txt", "mine\n");  // not a frame
  test::write_file(dir / "trk" / "cam0" / frame(7), "x");    // a track output inside the sequence: not its frame
  CHECK(error_of(dir).empty());
  SECTION("a frame beyond frames_total, as a longer run leaves it") {
    test::write_file(dir / "mask0" / frame(3), "x");
    CHECK_THAT(error_of(dir), Contains((dir / "mask0" / frame(3)).string() + ": an image no manifest lists (manifest.json says 3 frames, 000000.png..000002.png;"));
  }
  SECTION("a frame under another name, which the tracker would read instead") {
    test::write_file(dir / "cam0" / "1.png", "x");
    CHECK_THAT(error_of(dir), Contains((dir / "cam0" / "1.png").string() + ": an image no manifest lists"));
  }
  SECTION("a PNG that is no frame name, which the tracker would read as a frame") {
    test::write_file(dir / "cam1" / "extra.png", "x");
    CHECK_THAT(error_of(dir), Contains((dir / "cam1" / "extra.png").string() + ": an image no manifest lists"));
  }
  SECTION("a camera's folder added after synth") {
    test::write_file(dir / "cam2" / frame(0), "x");
    CHECK_THAT(error_of(dir), Contains((dir / "cam2" / frame(0)).string() + ": an image no manifest lists") && Contains("and no cam2/ folder"));
  }
}

}  // namespace
}  // namespace lct
