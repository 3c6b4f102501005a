#pragma once
// The trainings of an experiment side by side (`--jobs N`): each a `cohex train` process of its
// own (core/job_pool.h says why processes), so that the seeds and systems of an experiment, or
// a recipe's fine-tuning seeds, use a machine's cores without changing a weight. A job is given
// exactly what the in-process training is given (the system's recipe file and --set values), so
// its run folder is the one `cohex experiment --jobs 1` writes, bit for bit.

#include <filesystem>
#include <string>
#include <vector>

namespace cohex::pipeline {

/// One training of an experiment.
struct TrainJob {
  std::string name;                    // "<system> seed <k>", for messages
  std::string recipe;                  // the training config file (`cohex train --config`)
  std::vector<std::string> overrides;  // its --set values, output_dir among them
  std::filesystem::path run_dir;       // the run's folder: the job's log is run_dir/train.log
  bool resume = false;                 // continue from the run's newest checkpoint
};

/// Writes run_dir/timing.json (each run's wall time, kept beside the run so that a
/// continued experiment reports the time of the run that trained it; a resumed training counts
/// its last part only, and says so).
void write_run_timing(const std::filesystem::path& run_dir, double seconds, bool resumed);

/// Runs `jobs` as `cohex train` processes of `executable`, `parallel` at once, each with
/// `--threads threads_per_job` (a training config's own train.threads still wins), and writes
/// each finished run's timing.json. A status line when each starts and ends. Throws UserError
/// when a training fails (which, its log, and the log's last lines; the other jobs finish first,
/// and a rerun reuses them), and Interrupted (exit 130/143) after SIGINT/SIGTERM, once every
/// running job has stopped at its next checkpoint; `rerun_hint` says how to continue.
void train_side_by_side(const std::vector<TrainJob>& jobs,
                        int parallel,
                        int threads_per_job,
                        const std::string& executable,
                        const std::string& rerun_hint);

/// Threads for each of `parallel` jobs: this process's LibTorch threads (`--threads`, by default
/// the machine's cores) shared out, at least 1.
int threads_per_job(int parallel);

}  // namespace cohex::pipeline
