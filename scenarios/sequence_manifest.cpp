#include "scenarios/sequence_manifest.hpp"

#include <algorithm>
#include <charconv>
#include <map>
#include <set>
#include <system_error>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/json_read.hpp"
#include "scenarios/sequence_layout.hpp"

namespace lct {
namespace {

namespace fs = std::filesystem;
namespace jr = json_read;
namespace mk = manifest_keys;
using nlohmann::json;
using ojson = nlohmann::ordered_json;

constexpr const char* kManifestStem = "manifest";
constexpr const char* kShardInfix = ".shard-";

/// A whole decimal int in [first, last); false otherwise.
bool whole_int(const char* first, const char* last, int* out) {
  const auto [end, ec] = std::from_chars(first, last, *out);
  return first != last && ec == std::errc() && end == last;
}

/// The shard of a manifest's file name: "manifest.json" is 0 of 1,
/// "manifest.shard-I-of-N.json" is I of N (N > 1, 0 <= I < N); false for
/// any other name.
bool shard_from_name(const std::string& name, int* index, int* count) {
  if (name == std::string(kManifestStem) + ".json") {
    *index = 0;
    *count = 1;
    return true;
  }
  const std::string head = std::string(kManifestStem) + kShardInfix, tail = ".json";
  if (name.size() <= head.size() + tail.size() || name.compare(0, head.size(), head) != 0 ||
      name.compare(name.size() - tail.size(), tail.size(), tail) != 0) {
    return false;
  }
  const std::string mid = name.substr(head.size(), name.size() - head.size() - tail.size());
  const std::size_t of = mid.find("-of-");
  if (of == std::string::npos) return false;
  return whole_int(mid.data(), mid.data() + of, index) && whole_int(mid.data() + of + 4, mid.data() + mid.size(), count) &&
         *count > 1 && *index >= 0 && *index < *count;
}

std::string shard_text(int index, int count) { return std::to_string(index) + "/" + std::to_string(count); }

/// The image folder and frame of "cam0/000012.png" (and maskN/, depthN/);
/// false for any other path.
bool frame_file(const std::string& path, std::string* folder, int* frame) {
  const std::size_t slash = path.find('/');
  if (slash == std::string::npos || path.find('/', slash + 1) != std::string::npos) return false;
  const std::string dir = path.substr(0, slash), file = path.substr(slash + 1);
  if (!is_image_folder_name(dir)) return false;
  const std::optional<int> f = parse_frame_file_name(file);
  if (!f) return false;
  *frame = *f;
  *folder = dir;
  return true;
}

/// A path that stays inside the directory: relative, '/'-separated, no
/// empty, "." or ".." part.
bool is_inside_path(const std::string& p) {
  if (p.empty() || p.front() == '/' || p.find('\\') != std::string::npos) return false;
  std::size_t start = 0;
  while (start <= p.size()) {
    const std::size_t end = std::min(p.find('/', start), p.size());
    const std::string part = p.substr(start, end - start);
    if (part.empty() || part == "." || part == "..") return false;
    start = end + 1;
  }
  return true;
}

const char* status_name(ManifestStatus s) { return s == ManifestStatus::kComplete ? mk::kComplete : mk::kInProgress; }

}  // namespace

fs::path manifest_path(const fs::path& dir, int shard_index, int shard_count) {
  if (shard_count <= 1) return dir / (std::string(kManifestStem) + ".json");
  return dir / (std::string(kManifestStem) + kShardInfix + std::to_string(shard_index) + "-of-" + std::to_string(shard_count) + ".json");
}

int shard_frame_count(int frames_total, int shard_index, int shard_count) {
  if (shard_count < 1 || shard_index < 0 || shard_index >= frames_total) return 0;
  return (frames_total - shard_index + shard_count - 1) / shard_count;
}

bool is_manifest_name(const std::string& filename) {
  const std::string head = std::string(kManifestStem) + ".", tail = ".json";
  return filename.size() >= head.size() + tail.size() - 1 && filename.compare(0, head.size(), head) == 0 &&
         filename.compare(filename.size() - tail.size(), tail.size(), tail) == 0;
}

void write_manifest(const SequenceManifest& m, const fs::path& dir) {
  // Written by hand, one file a line: a long sequence lists hundreds of
  // thousands of files.
  std::string text = "{\n";
  const auto field = [&text](const char* key, const ojson& value) {
    text += "  " + ojson(key).dump() + ": " + value.dump() + ",\n";
  };
  field(mk::kFormat, kManifestFormat);
  field(mk::kStatus, status_name(m.status));
  field(mk::kFramesTotal, m.frames_total);
  const auto key = [](const char* k) { return ojson(k).dump() + ": "; };
  text += "  " + key(mk::kShard) + "{" + key(mk::kShardIndex) + std::to_string(m.shard_index) + ", " + key(mk::kShardCount) +
          std::to_string(m.shard_count) + "},\n";
  field(mk::kFramesInShard, m.frames_in_shard);
  text += "  " + key(mk::kFiles) + "[";
  for (std::size_t i = 0; i < m.files.size(); ++i) {
    text += (i == 0 ? "\n    {" : ",\n    {") + key(mk::kFilePath) + ojson(m.files[i].path).dump() + ", " + key(mk::kFileBytes) +
            std::to_string(m.files[i].bytes) + "}";
  }
  text += m.files.empty() ? "]\n}\n" : "\n  ]\n}\n";
  write_text_atomic(manifest_path(dir, m.shard_index, m.shard_count), text);
}

SequenceManifest read_manifest(const fs::path& path) {
  const json root = jr::parse_file(path);
  const jr::Context ctx{path.string(), nullptr};
  if (!root.is_object()) jr::fail(ctx, "", std::string("expected a manifest object (\"") + kManifestFormat + "\")");
  const std::string fmt = jr::string(ctx, jr::require(ctx, root, "", mk::kFormat, std::string("\"") + kManifestFormat + "\""), mk::kFormat);
  if (fmt != kManifestFormat) jr::fail(ctx, mk::kFormat, std::string("expected \"") + kManifestFormat + "\", got \"" + fmt + "\"");
  SequenceManifest m;
  const std::string status_expected = std::string("\"") + mk::kInProgress + "\" or \"" + mk::kComplete + "\"";
  const std::string status = jr::string(ctx, jr::require(ctx, root, "", mk::kStatus, status_expected), mk::kStatus);
  if (status == mk::kComplete) {
    m.status = ManifestStatus::kComplete;
  } else if (status == mk::kInProgress) {
    m.status = ManifestStatus::kInProgress;
  } else {
    jr::fail(ctx, mk::kStatus, "expected " + status_expected + ", got \"" + status + "\"");
  }
  const std::string frames_expected = "1.." + std::to_string(limits::kMaxFrames) + " frames";
  m.frames_total = jr::integer(ctx, jr::require(ctx, root, "", mk::kFramesTotal, frames_expected), mk::kFramesTotal);
  if (m.frames_total < 1 || m.frames_total > limits::kMaxFrames) {
    jr::fail(ctx, mk::kFramesTotal, "expected " + frames_expected + ", got " + std::to_string(m.frames_total));
  }
  const json& shard = jr::require(ctx, root, "", mk::kShard, "{\"index\": I, \"count\": N}");
  jr::expect_object(ctx, shard, mk::kShard, {mk::kShardIndex, mk::kShardCount});
  const std::string index_path = jr::join(mk::kShard, mk::kShardIndex), count_path = jr::join(mk::kShard, mk::kShardCount);
  m.shard_count = jr::integer(ctx, jr::require(ctx, shard, mk::kShard, mk::kShardCount, "the number of shards"), count_path);
  if (m.shard_count < 1 || m.shard_count > limits::kMaxFrames) {
    jr::fail(ctx, count_path, "expected 1.." + std::to_string(limits::kMaxFrames) + " shards, got " + std::to_string(m.shard_count));
  }
  m.shard_index = jr::integer(ctx, jr::require(ctx, shard, mk::kShard, mk::kShardIndex, "the shard's index"), index_path);
  if (m.shard_index < 0 || m.shard_index >= m.shard_count) {
    jr::fail(ctx, index_path, "expected 0.." + std::to_string(m.shard_count - 1) + ", got " + std::to_string(m.shard_index));
  }
  const int expected_frames = shard_frame_count(m.frames_total, m.shard_index, m.shard_count);
  m.frames_in_shard = jr::integer(ctx, jr::require(ctx, root, "", mk::kFramesInShard, "the shard's number of frames"), mk::kFramesInShard);
  if (m.frames_in_shard != expected_frames) {
    jr::fail(ctx, mk::kFramesInShard, "expected " + std::to_string(expected_frames) + " (frames " + shard_text(m.shard_index, m.shard_count) +
                                          " of " + std::to_string(m.frames_total) + "), got " + std::to_string(m.frames_in_shard));
  }
  const json& files = jr::require(ctx, root, "", mk::kFiles, "an array of {\"path\", \"bytes\"}");
  if (!files.is_array()) jr::fail(ctx, mk::kFiles, "expected an array of {\"path\", \"bytes\"}");
  m.files.reserve(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    const std::string fp = jr::join(mk::kFiles, i);
    jr::expect_object(ctx, files[i], fp, {mk::kFilePath, mk::kFileBytes});
    ManifestFile f;
    const std::string pp = jr::join(fp, mk::kFilePath), bp = jr::join(fp, mk::kFileBytes);
    f.path = jr::string(ctx, jr::require(ctx, files[i], fp, mk::kFilePath, "a path relative to the sequence directory"), pp);
    if (!is_inside_path(f.path)) jr::fail(ctx, pp, "expected a '/'-separated path inside the sequence directory, got \"" + f.path + "\"");
    const json& bytes = jr::require(ctx, files[i], fp, mk::kFileBytes, "the file's size in bytes");
    if (!bytes.is_number_unsigned()) jr::fail(ctx, bp, "expected a size in bytes (an integer >= 0), got " + bytes.dump());
    f.bytes = bytes.get<std::uintmax_t>();
    m.files.push_back(std::move(f));
  }
  return m;
}

SequenceCompleteness check_sequence_complete(const fs::path& dir) {
  // The manifests, by shard index, with their file names.
  struct Found {
    fs::path path;
    SequenceManifest manifest;
  };
  std::map<int, Found> found;
  int count = 0;
  std::string count_from;  // the manifest that set `count`
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (!is_manifest_name(name)) continue;
    int index = 0, n = 0;
    if (!shard_from_name(name, &index, &n)) {
      throw InputError(it->path().string() + ": not a manifest name (expected manifest.json, or manifest.shard-I-of-N.json with N > 1 "
                                             "and 0 <= I < N)");
    }
    if (count != 0 && n != count) {
      throw InputError(dir.string() + ": manifests of different shard counts: " + count_from + " (" + std::to_string(count) +
                       (count == 1 ? " shard" : " shards") + ") and " + name + " (" + std::to_string(n) + (n == 1 ? " shard" : " shards") +
                       "; expected the manifests of one synth run)");
    }
    count = n;
    count_from = name;
    found[index] = Found{it->path(), {}};
  }
  if (ec) throw InputError(dir.string() + ": cannot list the directory: " + ec.message());
  SequenceCompleteness out;
  if (found.empty()) return out;  // no marker: a recording or an older sequence
  out.marked = true;
  out.manifests = static_cast<int>(found.size());

