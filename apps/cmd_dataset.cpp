/// `lctrack dataset plan SPEC --out DIR` and `lctrack dataset status DIR`:
/// a dataset spec (scenarios x variations x seeds x shards) expanded into
/// independent `lctrack synth` jobs with the scripts that run them (GNU
/// parallel, a Slurm job array), and the state of every job from its shard's
/// manifest (docs/dataset.md).
#include <algorithm>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "scenarios/dataset_spec.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/scenario.hpp"
#include "scenarios/sequence_manifest.hpp"
#include "synth/synthesizer.hpp"

namespace lct::app {
namespace {

namespace fs = std::filesystem;

/// `dataset status`: some job is not complete (documented in docs/dataset.md
/// and the README's exit codes).
constexpr int kExitIncomplete = 4;

constexpr const char* kPlanFile = "plan.json";
constexpr const char* kJobsFile = "jobs.tsv";
constexpr const char* kRunJob = "run_job.sh";
constexpr const char* kRunParallel = "run_parallel.sh";
constexpr const char* kRunSlurm = "run_slurm.sbatch";
constexpr const char* kSeqsDir = "seqs";
constexpr const char* kLogsDir = "logs";

/// One argument as bash reads it back: as is when it holds only safe
/// characters, else in single quotes (a ' written as '\'').
std::string shell_quote(const std::string& s) {
  const bool plain = !s.empty() && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || std::string("_@%+=:,./-").find(c) != std::string::npos;
  });
  if (plain) return s;
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string shell_line(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    line += shell_quote(a);
  }
  return line;
}

/// A path that goes into jobs.tsv and the scripts: one line, one field.
void check_printable_path(const fs::path& p, const std::string& what) {
  const std::string s = p.string();
  if (s.find_first_of("\t\n\r") != std::string::npos) {
    throw InputError(what + ": " + s + ": holds a tab or a line break (expected a path that fits one field of jobs.tsv)");
  }
}

fs::path self_executable() {
  std::error_code ec;
  fs::path p = fs::canonical("/proc/self/exe", ec);
  if (ec) throw std::runtime_error("cannot find the lctrack binary (/proc/self/exe): " + ec.message() + "; give it with --lctrack");
  return p;
}

// ------------------------------------------------------------------ plan

struct PlanArgs {
  std::string spec, out, lctrack;
  bool force = false;
};

