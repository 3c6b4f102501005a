#include "pipeline/train_jobs.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "core/error.h"
#include "core/file_util.h"
#include "core/json_fields.h"
#include "tests/testing.h"

namespace cohex::pipeline {
namespace {
namespace fs = std::filesystem;

// A stand-in for the cohex binary: prints the command line it was given and exits with the
// status named in the job's first --set value.
fs::path fake_cohex(const fs::path& dir) {
  const fs::path exe = dir / "fake-cohex";
  write_file_atomic(exe,
                    "#!/bin/sh\necho \"args: $*\"\n"
                    "for a in \"$@\"; do case $a in status=*) exit ${a#status=};; esac; done\n");
  ::chmod(exe.c_str(), 0755);
  return exe;
}

TrainJob job(const fs::path& dir, const std::string& name, int status, bool resume = false) {
  TrainJob j;
  j.name = name;
  j.recipe = "recipe.json";
  j.overrides = {"status=" + std::to_string(status), "output_dir=" + (dir / name).string()};
  j.run_dir = dir / name;
  j.resume = resume;
  return j;
}

TEST(TrainJobs, EachJobIsACohexTrainCommandWithItsTimingBesideTheRun) {
  const fs::path dir = testing::make_temp_dir("train-jobs");
  const fs::path exe = fake_cohex(dir);
  train_side_by_side({job(dir, "a", 0), job(dir, "b", 0, /*resume=*/true)}, 2, 3, exe.string(),
                     "rerun");
  EXPECT_EQ(read_file(dir / "a" / "train.log"),
            "args: --threads 3 train --config recipe.json --set status=0 --set output_dir=" +
                (dir / "a").string() + " --force\n");
  EXPECT_NE(read_file(dir / "b" / "train.log").find(" --force --resume\n"), std::string::npos);
  for (const char* run : {"a", "b"}) {
    const Json timing = read_json_file((dir / run / "timing.json").string());
    EXPECT_GE(timing.at("train_s").get<double>(), 0.0);
    EXPECT_EQ(timing.at("resumed").get<bool>(), std::string(run) == "b");
  }
}

TEST(TrainJobs, AFailedTrainingIsNamedWithItsLogAndTheOthersAreKept) {
  const fs::path dir = testing::make_temp_dir("train-jobs-fail");
  const fs::path exe = fake_cohex(dir);
  try {
    train_side_by_side({job(dir, "good", 0), job(dir, "bad", 4)}, 2, 1, exe.string(),
                       "run it again");
    FAIL() << "no error";
  } catch (const UserError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("training bad failed (exit status 4)"), std::string::npos) << what;
    EXPECT_NE(what.find((dir / "bad" / "train.log").string()), std::string::npos) << what;
    EXPECT_NE(what.find("args: --threads 1 train"), std::string::npos) << what;  // the log's end
    EXPECT_NE(what.find("1 of 2 training(s) finished and are kept; run it again"),
              std::string::npos)
        << what;
  }
  EXPECT_TRUE(fs::exists(dir / "good" / "timing.json"));
  EXPECT_FALSE(fs::exists(dir / "bad" / "timing.json"));
}

}  // namespace
}  // namespace cohex::pipeline