  const Found* first = nullptr;
  for (auto& [index, f] : found) {
    f.manifest = read_manifest(f.path);
    const SequenceManifest& m = f.manifest;
    if (m.shard_index != index || m.shard_count != count) {
      throw InputError(f.path.string() + ": " + mk::kShard + ": expected index " + std::to_string(index) + " and count " + std::to_string(count) +
                       " (the file's name), got " + shard_text(m.shard_index, m.shard_count));
    }
    if (!first) {
      first = &f;
    } else if (m.frames_total != first->manifest.frames_total) {
      throw InputError(f.path.string() + ": " + mk::kFramesTotal + ": " + std::to_string(m.frames_total) + ", " +
                       first->path.filename().string() + " says " + std::to_string(first->manifest.frames_total) +
                       " (expected the manifests of one synth run)");
    }
  }
  const int frames_total = first->manifest.frames_total;
  out.frames_total = frames_total;

  for (const auto& [index, f] : found) {
    if (f.manifest.status == ManifestStatus::kComplete) continue;
    // The frames present: the shard's cam0/ files (each written whole, under a temporary name first).
    int present = 0;
    const fs::path colour0 = dir / image_folder_name(ImageKind::kColour, 0);
    for (int frame = index; frame < frames_total; frame += count)
      present += fs::exists(colour0 / frame_file_name(frame), ec) ? 1 : 0;
    const std::string of_what = count > 1 ? " of shard " + shard_text(index, count) + "'s " : " of ";
    throw InputError(f.path.string() + ": " + mk::kStatus + ": in progress: synth did not finish (" + std::to_string(present) + of_what +
                     std::to_string(f.manifest.frames_in_shard) + " frames in cam0/; expected \"" + mk::kComplete +
                     "\": finish it with lctrack synth ... --resume, or synthesise it again)");
  }
  for (int index = 0; index < count; ++index) {
    if (found.count(index)) continue;
    throw InputError(dir.string() + ": shard " + shard_text(index, count) + " has no manifest (expected " +
                     manifest_path(dir, index, count).filename().string() + " beside " + count_from +
                     ": that shard was not run, or not into this directory)");
  }