/// Expands the spec: every scenario loaded with its preset and every
/// variation's flags applied, as synth would, so that a job cannot fail on
/// its input. Throws InputError naming the spec and the JSON path.
DatasetPlan expand(const DatasetSpec& spec, const fs::path& dir, const fs::path& lctrack) {
  DatasetPlan plan;
  plan.name = spec.name;
  plan.spec = fs::absolute(spec.file).lexically_normal().string();
  plan.lctrack = lctrack.string();
  std::map<std::string, std::string> sequences;  // name -> what made it
  std::set<std::string> warned;
  for (const DatasetScenario& s : spec.scenarios) {
    Scenario base;
    try {
      base = load_scenario(s.file, s.preset);
    } catch (const InputError& e) {
      throw InputError(spec.file + ": " + s.json_path + ": " + e.what());
    }
    const fs::path scenario_file = fs::absolute(s.file).lexically_normal();
    check_printable_path(scenario_file, spec.file + ": " + s.json_path + ".scenario");
    const int frames = s.frames ? *s.frames : spec.frames ? *spec.frames : base.motion.frames;
    if (spec.shards > frames) {
      throw InputError(spec.file + ": shards: " + std::to_string(spec.shards) + " shards of the " + std::to_string(frames) + " frames of " +
                       s.json_path + ": expected at most one shard per frame");
    }
    for (const DatasetVariation& v : spec.variations) {
      // The flags checked by synth's own code, on a copy.
      Scenario check = base;
      synth::SynthOverrides o;
      o.frames = frames;
      if (v.args.background) o.background = background_from_name(*v.args.background);
      o.distractors = v.args.distractors;
      o.occluder = v.args.occluder;
      o.noise_sigma = v.args.noise;
      o.blur_sigma_px = v.args.blur;
      o.distortion = v.args.distortion;
      o.width = v.args.width;
      o.height = v.args.height;
      if (v.args.depth) o.depth = true;
      try {
        synth::apply_overrides(check, o);
      } catch (const InputError& e) {
        throw InputError(spec.file + ": " + v.json_path + ".synth_args (with " + s.json_path + "): " + e.what());
      }
      for (const std::string& w : check.warnings) {
        const std::string text = s.json_path + " x " + v.json_path + ": " + w;
        if (warned.insert(text).second) std::cerr << "lctrack dataset plan: warning: " << text << "\n";
      }
      for (const std::int64_t seed : spec.seeds) {
        const std::string name = s.name + "-" + v.name + "-s" + std::to_string(seed);
        const std::string origin = s.json_path + " x " + v.json_path + " x seed " + std::to_string(seed);
        const auto [it, fresh] = sequences.emplace(name, origin);
        if (!fresh) {
          throw InputError(spec.file + ": " + origin + ": sequence name '" + name + "' repeats that of " + it->second +
                           " (expected distinct <scenario>-<variation>-s<seed> names: rename one)");
        }
        const std::string rel = std::string(kSeqsDir) + "/" + name;
        for (int shard = 0; shard < spec.shards; ++shard) {
          DatasetJob job;
          job.id = static_cast<int>(plan.jobs.size());
          job.sequence = rel;
          job.shard_index = shard;
          job.shard_count = spec.shards;
          job.argv = {lctrack.string(), "synth", "--scenario", scenario_file.string()};
          if (!s.preset.empty()) job.argv.insert(job.argv.end(), {"--preset", s.preset});
          job.argv.insert(job.argv.end(), {"--out", (dir / rel).string(), "--frames", std::to_string(frames), "--seed", std::to_string(seed)});
          for (const std::string& f : v.args.flags()) job.argv.push_back(f);
          if (spec.threads > 0) job.argv.insert(job.argv.end(), {"--threads", std::to_string(spec.threads)});
          if (spec.shards > 1) job.argv.insert(job.argv.end(), {"--shard", std::to_string(shard) + "/" + std::to_string(spec.shards)});
          plan.jobs.push_back(std::move(job));
        }
      }
    }
  }
  return plan;
}

std::string jobs_tsv(const DatasetPlan& plan, const fs::path& dir) {
  std::string t = "id\tsequence\tshard\tcommand\n";
  for (const DatasetJob& j : plan.jobs) {
    t += std::to_string(j.id) + "\t" + (dir / j.sequence).string() + "\t" + std::to_string(j.shard_index) + "/" + std::to_string(j.shard_count) +
         "\t" + shell_line(j.argv) + "\n";
  }
  return t;
}

