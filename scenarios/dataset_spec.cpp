#include "scenarios/dataset_spec.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/json_read.hpp"

namespace lct {
namespace {

namespace jr = json_read;
using nlohmann::json;

/// Shortest text that reads back as the same double ("3", "0.25", "1e-05").
std::string number_text(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

/// A whole number of any size as digits ("1000000000", not "1e+09").
std::string whole_text(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.0f", v);
  return buf;
}

bool safe_name(const std::string& s) {
  if (s.empty() || s.size() > 64 || s[0] == '.' || s[0] == '-') return false;
  for (const char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

constexpr const char* kNameRule = "1..64 characters of [A-Za-z0-9._-], not starting with '.' or '-'";

std::string name_at(const jr::Context& ctx, const json& j, const std::string& path) {
  const std::string s = jr::string(ctx, j, path);
  if (!safe_name(s)) jr::fail(ctx, path, std::string("expected a name of ") + kNameRule + ", got \"" + s + "\"");
  return s;
}

/// An integer of `j` in [lo, hi] ("expected <what>").
long long integer_in(const jr::Context& ctx, const json& j, const std::string& path, long long lo, long long hi,
                     const std::string& what) {
  if (!j.is_number_integer()) jr::fail(ctx, path, "expected " + what + ", got " + std::string(j.type_name()));
  if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) {
    jr::fail(ctx, path, "expected " + what + ", got " + std::to_string(j.get<std::uint64_t>()));
  }
  const long long v = j.get<long long>();
  if (v < lo || v > hi) jr::fail(ctx, path, "expected " + what + ", got " + std::to_string(v));
  return v;
}

double number_in(const jr::Context& ctx, const json& j, const std::string& path, double lo, double hi, const std::string& what) {
  if (!j.is_number()) jr::fail(ctx, path, "expected " + what + ", got " + std::string(j.type_name()));
  const double v = j.get<double>();
  if (!std::isfinite(v) || v < lo || v > hi) jr::fail(ctx, path, "expected " + what + ", got " + number_text(v));
  return v;
}

bool boolean_at(const jr::Context& ctx, const json& j, const std::string& path) {
  if (!j.is_boolean()) jr::fail(ctx, path, "expected true or false, got " + std::string(j.type_name()));
  return j.get<bool>();
}

/// Seeds up to 2^53: every one is exact in a JSON number.
constexpr long long kMaxSeed = 9007199254740991LL;

DatasetSynthArgs read_synth_args(const jr::Context& ctx, const json& j, const std::string& path) {
  jr::expect_object(ctx, j, path, {"background", "distractors", "occluder", "noise", "blur", "distortion", "size", "depth"});
  DatasetSynthArgs a;
  if (const json* v = jr::optional(j, "background")) {
    const std::string p = jr::join(path, "background");
    const std::string s = jr::string(ctx, *v, p);
    if (s != "plain" && s != "clutter") jr::fail(ctx, p, "expected \"plain\" or \"clutter\", got \"" + s + "\"");
    a.background = s;
  }
  if (const json* v = jr::optional(j, "distractors")) {
    a.distractors = static_cast<int>(integer_in(ctx, *v, jr::join(path, "distractors"), 0, limits::kMaxDistractors,
                                                "an integer in [0, " + std::to_string(limits::kMaxDistractors) + "]"));
  }
  if (const json* v = jr::optional(j, "occluder")) a.occluder = boolean_at(ctx, *v, jr::join(path, "occluder"));
  if (const json* v = jr::optional(j, "noise")) {
    a.noise = number_in(ctx, *v, jr::join(path, "noise"), 0.0, limits::kMaxNoiseSigma8bit,
                        "a number in [0, " + number_text(limits::kMaxNoiseSigma8bit) + "] (grey levels)");
  }
  if (const json* v = jr::optional(j, "blur")) {
    a.blur = number_in(ctx, *v, jr::join(path, "blur"), 0.0, limits::kMaxBlurSigmaPx,
                       "a number in [0, " + number_text(limits::kMaxBlurSigmaPx) + "] (pixels)");
  }
  if (const json* v = jr::optional(j, "distortion")) {
    const std::string p = jr::join(path, "distortion");
    std::vector<double> d = jr::numbers(ctx, *v, p);
    if (d.size() != 4 && d.size() != 5 && d.size() != 8 && d.size() != 12 && d.size() != 14) {
      jr::fail(ctx, p, "expected 4, 5, 8, 12 or 14 OpenCV distortion coefficients, got " + std::to_string(d.size()));
    }
    a.distortion = std::move(d);
  }
  if (const json* v = jr::optional(j, "size")) {
    const std::string p = jr::join(path, "size");
    const std::string range = std::to_string(limits::kMinImageSide) + ".." + std::to_string(limits::kMaxImageSide);
    const std::string what = "\"WIDTHxHEIGHT\" in pixels, each " + range + " (e.g. \"160x120\")";
    if (!v->is_string()) jr::fail(ctx, p, "expected " + what + ", got " + std::string(v->type_name()));
    const std::string s = v->get<std::string>();
    const std::size_t x = s.find('x');
    int w = 0, h = 0;
    const auto whole = [](const char* first, const char* last, int* out) {
      const auto [end, ec] = std::from_chars(first, last, *out);
      return first != last && ec == std::errc() && end == last;
    };
    if (x == std::string::npos || !whole(s.data(), s.data() + x, &w) || !whole(s.data() + x + 1, s.data() + s.size(), &h) ||
        w < limits::kMinImageSide || h < limits::kMinImageSide || w > limits::kMaxImageSide || h > limits::kMaxImageSide) {
      jr::fail(ctx, p, "expected " + what + ", got \"" + s + "\"");
    }
    a.width = w;
    a.height = h;
  }
  if (const json* v = jr::optional(j, "depth")) a.depth = boolean_at(ctx, *v, jr::join(path, "depth"));
  return a;
}

}  // namespace

std::vector<std::string> DatasetSynthArgs::flags() const {
  std::vector<std::string> f;
  if (background) f.insert(f.end(), {"--background", *background});
  if (distractors) f.insert(f.end(), {"--distractors", std::to_string(*distractors)});
  if (occluder) f.insert(f.end(), {"--occluder", *occluder ? "on" : "off"});
  if (noise) f.insert(f.end(), {"--noise", number_text(*noise)});
  if (blur) f.insert(f.end(), {"--blur", number_text(*blur)});
  if (distortion) {
    std::string s;
    for (std::size_t i = 0; i < distortion->size(); ++i) {
      if (i > 0) s += ',';
      s += number_text((*distortion)[i]);
    }
    f.insert(f.end(), {"--distortion", s});
  }
  if (width && height) f.insert(f.end(), {"--size", std::to_string(*width) + "x" + std::to_string(*height)});
  if (depth) f.push_back("--depth");
  return f;
}

long long DatasetSpec::job_count() const {
  return static_cast<long long>(scenarios.size()) * static_cast<long long>(variations.size()) *
         static_cast<long long>(seeds.size()) * shards;
}

DatasetSpec read_dataset_spec(const std::filesystem::path& path) {
  DatasetSpec spec;
  spec.file = path.string();
  const jr::Context ctx{spec.file, &spec.warnings};
  const json root = jr::parse_file(path);
  jr::expect_object(ctx, root, "", {"format", "name", "scenarios", "seeds", "variations", "frames", "shards", "threads"});
  const std::string format = jr::string(ctx, jr::require(ctx, root, "", "format", std::string("\"") + kDatasetSpecFormat + "\""), "format");
  if (format != kDatasetSpecFormat) {
    jr::fail(ctx, "format", std::string("expected \"") + kDatasetSpecFormat + "\", got \"" + format + "\"");
  }
  spec.name = path.stem().string();
  if (const json* n = jr::optional(root, "name")) {
    spec.name = name_at(ctx, *n, "name");
  } else if (!safe_name(spec.name)) {
    jr::fail(ctx, "name", std::string("missing, and the file's stem '") + spec.name + "' is no name (expected a name of " + kNameRule + ")");
  }
  // Each list is at most kMaxDatasetJobs long (one job each at least); the
  // product is checked below.
  const long long cap = limits::kMaxDatasetJobs;
  const std::string cap_text = std::to_string(cap);

  const json& scen = jr::require(ctx, root, "", "scenarios", "a non-empty array of {\"scenario\": FILE}");
  if (!scen.is_array() || scen.empty()) {
    jr::fail(ctx, "scenarios", "expected a non-empty array of {\"scenario\": FILE}, got " + std::string(scen.is_array() ? "[]" : scen.type_name()));
  }
  if (static_cast<long long>(scen.size()) > cap) {
    jr::fail(ctx, "scenarios", "expected at most " + cap_text + " entries, got " + std::to_string(scen.size()));
  }
  const std::filesystem::path base = path.parent_path();
  std::map<std::string, std::string> scenario_names;  // name -> json path
  for (std::size_t i = 0; i < scen.size(); ++i) {
    const std::string p = jr::join("scenarios", i);
    jr::expect_object(ctx, scen[i], p, {"scenario", "preset", "name", "frames"});
    DatasetScenario s;
    s.json_path = p;
    const std::string file = jr::string(ctx, jr::require(ctx, scen[i], p, "scenario", "a scenario file, relative to the spec's folder"),
                                        jr::join(p, "scenario"));
    if (file.empty()) jr::fail(ctx, jr::join(p, "scenario"), "expected a scenario file, got \"\"");
    s.file = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : base / file;
    if (!std::filesystem::is_regular_file(s.file)) {
      jr::fail(ctx, jr::join(p, "scenario"), "'" + s.file.string() + "': no such file (expected a scenario file, relative to the spec's folder)");
    }
    s.preset = jr::string_or(ctx, scen[i], p, "preset", "");
    if (const json* n = jr::optional(scen[i], "name")) {
      s.name = name_at(ctx, *n, jr::join(p, "name"));
    } else {
      s.name = !s.preset.empty() ? s.preset : s.file.parent_path().filename().string();
      if (!safe_name(s.name)) {
        jr::fail(ctx, jr::join(p, "name"), "missing, and '" + s.name + "' (its preset or folder) is no name (expected a name of " + kNameRule + ")");
      }
    }
    if (const json* f = jr::optional(scen[i], "frames")) {
      s.frames = static_cast<int>(integer_in(ctx, *f, jr::join(p, "frames"), 1, limits::kMaxFrames,
                                             "an integer in [1, " + std::to_string(limits::kMaxFrames) + "]"));
    }
    const auto [it, fresh] = scenario_names.emplace(s.name, p);
    if (!fresh) {
      jr::fail(ctx, p, "name '" + s.name + "' repeats " + it->second + "'s (expected unique scenario names: give one a \"name\")");
    }
    spec.scenarios.push_back(std::move(s));
  }

  const json& seeds = jr::require(ctx, root, "", "seeds", "an array of seeds or {\"from\": S, \"count\": N}");
  const std::string seed_what = "a seed, an integer in [0, 2^53)";
  if (seeds.is_array()) {
    if (seeds.empty()) jr::fail(ctx, "seeds", "expected at least one seed, got []");
    if (static_cast<long long>(seeds.size()) > cap) {
      jr::fail(ctx, "seeds", "expected at most " + cap_text + " seeds, got " + std::to_string(seeds.size()));
    }
    std::map<long long, std::size_t> seen;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      const long long s = integer_in(ctx, seeds[i], jr::join("seeds", i), 0, kMaxSeed, seed_what);
      const auto [it, fresh] = seen.emplace(s, i);
      if (!fresh) jr::fail(ctx, jr::join("seeds", i), "seed " + std::to_string(s) + " repeats seeds[" + std::to_string(it->second) + "] (expected distinct seeds)");
      spec.seeds.push_back(s);
    }
  } else if (seeds.is_object()) {
    jr::expect_object(ctx, seeds, "seeds", {"from", "count"});
    const long long from = integer_in(ctx, jr::require(ctx, seeds, "seeds", "from", seed_what), "seeds.from", 0, kMaxSeed, seed_what);
    const long long count = integer_in(ctx, jr::require(ctx, seeds, "seeds", "count", "the number of seeds, 1.." + cap_text),
                                       "seeds.count", 1, cap, "the number of seeds, an integer in [1, " + cap_text + "]");
    if (from + count - 1 > kMaxSeed) jr::fail(ctx, "seeds", "expected from + count - 1 < 2^53");
    for (long long s = from; s < from + count; ++s) spec.seeds.push_back(s);
  } else {
    jr::fail(ctx, "seeds", "expected an array of seeds or {\"from\": S, \"count\": N}, got " + std::string(seeds.type_name()));
  }

  const json& vars = jr::require(ctx, root, "", "variations", "a non-empty array of {\"name\": NAME, \"synth_args\": {...}}");
  if (!vars.is_array() || vars.empty()) {
    jr::fail(ctx, "variations",
             "expected a non-empty array of {\"name\": NAME, \"synth_args\": {...}}, got " + std::string(vars.is_array() ? "[]" : vars.type_name()));
  }
  if (static_cast<long long>(vars.size()) > cap) {
    jr::fail(ctx, "variations", "expected at most " + cap_text + " entries, got " + std::to_string(vars.size()));
  }
  std::map<std::string, std::string> variation_names;
  for (std::size_t i = 0; i < vars.size(); ++i) {
    const std::string p = jr::join("variations", i);
    jr::expect_object(ctx, vars[i], p, {"name", "synth_args"});
    DatasetVariation v;
    v.json_path = p;
    v.name = name_at(ctx, jr::require(ctx, vars[i], p, "name", std::string("a name of ") + kNameRule), jr::join(p, "name"));
    if (const json* a = jr::optional(vars[i], "synth_args")) v.args = read_synth_args(ctx, *a, jr::join(p, "synth_args"));
    const auto [it, fresh] = variation_names.emplace(v.name, p);
    if (!fresh) jr::fail(ctx, jr::join(p, "name"), "name '" + v.name + "' repeats " + it->second + "'s (expected unique variation names)");
    spec.variations.push_back(std::move(v));
  }

  if (const json* f = jr::optional(root, "frames")) {
    spec.frames = static_cast<int>(integer_in(ctx, *f, "frames", 1, limits::kMaxFrames,
                                              "an integer in [1, " + std::to_string(limits::kMaxFrames) + "]"));
  }
  if (const json* s = jr::optional(root, "shards")) {
    spec.shards = static_cast<int>(integer_in(ctx, *s, "shards", 1, std::min<long long>(cap, limits::kMaxFrames),
                                              "an integer in [1, " + std::to_string(std::min<long long>(cap, limits::kMaxFrames)) + "]"));
  }
  if (const json* t = jr::optional(root, "threads")) {
    spec.threads = static_cast<int>(integer_in(ctx, *t, "threads", 0, limits::kMaxThreads,
                                               "0 (one per core) .. " + std::to_string(limits::kMaxThreads)));
  }
  // Every factor is <= cap (1e5), so the product of four fits in a double
  // exactly enough to compare (and the last step in long long).
  const double jobs = static_cast<double>(spec.scenarios.size()) * static_cast<double>(spec.variations.size()) *
                      static_cast<double>(spec.seeds.size()) * spec.shards;
  if (jobs > static_cast<double>(cap)) {
    jr::fail(ctx, "", std::to_string(spec.scenarios.size()) + " scenarios x " + std::to_string(spec.variations.size()) + " variations x " +
                          std::to_string(spec.seeds.size()) + " seeds x " + std::to_string(spec.shards) + " shards = " +
                          whole_text(jobs) + " jobs: expected at most " + cap_text + " jobs in one plan (split the dataset into several specs)");
  }
  return spec;
}

std::string dataset_plan_text(const DatasetPlan& plan) {
  nlohmann::ordered_json j;
  j["format"] = kDatasetPlanFormat;
  j["name"] = plan.name;
  j["spec"] = plan.spec;
  j["lctrack"] = plan.lctrack;
  j["jobs"] = nlohmann::ordered_json::array();
  for (const DatasetJob& job : plan.jobs) {
    nlohmann::ordered_json o;
    o["id"] = job.id;
    o["sequence"] = job.sequence;
    o["shard"] = {{"index", job.shard_index}, {"count", job.shard_count}};
    o["argv"] = job.argv;
    j["jobs"].push_back(std::move(o));
  }
  return jr::dump_pretty(j);
}

DatasetPlan read_dataset_plan(const std::filesystem::path& path) {
  std::vector<std::string> warnings;
  const jr::Context ctx{path.string(), &warnings};
  const json root = jr::parse_file(path);
  jr::expect_object(ctx, root, "", {"format", "name", "spec", "lctrack", "jobs"});
  const std::string format = jr::string(ctx, jr::require(ctx, root, "", "format", std::string("\"") + kDatasetPlanFormat + "\""), "format");
  if (format != kDatasetPlanFormat) {
    jr::fail(ctx, "format", std::string("expected \"") + kDatasetPlanFormat + "\", got \"" + format + "\"");
  }
  DatasetPlan plan;
  plan.name = jr::string(ctx, jr::require(ctx, root, "", "name", "the spec's name"), "name");
  plan.spec = jr::string(ctx, jr::require(ctx, root, "", "spec", "the spec file"), "spec");
  plan.lctrack = jr::string(ctx, jr::require(ctx, root, "", "lctrack", "the lctrack binary"), "lctrack");
  const json& jobs = jr::require(ctx, root, "", "jobs", "an array of jobs");
  if (!jobs.is_array()) jr::fail(ctx, "jobs", "expected an array of jobs, got " + std::string(jobs.type_name()));
  if (static_cast<long long>(jobs.size()) > limits::kMaxDatasetJobs) {
    jr::fail(ctx, "jobs", "expected at most " + std::to_string(limits::kMaxDatasetJobs) + " jobs, got " + std::to_string(jobs.size()));
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const std::string p = jr::join("jobs", i);
    jr::expect_object(ctx, jobs[i], p, {"id", "sequence", "shard", "argv"});
    DatasetJob job;
    job.id = static_cast<int>(integer_in(ctx, jr::require(ctx, jobs[i], p, "id", "the job's index"), jr::join(p, "id"),
                                         static_cast<long long>(i), static_cast<long long>(i), "id " + std::to_string(i) + " (ids in order from 0)"));
    job.sequence = jr::string(ctx, jr::require(ctx, jobs[i], p, "sequence", "a folder relative to the plan's"), jr::join(p, "sequence"));
    const std::filesystem::path seq(job.sequence);
    bool inside = !job.sequence.empty() && seq.is_relative();
    for (const auto& part : seq) inside = inside && part != "..";
    if (!inside) jr::fail(ctx, jr::join(p, "sequence"), "expected a folder inside the plan's folder, got \"" + job.sequence + "\"");
    const std::string sp = jr::join(p, "shard");
    const json& shard = jr::require(ctx, jobs[i], p, "shard", "{\"index\": I, \"count\": N}");
    jr::expect_object(ctx, shard, sp, {"index", "count"});
    job.shard_count = static_cast<int>(integer_in(ctx, jr::require(ctx, shard, sp, "count", "N >= 1"), jr::join(sp, "count"), 1,
                                                  limits::kMaxFrames, "an integer in [1, " + std::to_string(limits::kMaxFrames) + "]"));
    job.shard_index = static_cast<int>(integer_in(ctx, jr::require(ctx, shard, sp, "index", "0 <= I < N"), jr::join(sp, "index"), 0,
                                                  job.shard_count - 1, "an integer in [0, " + std::to_string(job.shard_count - 1) + "]"));
    const std::string ap = jr::join(p, "argv");
    const json& argv = jr::require(ctx, jobs[i], p, "argv", "the command's arguments");
    if (!argv.is_array() || argv.empty()) jr::fail(ctx, ap, "expected a non-empty array of strings");
    for (std::size_t k = 0; k < argv.size(); ++k) job.argv.push_back(jr::string(ctx, argv[k], jr::join(ap, k)));
    plan.jobs.push_back(std::move(job));
  }
  return plan;
}

}  // namespace lct