  // Every listed file, by stat; and per image folder the frames listed.
  std::map<std::string, std::vector<bool>> listed;  // folder -> frame -> listed
  for (const auto& [index, f] : found) {
    for (const ManifestFile& file : f.manifest.files) {
      const fs::path p = dir / file.path;
      const std::uintmax_t bytes = fs::file_size(p, ec);
      if (ec) {
        throw InputError(p.string() + ": " + (ec == std::errc::no_such_file_or_directory ? std::string("missing") : ec.message()) + " (" +
                         f.path.string() + " lists it with " + std::to_string(file.bytes) + " bytes)");
      }
      if (bytes != file.bytes) {
        throw InputError(p.string() + ": " + std::to_string(bytes) + " bytes, " + f.path.string() + " says " + std::to_string(file.bytes) +
                         " (the file was changed or cut short after synth wrote it)");
      }
      std::string folder;
      int frame = 0;
      if (!frame_file(file.path, &folder, &frame)) continue;
      if (frame >= frames_total) {
        throw InputError(f.path.string() + ": " + mk::kFiles + ": " + file.path + ": frame " + std::to_string(frame) + " is beyond " +
                         mk::kFramesTotal + " (" + std::to_string(frames_total) + ")");
      }
      std::vector<bool>& frames = listed[folder];
      frames.resize(static_cast<std::size_t>(frames_total), false);
      frames[static_cast<std::size_t>(frame)] = true;
    }
  }
  if (!listed.count(image_folder_name(ImageKind::kColour, 0))) {
    throw InputError(first->path.string() + ": " + mk::kFiles + ": lists no frame of cam0/ (expected frames 0.." +
                     std::to_string(frames_total - 1) + " of every camera)");
  }
  for (const auto& [folder, frames] : listed) {
    const auto gap = std::find(frames.begin(), frames.end(), false);
    if (gap == frames.end()) continue;
    const int frame = static_cast<int>(gap - frames.begin());
    const fs::path& named = found.at(frame % count).path;
    throw InputError(named.string() + ": " + mk::kFiles + ": lists no " + folder + "/" + frame_file_name(frame) + " (expected frames 0.." +
                     std::to_string(frames_total - 1) + " of " + folder + "/)");
  }
  // No image the manifests do not list: the tracker reads every .png of an
  // image folder (cam*, mask*, depth*) as a frame, so a frame of a longer
  // run, a copy under another name (7.png beside 000007.png) or a camera's
  // folder added after synth would be read unchecked.
  std::set<std::string> listed_paths;
  for (const auto& [index, f] : found)
    for (const ManifestFile& file : f.manifest.files) listed_paths.insert(file.path);
  for (const fs::directory_entry& sub : fs::directory_iterator(dir, ec)) {
    const std::string folder = sub.path().filename().string();
    if (!sub.is_directory(ec) || !is_image_folder_name(folder)) continue;
    for (const fs::directory_entry& e : fs::directory_iterator(sub.path(), ec)) {
      if (e.path().extension() != ".png" || !(e.is_regular_file(ec) || e.is_symlink(ec))) continue;
      if (listed_paths.count(folder + "/" + e.path().filename().string())) continue;
      throw InputError(e.path().string() + ": an image no manifest lists (" + first->path.filename().string() + " says " +
                       std::to_string(frames_total) + " frames, " + frame_file_name(0) + ".." + frame_file_name(frames_total - 1) +
                       (listed.count(folder) ? "" : ", and no " + folder + "/ folder") + "; remove it, or synth the sequence again)");
    }
  }
  return out;
}

}  // namespace lct