std::string run_job_script(const DatasetPlan& plan, const fs::path& dir) {
  const std::string n = std::to_string(plan.jobs.size());
  std::ostringstream s;
  s << "#!/usr/bin/env bash\n"
       "# run_job.sh ID: runs job ID (0.."
    << plan.jobs.size() - 1 << ") of the dataset plan '" << plan.name
    << "' (jobs.tsv), safe to run again:\n"
       "# by the state `lctrack dataset status DIR --job ID` reads from the job's manifest, a complete\n"
       "# job is skipped, one in progress (killed) is continued with synth --resume, one not started is\n"
       "# run as planned, a damaged one (a listed file missing or of another size, an unreadable\n"
       "# manifest) is started over with synth --force. Exit 2 for an id out of range.\n"
       "# Written by `lctrack dataset plan` (docs/dataset.md).\n"
       "set -euo pipefail\n"
       "DIR="
    << shell_quote(dir.string()) << "\nLCTRACK=" << shell_quote(plan.lctrack) << "\nJOBS=" << n
    << "\n"
       "id=${1:-}\n"
       "if [[ ! $id =~ ^[0-9]{1,9}$ ]] || (( 10#$id >= JOBS )); then\n"
       "  echo \"run_job.sh: job id '$id': expected 0..$((JOBS - 1)) ($DIR/jobs.tsv has $JOBS jobs)\" >&2\n"
       "  exit 2\n"
       "fi\n"
       "id=$((10#$id))\n"
       "cmd=$(awk -F'\\t' -v id=\"$id\" 'NR > 1 && $1 == id { print $4; exit }' \"$DIR/jobs.tsv\")\n"
       "if [[ -z $cmd ]]; then echo \"run_job.sh: $DIR/jobs.tsv: no line for job $id\" >&2; exit 1; fi\n"
       "rc=0\n"
       "state=$(\"$LCTRACK\" dataset status \"$DIR\" --job \"$id\") || rc=$?\n"
       "if [[ $rc -ne 0 && $rc -ne "
    << kExitIncomplete
    << " ]]; then echo \"run_job.sh: job $id: lctrack dataset status failed (exit $rc)\" >&2; exit \"$rc\"; fi\n"
       "case $state in\n"
       "  complete) echo \"job $id: complete, nothing to do\"; exit 0 ;;\n"
       "  in_progress) extra=' --resume' ;;\n"
       "  not_started) extra='' ;;\n"
       "  damaged) extra=' --force' ;;\n"
       "  *) echo \"run_job.sh: job $id: unexpected state '$state'\" >&2; exit 1 ;;\n"
       "esac\n"
       "echo \"job $id: $state: $cmd$extra\"\n"
       "eval \"$cmd$extra\"\n";
  return s.str();
}

std::string run_parallel_script(const DatasetPlan& plan, const fs::path& dir) {
  std::ostringstream s;
  s << "#!/usr/bin/env bash\n"
       "# run_parallel.sh [GNU PARALLEL OPTIONS...]: runs every job of the dataset plan '"
    << plan.name
    << "' that is\n"
       "# not complete (lctrack dataset status --todo) with GNU parallel, one job per local core by\n"
       "# default; each job is run_job.sh ID, so running this again redoes only unfinished jobs.\n"
       "# Options go to parallel as they are, e.g.\n"
       "#   run_parallel.sh -j 4                          four jobs at a time\n"
       "#   run_parallel.sh --sshlogin :,host1,host2      this machine and two others over ssh (each\n"
       "#                                                 must see this folder and lctrack at the same paths)\n"
       "# Exit: 0 when every job is complete afterwards, "
    << kExitIncomplete
    << " when some is not (their ids are printed),\n"
       "# 1 when parallel or lctrack cannot run. Written by `lctrack dataset plan` (docs/dataset.md).\n"
       "set -uo pipefail\n"
       "DIR="
    << shell_quote(dir.string()) << "\nLCTRACK=" << shell_quote(plan.lctrack)
    << "\n"
       "if ! command -v parallel >/dev/null 2>&1; then\n"
       "  echo \"run_parallel.sh: GNU parallel not found (Debian: apt-get install parallel)\" >&2\n"
       "  exit 1\n"
       "fi\n"
       "todo=$(\"$LCTRACK\" dataset status \"$DIR\" --todo)\n"
       "rc=$?\n"
       "if [[ $rc -eq 0 ]]; then exit 0; fi\n"
       "if [[ $rc -ne "
    << kExitIncomplete
    << " ]]; then echo \"run_parallel.sh: lctrack dataset status failed (exit $rc)\" >&2; exit 1; fi\n"
       "printf '%s\\n' \"$todo\" | parallel --will-cite -q --tag --line-buffer --joblog \"$DIR/logs/parallel.joblog\" \"$@\" \\\n"
       "  bash \"$DIR/run_job.sh\" {}\n"
       "left=$(\"$LCTRACK\" dataset status \"$DIR\" --todo)\n"
       "rc=$?\n"
       "if [[ $rc -eq "
    << kExitIncomplete
    << " ]]; then echo \"run_parallel.sh: not complete:\" $left >&2; fi\n"
       "exit $rc\n";
  return s.str();
}

