// debias submit / status with Slurm: sbatch scripts for the units a job still needs, their
// submission with dependencies, and the scheduler's view of what was submitted.
#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "debias/base/error.hpp"
#include "debias/base/text_file.hpp"
#include "debias/pipeline/cluster.hpp"
#include "debias/pipeline/stages.hpp"
#include "stage_calibrate.hpp"
#include "stage_common.hpp"
#include "store_layout.hpp"
#include "unit_status.hpp"

namespace debias::pipeline {
namespace {

using nlohmann::json;

fs::path slurm_dir(const Job& job) { return job.output / "slurm"; }
fs::path submitted_path(const Job& job) { return slurm_dir(job) / "submitted.json"; }

/// Single-quoted for bash.
std::string quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

struct CommandResult {
  int status = -1;
  std::string output;  ///< stdout and stderr
};

/// Runs argv (no shell) and collects its output.
CommandResult run_command(const std::vector<std::string>& argv) {
  int pipe_fd[2];
  if (::pipe2(pipe_fd, O_CLOEXEC) != 0) throw std::runtime_error(std::string("pipe: ") + std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error(std::string("fork: ") + std::strerror(errno));
  if (pid == 0) {
    ::dup2(pipe_fd[1], STDOUT_FILENO);
    ::dup2(pipe_fd[1], STDERR_FILENO);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    const std::string msg = "cannot run " + argv[0] + ": " + std::strerror(errno) + "\n";
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, msg.data(), msg.size());
    ::_exit(127);
  }
  ::close(pipe_fd[1]);
  CommandResult r;
  char buf[4096];
  for (ssize_t n; (n = ::read(pipe_fd[0], buf, sizeof buf)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    r.output.append(buf, static_cast<std::size_t>(n));
  }
  ::close(pipe_fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

std::string trimmed(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
  return s;
}

fs::path own_executable() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw InputError("cannot find the debias executable (/proc/self/exe): " + ec.message());
  return exe;
}

/// One array (or single job) of units.
struct Batch {
  std::string name;                ///< sequences, folds, finish
  std::vector<std::size_t> tasks;  ///< array indices into `table` to run (empty for a single job)
  std::vector<std::string> table;  ///< index -> sequence
  const UnitResources* resources = nullptr;
  std::string body;  ///< the commands, after the #SBATCH header
};

std::string sbatch_header(const Job& job, const SubmitOptions& o, const Batch& b) {
  std::ostringstream h;
  const UnitResources& r = *b.resources;
  h << "#!/bin/bash\n"
    << "# Written by `debias submit` for job " << job.source.string() << "; rewritten by every submit.\n"
    << "#SBATCH --job-name=debias-" << job.name << "-" << b.name << "\n"
    << "#SBATCH --cpus-per-task=" << r.cpus << "\n"
    << "#SBATCH --mem=" << r.memory_mb << "M\n"
    << "#SBATCH --time=" << (o.time.empty() ? std::to_string(r.time_minutes) : o.time) << "\n"
    << "#SBATCH --chdir=" << fs::current_path().string() << "\n"
    << "#SBATCH --requeue\n"
    << "#SBATCH --open-mode=append\n";
  if (!o.partition.empty()) h << "#SBATCH --partition=" << o.partition << "\n";
  if (!o.account.empty()) h << "#SBATCH --account=" << o.account << "\n";
  const fs::path logs = fs::absolute(slurm_dir(job) / "logs");
  if (b.tasks.empty()) {
    h << "#SBATCH --output=" << (logs / (b.name + "-%j.log")).string() << "\n";
  } else {
    std::string list;
    for (std::size_t t : b.tasks) {
      if (!list.empty()) list += ',';
      list += std::to_string(t);
    }
    h << "#SBATCH --array=" << list << "\n"
      << "#SBATCH --output=" << (logs / (b.name + "-%A_%a.log")).string() << "\n";
  }
  h << "set -euo pipefail\n";
  return h.str();
}

std::string debias_command(const Job& job, const SubmitOptions& o, const std::string& stage_args) {
  std::string cmd =
      quote(own_executable().string()) + " " + stage_args + " " + quote(fs::absolute(job.source).string());
  for (const auto& s : o.overrides) cmd += " --set " + quote(s);
  return cmd + " --threads \"$SLURM_CPUS_PER_TASK\"";
}

std::string table_lines(const std::string& var, const std::vector<std::string>& names) {
  std::string t = var + "=(";
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) t += ' ';
    t += quote(names[i]);
  }
  return t + ")\n";
}

/// The submitted job ids of every unit, latest submission last.
json read_submitted(const Job& job) {
  const fs::path p = submitted_path(job);
  if (!fs::exists(p)) return json::array();
  std::ifstream in(p);
  try {
    json j = json::parse(in);
    if (j.is_array()) return j;
  } catch (const json::exception& e) {
    throw InputError(p.string() + ": not the JSON debias submit writes (" + e.what() + "); delete it to start over");
  }
  throw InputError(p.string() + ": not the JSON debias submit writes; delete it to start over");
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

/// The latest job id of every unit recorded in submitted.json.
std::map<std::string, std::string> latest_jobs(const Job& job) {
  std::map<std::string, std::string> job_of;
  for (const auto& rec : read_submitted(job))
    for (const auto& [unit, id] : rec.at("units").items()) job_of[unit] = id.get<std::string>();
  return job_of;
}

/// job id -> "STATE" or "STATE (reason)" (squeue, else sacct) for the jobs the scheduler knows.
std::map<std::string, std::string> scheduler_states(const std::map<std::string, std::string>& job_of) {
  std::map<std::string, std::string> state_of;
  if (job_of.empty()) return state_of;
  std::string ids;
  for (const auto& [unit, id] : job_of) ids += (ids.empty() ? "" : ",") + id;
  // -t all: finished jobs too, while the controller remembers them (MinJobAge); -r: one line per array task.
  const CommandResult r = run_command({"squeue", "-h", "-r", "-t", "all", "-o", "%i|%T|%r", "-j", ids});
  // When the controller knows none of the ids, squeue fails with "Invalid job id specified".
  if (r.status != 0 && r.output.find("Invalid job id") == std::string::npos)
    throw InputError("squeue failed (exit " + std::to_string(r.status) + "): " + trimmed(r.output));
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);) {
    const auto a = line.find('|'), b = line.rfind('|');
    if (a == std::string::npos || a == b) continue;
    const std::string reason = line.substr(b + 1);
    state_of[line.substr(0, a)] = line.substr(a + 1, b - a - 1) + (reason == "None" ? "" : " (" + reason + ")");
  }
  // Jobs the controller has forgotten (MinJobAge, 300 s by default) are in the accounting, where
  // there is one; without (accounting_storage/none) sacct fails and they stay unknown.
  std::string forgotten;
  for (const auto& [unit, id] : job_of)
    if (!state_of.count(id)) forgotten += (forgotten.empty() ? "" : ",") + id;
  if (forgotten.empty()) return state_of;
  const CommandResult acct = run_command({"sacct", "-n", "-P", "-X", "-o", "JobID,State", "-j", forgotten});
  if (acct.status != 0) return state_of;
  std::istringstream rows(acct.output);
  for (std::string row; std::getline(rows, row);) {
    const auto bar = row.find('|');
    if (bar != std::string::npos) state_of.emplace(row.substr(0, bar), trimmed(row.substr(bar + 1)));
  }
  return state_of;
}

bool still_queued(const std::string& state) {
  for (const char* s : {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED", "REQUEUED", "RESIZING"})
    if (state.rfind(s, 0) == 0) return true;
  return false;
}

// One array task per sequence whose extract, odometry and errors are not all complete.
Batch sequence_batch(const Job& job, const SubmitOptions& o, const UnitStates& units) {
  Batch seqs{"sequences", {}, units.sequences, &job.cluster.sequence, {}};
  for (std::size_t i = 0; i < units.sequences.size(); ++i)
    if (!units.sequence_complete[i]) seqs.tasks.push_back(i);
  seqs.body = "# Array index -> sequence: the job's sequences in order.\n" + table_lines("sequences", units.sequences) +
              "exec " + debias_command(job, o, "run") +
              " --stages extract,odometry,errors,calibrate --sequence \"${sequences[$SLURM_ARRAY_TASK_ID]}\"\n";
  return seqs;
}

// One array task per cv fold not complete.
Batch fold_batch(const Job& job, const SubmitOptions& o, const UnitStates& units) {
  Batch folds{"folds", {}, units.folds, &job.cluster.fold, {}};
  for (std::size_t i = 0; i < units.folds.size(); ++i)
    if (!units.fold_complete[i]) folds.tasks.push_back(i);
  folds.body = "# Array index -> held-out sequence: the job's sequences with ground truth in order.\n" +
               table_lines("folds", units.folds) + debias_command(job, o, "cv") +
               " --fold \"${folds[$SLURM_ARRAY_TASK_ID]}\" || exit $?\n";
  // The calibrate stage's fold: the held-out drive's odometry with the other drives' calibration
  // and the nested runs (the sequence units wrote every drive's equations).
  folds.body += "exec " + debias_command(job, o, "calibrate") + " --fold \"${folds[$SLURM_ARRAY_TASK_ID]}\"\n";
  return folds;
}

// One job: the cv merge, then the rest of the run (which skips what the units completed).
Batch finish_batch(const Job& job, const SubmitOptions& o, bool cv) {
  Batch finish{"finish", {}, {}, &job.cluster.finish, {}};
  if (cv) finish.body += debias_command(job, o, "cv") + " --merge\n";
  finish.body += debias_command(job, o, "run") + "\n";
  if (job.cluster.map) finish.body += debias_command(job, o, "map") + "\n";
  return finish;
}

// Units of an earlier submit still queued or running would be submitted twice.
void refuse_if_still_queued(const Job& job) {
  const auto job_of = latest_jobs(job);
  const auto state_of = scheduler_states(job_of);
  std::string queued;
  for (const auto& [unit, id] : job_of)
    if (const auto it = state_of.find(id); it != state_of.end() && still_queued(it->second))
      queued += (queued.empty() ? "" : ", ") + unit + " (job " + id + " " + it->second + ")";
  if (!queued.empty())
    throw InputError("submit " + job.source.string() + ": units of an earlier submit are still queued or running: " +
                     queued + "; wait for them (debias status --engine slurm) or scancel them, then submit again");
}

/// sbatch of `script`, after every job in `waits`.
std::vector<std::string> sbatch_argv(const fs::path& script, const std::vector<std::string>& waits) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  if (!waits.empty()) {
    std::string dep = "afterok";
    for (const auto& w : waits) dep += ":" + w;
    argv.push_back("--dependency=" + dep);
    argv.push_back("--kill-on-invalid-dep=yes");
  }
  argv.push_back(script.string());
  return argv;
}

/// Writes `script` to `path`, runs `argv` and returns the job id sbatch printed.
std::string submit_script(const fs::path& path, const std::string& script, const std::vector<std::string>& argv) {
  base::write_file_atomically(path, script);
  const CommandResult r = run_command(argv);
  const std::string id = trimmed(r.output).substr(0, trimmed(r.output).find(';'));
  if (r.status != 0 || id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    throw InputError("sbatch " + path.string() + " failed (exit " + std::to_string(r.status) +
                     "): " + trimmed(r.output));
  return id;
}

/// The units of `b` -> their job id ("<id>_<task>" for an array task), in a record of submitted.json.
void record_units(json& record, const Batch& b, const std::string& id) {
  if (b.tasks.empty()) {
    record["units"][b.name] = id;
    return;
  }
  for (std::size_t t : b.tasks)
    record["units"][(b.name == "sequences" ? "sequence " : "fold ") + b.table[t]] = id + "_" + std::to_string(t);
}

}  // namespace

void submit_slurm(const Job& job, const SubmitOptions& o, std::ostream& out) {
  StageContext ctx{job, open_sequences(job), {}};
  const UnitStates units = unit_states(ctx);
  const bool cv = runs_cv(ctx);
  const Batch seqs = sequence_batch(job, o, units);
  const Batch folds = fold_batch(job, o, units);
  const Batch finish = finish_batch(job, o, cv);

  std::vector<const Batch*> todo;
  if (!seqs.tasks.empty()) todo.push_back(&seqs);
  if (cv && !folds.tasks.empty()) todo.push_back(&folds);
  if (!units.finish_complete) todo.push_back(&finish);
  out << "submit " << job.name << ": " << seqs.tasks.size() << " of " << units.sequences.size() << " sequence units, "
      << folds.tasks.size() << " of " << units.folds.size() << " fold units, " << (units.finish_complete ? 0 : 1)
      << " of 1 finish unit to run\n";
  if (todo.empty()) {
    out << "every unit is complete in the stores; nothing submitted\n";
    return;
  }
  if (!o.dry_run) {
    refuse_if_still_queued(job);
    fs::create_directories(slurm_dir(job) / "logs");
  }

  json all = o.dry_run ? json::array() : read_submitted(job);
  all.push_back({{"time", now_text()}, {"job", fs::absolute(job.source).string()}, {"units", json::object()}});
  json& record = all.back();
  std::vector<std::string> waits;  // job ids the next batch waits for
  for (const Batch* b : todo) {
    const std::string script = sbatch_header(job, o, *b) + b->body;
    const fs::path path = fs::absolute(slurm_dir(job) / (b->name + ".sbatch"));
    const std::vector<std::string> argv = sbatch_argv(path, waits);
    if (o.dry_run) {
      std::string shown;
      for (const auto& a : argv) shown += (shown.empty() ? "" : " ") + a;
      out << "--- " << path.string() << "\n" << script << "--- $ " << shown << "\n";
      waits.push_back("<" + b->name + " job id>");
      continue;
    }
    const std::string id = submit_script(path, script, argv);
    std::string after;
    for (const auto& w : waits) after += (after.empty() ? " (after " : ", ") + w;
    const std::size_t n = b->tasks.size();
    out << "submitted " << b->name << (n == 0 ? "" : " (" + std::to_string(n) + (n == 1 ? " task)" : " tasks)"))
        << " as job " << id << (after.empty() ? "" : after + ")") << "\n";
    record_units(record, *b, id);
    waits.push_back(id);
    // Recorded after each sbatch: if a later one fails, the jobs already queued are still known.
    base::write_file_atomically(submitted_path(job), all.dump(2) + "\n");
  }
}

void print_status(const Job& job, bool scheduler, std::ostream& out) {
  StageContext ctx{job, open_sequences(job), {}};
  const UnitStates units = unit_states(ctx);
  const std::map<std::string, std::string> job_of =
      scheduler ? latest_jobs(job) : std::map<std::string, std::string>{};  // unit -> latest job id
  const std::map<std::string, std::string> state_of = scheduler_states(job_of);
  const auto sched = [&](const std::string& unit) -> std::string {
    if (!scheduler) return "";
    const auto it = job_of.find(unit);
    if (it == job_of.end()) return "  not submitted";
    const auto s = state_of.find(it->second);
    return "  job " + it->second + " " + (s == state_of.end() ? "unknown to the scheduler now" : s->second);
  };
  out << "job " << job.name << " (" << job.output.string() << ")\n";
  char line[256];
  std::snprintf(line, sizeof line, "%-12s %-10s %-10s %-10s %-10s", "sequence", "extract", "odometry", "errors",
                "fold");
  out << line << (scheduler ? "  scheduler: sequence unit; fold unit" : "") << "\n";
  const bool cv_merged = run_stage_state(ctx, "cv") == "complete";
  for (std::size_t i = 0; i < ctx.sequences.size(); ++i) {
    const auto& s = *ctx.sequences[i];
    std::string fold = "n/a";
    for (std::size_t f = 0; f < units.folds.size(); ++f)
      if (units.folds[f] == s.name()) {
        // A fold unit is cv's fold and calibrate's: name the part that is not complete.
        const std::string cv = cv_merged ? "complete" : fold_state(ctx, s.name());
        fold = units.fold_complete[f]                       ? "complete"
               : cv != "complete" || !job.calibrate.enabled ? cv
                                                            : "calibrate " + calibrate_fold_state(ctx, s);
      }
    std::snprintf(line, sizeof line, "%-12s %-10s %-10s %-10s %-10s", s.name().c_str(),
                  sequence_stage_state(job, s, kExtract).c_str(), sequence_stage_state(job, s, kOdometry).c_str(),
                  sequence_stage_state(job, s, kErrors).c_str(), fold.c_str());
    std::string sc = sched("sequence " + s.name());
    if (scheduler && fold != "n/a") {
      sc += ';';
      sc += sched("fold " + s.name()).substr(1);
    }
    out << line << sc << "\n";
  }
  out << "run: cv " << run_stage_state(ctx, "cv") << ", calibrate " << calibrate_state(ctx) << ", report "
      << run_stage_state(ctx, "report") << ", diagnose " << run_stage_state(ctx, "diagnose") << "\n";
  out << "units: " << std::count(units.sequence_complete.begin(), units.sequence_complete.end(), true) << " of "
      << units.sequences.size() << " sequence, "
      << std::count(units.fold_complete.begin(), units.fold_complete.end(), true) << " of " << units.folds.size()
      << " fold, finish " << (units.finish_complete ? "complete" : "not complete") << sched("finish") << "\n";
}

}  // namespace debias::pipeline
