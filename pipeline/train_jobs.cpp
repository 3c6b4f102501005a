#include "pipeline/train_jobs.h"

#include <fmt/format.h>

#include <algorithm>

#include "core/error.h"
#include "core/file_util.h"
#include "core/interrupt.h"
#include "core/job_pool.h"
#include "core/json_fields.h"
#include "core/progress.h"
#include "model/runtime.h"

namespace cohex::pipeline {
namespace fs = std::filesystem;

void write_run_timing(const fs::path& run_dir, double seconds, bool resumed) {
  write_file_atomic(run_dir / "timing.json",
                    Json{{"train_s", seconds}, {"resumed", resumed}}.dump(2) + "\n");
}

int threads_per_job(int parallel) {
  return std::max(1, model::num_threads() / std::max(1, parallel));
}

void train_side_by_side(const std::vector<TrainJob>& jobs,
                        int parallel,
                        int threads,
                        const std::string& executable,
                        const std::string& rerun_hint) {
  if (jobs.empty()) return;
  std::vector<Job> commands;
  for (const TrainJob& t : jobs) {
    fs::create_directories(t.run_dir);
    Job j;
    j.argv = {executable, "--threads", std::to_string(std::max(1, threads)),
              "train",    "--config",  t.recipe};
    for (const std::string& o : t.overrides) {
      j.argv.push_back("--set");
      j.argv.push_back(o);
    }
    // runs/ belongs to the experiment, whose folder the caller has claimed.
    j.argv.push_back("--force");
    if (t.resume) j.argv.push_back("--resume");
    j.log = (t.run_dir / "train.log").string();
    commands.push_back(std::move(j));
  }
  status(
      "experiment: {} training(s), {} at once ({} thread(s) each); each writes its progress "
      "to <run>/train.log\n",
      jobs.size(), std::min<size_t>(jobs.size(), static_cast<size_t>(parallel)), threads);
  size_t finished = 0;
  const std::vector<JobResult> results = run_jobs(
      commands, parallel,
      [&](size_t i) {
        status("experiment: training {}{} ({})\n", jobs[i].name, jobs[i].resume ? ", resumed" : "",
               commands[i].log);
      },
      [&](size_t i, const JobResult& r) {
        if (r.status != 0) return;
        write_run_timing(jobs[i].run_dir, r.seconds, jobs[i].resume);
        ++finished;
        status("experiment: trained {} in {:.0f} s ({} of {})\n", jobs[i].name, r.seconds, finished,
               jobs.size());
      });
  if (const int sig = pending_interrupt()) {
    throw Interrupted(sig, fmt::format("{}: experiment interrupted; {} of {} training(s) finished, "
                                       "the others stopped at a checkpoint; {}",
                                       signal_name(sig), finished, jobs.size(), rerun_hint));
  }
  for (size_t i = 0; i < jobs.size(); ++i) {
    if (!results[i].started || results[i].status == 0) continue;
    throw UserError(fmt::format(
        "training {} failed (exit status {}); its log is {}, which ends:\n{}{} of {} training(s) "
        "finished and are kept; {}",
        jobs[i].name, results[i].status, commands[i].log, tail_of_file(commands[i].log, 12),
        finished, jobs.size(), rerun_hint));
  }
}

}  // namespace cohex::pipeline