std::string run_slurm_script(const DatasetPlan& plan, const fs::path& dir, int threads) {
  std::ostringstream s;
  s << "#!/usr/bin/env bash\n"
       "#SBATCH --job-name=lctrack-"
    << plan.name << "\n#SBATCH --array=0-" << plan.jobs.size() - 1 << "\n#SBATCH --output=" << (dir / kLogsDir).string() << "/slurm-%A_%a.out\n";
  if (threads > 0) s << "#SBATCH --cpus-per-task=" << threads + 1 << "\n";
  s << "# A Slurm job array of the dataset plan '" << plan.name << "': task T runs job T + LCTRACK_JOB_OFFSET\n"
    << "# (default 0) of jobs.tsv with run_job.sh, so a task run again redoes only an unfinished job.\n"
       "#   sbatch "
    << (dir / kRunSlurm).string()
    << "                                         every job\n"
       "#   sbatch --array=$(lctrack dataset status DIR --todo | paste -sd,) "
    << (dir / kRunSlurm).string()
    << "   the unfinished ones\n"
       "# A plan of more jobs than the cluster's MaxArraySize (Slurm's default: 1001) is submitted in\n"
       "# parts: sbatch --array=0-999 --export=ALL,LCTRACK_JOB_OFFSET=1000 ... for jobs 1000..1999.\n"
       "# Written by `lctrack dataset plan` (docs/dataset.md).\n"
       "set -euo pipefail\n"
       "DIR="
    << shell_quote(dir.string())
    << "\n"
       "task=${SLURM_ARRAY_TASK_ID:-}\n"
       "offset=${LCTRACK_JOB_OFFSET:-0}\n"
       "if [[ -z $task ]]; then\n"
       "  echo \"run_slurm.sbatch: SLURM_ARRAY_TASK_ID is not set (expected a task of a Slurm job array: sbatch $DIR/run_slurm.sbatch)\" >&2\n"
       "  exit 2\n"
       "fi\n"
       "if [[ ! $task =~ ^[0-9]{1,9}$ || ! $offset =~ ^[0-9]{1,9}$ ]]; then\n"
       "  echo \"run_slurm.sbatch: SLURM_ARRAY_TASK_ID '$task' + LCTRACK_JOB_OFFSET '$offset': expected non-negative integers\" >&2\n"
       "  exit 2\n"
       "fi\n"
       "exec bash \"$DIR/run_job.sh\" \"$((10#$task + 10#$offset))\"\n";
  return s.str();
}

void write_script(const fs::path& path, const std::string& text) {
  write_text_atomic(path, text);
  fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add);
}

/// The files a plan writes (a directory holding only these is an unfinished plan).
bool is_plan_file(const std::string& name) {
  for (const char* f : {kPlanFile, kJobsFile, kRunJob, kRunParallel, kRunSlurm, kLogsDir}) {
    if (name == f) return true;
  }
  // A temporary of one of them (a plan write that was killed).
  const std::optional<TemporaryName> tmp = parse_temporary_name(name);
  return tmp && is_plan_file(tmp->final_name);
}

int run_plan(const PlanArgs& a) {
  const DatasetSpec spec = read_dataset_spec(a.spec);
  for (const std::string& w : spec.warnings) std::cerr << "lctrack dataset plan: warning: " << w << "\n";
  check_output_directory(a.out, "--out");
  const fs::path dir = fs::absolute(a.out).lexically_normal();
  check_printable_path(dir, "--out");
  if (dir.string().find_first_of(" \t\n\r") != std::string::npos) {
    // Slurm reads #SBATCH --output=DIR/logs/... up to the first space.
    throw InputError("--out: " + dir.string() + ": holds a space (expected a plan folder without spaces: it goes into run_slurm.sbatch's #SBATCH lines)");
  }
  fs::path lctrack;
  if (!a.lctrack.empty()) {
    lctrack = fs::absolute(a.lctrack).lexically_normal();
    if (!fs::is_regular_file(lctrack)) throw InputError("--lctrack: " + lctrack.string() + ": no such file (expected the lctrack binary the jobs run)");
  } else {
    lctrack = self_executable();
  }
  check_printable_path(lctrack, "--lctrack");
  const DatasetPlan plan = expand(spec, dir, lctrack);
  const std::string text = dataset_plan_text(plan);

  // Only now is anything written: a used directory is this very plan (left
  // as it is, its scripts written again), or refused without --force.
  bool same = false;
  if (fs::is_directory(dir) && fs::directory_iterator(dir) != fs::directory_iterator()) {
    const fs::path old_plan = dir / kPlanFile;
    if (fs::exists(old_plan)) {
      same = read_text_file(old_plan) == text;
      if (!same && !a.force) {
        std::string old_spec = "?";
        try {
          old_spec = read_dataset_plan(old_plan).spec;
        } catch (const InputError&) {
        }
        throw InputError("--out: " + dir.string() + " holds another plan (" + old_plan.string() + ", of " + old_spec +
                         ", differs from this one): expected a new or empty directory, the same spec again, or --force to replace it "
                         "(and remove its " + kSeqsDir + "/)");
      }
    } else if (!a.force) {
      for (const auto& e : fs::directory_iterator(dir)) {
        if (!is_plan_file(e.path().filename().string())) {
          throw InputError("--out: " + dir.string() + " is not empty and holds no " + kPlanFile + " (found " + e.path().filename().string() +
                           "): expected a new or empty directory, or --force");
        }
      }
    }
    if (!same && a.force) {
      // The old plan.json goes first: until the new one is written last,
      // DIR is no plan (status refuses it) rather than a mix of two.
      fs::remove(old_plan);
      fs::remove_all(dir / kSeqsDir);
    }
  }
  fs::create_directories(dir / kLogsDir);
  write_text_atomic(dir / kJobsFile, jobs_tsv(plan, dir));
  write_script(dir / kRunJob, run_job_script(plan, dir));
  write_script(dir / kRunParallel, run_parallel_script(plan, dir));
  write_script(dir / kRunSlurm, run_slurm_script(plan, dir, spec.threads));
  write_text_atomic(dir / kPlanFile, text);  // last: the plan exists once it does
  std::set<std::string> seqs;
  for (const DatasetJob& j : plan.jobs) seqs.insert(j.sequence);
  std::cout << "dataset plan: " << plan.jobs.size() << " jobs (" << seqs.size() << " sequences x " << spec.shards << " shards) in "
            << dir.string() << (same ? " (the same plan as before: unchanged)" : "") << "; run " << (dir / kRunParallel).string()
            << " or sbatch " << (dir / kRunSlurm).string() << "\n";
  return kExitOk;
}

// ---------------------------------------------------------------- status

enum class JobState { kComplete, kInProgress, kNotStarted, kDamaged };

const char* state_name(JobState s) {
  switch (s) {
    case JobState::kComplete: return "complete";
    case JobState::kInProgress: return "in_progress";
    case JobState::kNotStarted: return "not_started";
    case JobState::kDamaged: return "damaged";
  }
  return "?";
}

struct JobStatus {
  JobState state = JobState::kNotStarted;
  std::string detail;  ///< why damaged, or the manifest's frames in progress
};

/// The state of one job from its shard's manifest (read_manifest), and for
/// a complete one the size of every file it lists (stat calls only).
JobStatus job_status(const fs::path& dir, const DatasetJob& job) {
  const fs::path seq = dir / job.sequence;
  const fs::path m = manifest_path(seq, job.shard_index, job.shard_count);
  JobStatus st;
  std::error_code ec;
  if (!fs::exists(m, ec)) {
    if (job.shard_count == 1 && fs::is_directory(seq) && fs::directory_iterator(seq) != fs::directory_iterator()) {
      st.state = JobState::kDamaged;
      st.detail = seq.string() + ": files but no " + m.filename().string();
    }
    return st;
  }
  SequenceManifest man;
  try {
    man = read_manifest(m);
  } catch (const InputError& e) {
    st.state = JobState::kDamaged;
    st.detail = e.what();
    return st;
  }
  if (man.status == ManifestStatus::kInProgress) {
    if (!fs::exists(seq / "scenario.json")) {
      st.state = JobState::kDamaged;
      st.detail = m.string() + ": in progress, killed before scenario.json was written (synth --resume cannot continue it)";
    } else {
      st.state = JobState::kInProgress;
    }
    return st;
  }
  for (const ManifestFile& f : man.files) {
    const fs::path p = seq / f.path;
    const std::uintmax_t bytes = fs::file_size(p, ec);
    if (ec) {
      st.state = JobState::kDamaged;
      st.detail = p.string() + ": " + (ec == std::errc::no_such_file_or_directory ? std::string("missing") : ec.message()) + " (" +
                  m.filename().string() + " lists it)";
      return st;
    }
    if (bytes != f.bytes) {
      st.state = JobState::kDamaged;
      st.detail = p.string() + ": " + std::to_string(bytes) + " bytes, " + m.filename().string() + " says " + std::to_string(f.bytes);
      return st;
    }
  }
  st.state = JobState::kComplete;
  return st;
}

struct StatusArgs {
  std::string dir;
  bool todo = false, failed = false;
  int job = -1;
};

int run_status(const StatusArgs& a, CLI::App& sub) {
  const fs::path dir(a.dir);
  if (!fs::is_directory(dir)) throw InputError(dir.string() + ": no such directory (expected the --out of lctrack dataset plan)");
  const fs::path plan_file = dir / kPlanFile;
  if (!fs::exists(plan_file)) throw InputError(dir.string() + ": no " + kPlanFile + " (expected a directory written by lctrack dataset plan)");
  const DatasetPlan plan = read_dataset_plan(plan_file);
  if (sub.count("--job")) {
    if (a.job < 0 || a.job >= static_cast<int>(plan.jobs.size())) {
      throw InputError("--job: " + std::to_string(a.job) + ": expected a job id 0.." + std::to_string(static_cast<long long>(plan.jobs.size()) - 1) +
                       " (" + plan_file.string() + " has " + std::to_string(plan.jobs.size()) + " jobs)");
    }
    const JobStatus st = job_status(dir, plan.jobs[static_cast<std::size_t>(a.job)]);
    std::cout << state_name(st.state) << "\n";
    if (!st.detail.empty()) std::cerr << "lctrack dataset status: job " << a.job << ": " << st.detail << "\n";
    return st.state == JobState::kComplete ? kExitOk : kExitIncomplete;
  }
  std::vector<JobStatus> states;
  states.reserve(plan.jobs.size());
  for (const DatasetJob& j : plan.jobs) states.push_back(job_status(dir, j));
  // A sequence whose shards are all complete must also be one that track
  // and eval accept (check_sequence_complete: the shards agree, every frame
  // listed); otherwise its jobs are damaged.
  std::map<std::string, std::vector<std::size_t>> by_sequence;
  for (std::size_t i = 0; i < plan.jobs.size(); ++i) by_sequence[plan.jobs[i].sequence].push_back(i);
  for (const auto& [seq, ids] : by_sequence) {
    if (!std::all_of(ids.begin(), ids.end(), [&](std::size_t i) { return states[i].state == JobState::kComplete; })) continue;
    try {
      check_sequence_complete(dir / seq);
    } catch (const InputError& e) {
      for (const std::size_t i : ids) {
        states[i].state = JobState::kDamaged;
        states[i].detail = e.what();
      }
    }
  }
  int counts[4] = {0, 0, 0, 0};
  for (const JobStatus& s : states) ++counts[static_cast<int>(s.state)];
  std::ostringstream summary;
  summary << counts[0] << " of " << states.size() << " jobs complete, " << counts[1] << " in progress, " << counts[2] << " not started, "
          << counts[3] << " damaged";
  if (a.todo || a.failed) {
    for (std::size_t i = 0; i < states.size(); ++i) {
      const JobState s = states[i].state;
      const bool list = a.todo ? s != JobState::kComplete : (s == JobState::kInProgress || s == JobState::kDamaged);
      if (list) std::cout << i << "\n";
    }
    std::cerr << summary.str() << "\n";
  } else {
    std::cout << "id\tstate\tshard\tsequence\n";
    for (std::size_t i = 0; i < states.size(); ++i) {
      const DatasetJob& j = plan.jobs[i];
      std::cout << i << "\t" << state_name(states[i].state) << "\t" << j.shard_index << "/" << j.shard_count << "\t" << j.sequence;
      if (!states[i].detail.empty()) std::cout << "\t(" << states[i].detail << ")";
      std::cout << "\n";
    }
    std::cout << summary.str() << "\n";
  }
  return counts[0] == static_cast<int>(states.size()) ? kExitOk : kExitIncomplete;
}

std::function<int()> setup(CLI::App& app) {
  CLI::App* ds = app.add_subcommand("dataset", "Plan a synthetic dataset as independent synth jobs, and follow their state (docs/dataset.md)");
  ds->require_subcommand(1);
  auto plan_args = std::make_shared<PlanArgs>();
  CLI::App* plan = ds->add_subcommand(
      "plan",
      "Expand a dataset spec (lctrack-dataset-spec/1) into DIR/jobs.tsv, DIR/plan.json and the scripts run_job.sh, run_parallel.sh "
      "(GNU parallel) and run_slurm.sbatch (a Slurm job array)");
  plan->add_option("spec", plan_args->spec, "Dataset spec file (JSON)")->required();
  plan->add_option("--out", plan_args->out, "Plan directory (sequences go to DIR/seqs/)")->required();
  plan->add_option("--lctrack", plan_args->lctrack, "The lctrack binary the jobs run (default: this one)");
  plan->add_flag("--force", plan_args->force, "Replace another plan in DIR (removes DIR/seqs/)");
  auto status_args = std::make_shared<StatusArgs>();
  CLI::App* status = ds->add_subcommand(
      "status",
      "State of every job of a plan (complete, in_progress, not_started, damaged) from its manifest; exit 0 when all are complete, 4 "
      "otherwise, 2 for bad input");
  status->add_option("dir", status_args->dir, "Plan directory (the --out of dataset plan)")->required();
  CLI::Option* todo = status->add_flag("--todo", status_args->todo, "Print only the ids of the jobs not complete, one a line");
  CLI::Option* failed = status->add_flag("--failed", status_args->failed, "Print only the ids of the jobs in progress (killed) or damaged");
  CLI::Option* job = status->add_option("--job", status_args->job, "Print the state of one job (run_job.sh uses it)");
  todo->excludes(failed);
  job->excludes(todo);
  job->excludes(failed);
  return [plan, status, plan_args, status_args]() {
    if (plan->parsed()) return run_plan(*plan_args);
    if (status->parsed()) return run_status(*status_args, *status);
    return kExitBadInput;
  };
}

}  // namespace

LCTRACK_REGISTER_COMMAND("dataset", setup);

}  // namespace lct::app
