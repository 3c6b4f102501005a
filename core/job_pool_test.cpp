#include "core/job_pool.h"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <thread>

#include "core/error.h"
#include "core/file_util.h"
#include "core/interrupt.h"
#include "tests/testing.h"

namespace cohex {
namespace {
namespace fs = std::filesystem;

std::string read_if_there(const fs::path& path) {
  return fs::exists(path) ? read_file(path) : std::string();
}

Job shell_job(const std::string& script, const fs::path& log) {
  return Job{{"sh", "-c", script}, log.string()};
}

TEST(JobPool, RunsEveryJobAtMostParallelAtOnceAndLogsItsOutput) {
  const fs::path dir = testing::make_temp_dir("job-pool");
  std::vector<Job> jobs;
  for (int i = 0; i < 4; ++i) {
    jobs.push_back(shell_job("echo out" + std::to_string(i) + "; echo err >&2; sleep 0.2",
                             dir / ("job" + std::to_string(i) + ".log")));
  }
  write_file_atomic(dir / "job0.log", "earlier part\n");  // appended to, not replaced
  int running = 0, most = 0;
  std::vector<size_t> order;
  const auto results = run_jobs(
      jobs, 2,
      [&](size_t i) {
        order.push_back(i);
        most = std::max(most, ++running);
      },
      [&](size_t, const JobResult&) { --running; });
  ASSERT_EQ(results.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    EXPECT_TRUE(results[i].started) << i;
    EXPECT_EQ(results[i].status, 0) << i;
    EXPECT_GE(results[i].seconds, 0.15) << i;
    const std::string log = read_file(dir / ("job" + std::to_string(i) + ".log"));
    EXPECT_NE(log.find("out" + std::to_string(i) + "\nerr\n"), std::string::npos) << log;
  }
  EXPECT_EQ(read_file(dir / "job0.log").rfind("earlier part\n", 0), 0u);
  EXPECT_EQ(most, 2);
  EXPECT_EQ(order, (std::vector<size_t>{0, 1, 2, 3}));
}

TEST(JobPool, AFailedJobStartsNoFurtherJobButTheRunningOnesFinish) {
  const fs::path dir = testing::make_temp_dir("job-pool-fail");
  const std::vector<Job> jobs = {shell_job("exit 3", dir / "a.log"),
                                 shell_job("sleep 0.3; echo done", dir / "b.log"),
                                 shell_job("echo never", dir / "c.log")};
  const auto results = run_jobs(jobs, 2);
  EXPECT_EQ(results[0].status, 3);
  EXPECT_TRUE(results[1].started);
  EXPECT_EQ(results[1].status, 0);
  EXPECT_EQ(read_file(dir / "b.log"), "done\n");
  EXPECT_FALSE(results[2].started);
  EXPECT_FALSE(fs::exists(dir / "c.log"));
  // A program that cannot be run is a failure of its job (127, as a shell says), named in its log.
  const auto missing = run_jobs({Job{{"/no/such/program"}, (dir / "d.log").string()}}, 1);
  EXPECT_EQ(missing[0].status, 127);
  EXPECT_NE(read_file(dir / "d.log").find("cannot run"), std::string::npos);
  EXPECT_THROW(run_jobs(jobs, 0), UserError);
  EXPECT_THROW(run_jobs(jobs, kMaxParallelJobs + 1), UserError);  // beyond a second Ctrl-C
  EXPECT_THROW(run_jobs({shell_job("true", dir / "no-such-dir" / "e.log")}, 1), UserError);
}

TEST(JobPool, AnErrorStopsTheRunningJobsBeforeItGoesOn) {
  const fs::path dir = testing::make_temp_dir("job-pool-error");
  const std::vector<Job> jobs = {
      shell_job("sleep 0.5; touch " + (dir / "late").string(), dir / "a.log"),
      shell_job("true", dir / "no-such-dir" / "b.log")};
  EXPECT_THROW(run_jobs(jobs, 2), UserError);
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  EXPECT_FALSE(fs::exists(dir / "late"));  // stopped, not left running unwatched
}

TEST(JobPool, AnInterruptIsPassedOnceToTheRunningJobsAndStartsNoOther) {
  const fs::path dir = testing::make_temp_dir("job-pool-int");
  // The job counts the signals it gets and exits 7 after the first, as a training stops at its
  // next checkpoint; a second one would show as "2".
  const std::string script =
      "n=0; trap 'n=$((n+1))' INT; echo ready; "
      "while [ $n -eq 0 ]; do sleep 0.05; done; sleep 0.2; echo got $n; exit 7";
  const std::vector<Job> jobs = {shell_job(script, dir / "a.log"),
                                 shell_job("echo never", dir / "b.log")};
  InterruptScope scope;
  std::thread raiser([&] {
    for (int i = 0; i < 200 && read_if_there(dir / "a.log").find("ready") == std::string::npos;
         ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(::getpid(), SIGINT);
  });
  const auto results = run_jobs(jobs, 1);
  raiser.join();
  EXPECT_EQ(pending_interrupt(), SIGINT);
  EXPECT_EQ(results[0].status, 7);
  EXPECT_NE(read_file(dir / "a.log").find("got 1"), std::string::npos) << read_file(dir / "a.log");
  EXPECT_FALSE(results[1].started);
}

// A second Ctrl-C kills the experiment at once; it must kill the jobs too, which run in process
// groups of their own and would otherwise be left training with no one to wait for them.
TEST(JobPool, ASecondInterruptKillsTheRunningJobsToo) {
  const fs::path dir = testing::make_temp_dir("job-pool-int2");
  // The job waits out the first signal, as a training does until its next checkpoint, and says
  // when a second one reaches it. (It gives up after 5 s, so a failing test leaves nothing.)
  const std::string script = "n=0; trap 'n=$((n+1)); if [ $n -ge 2 ]; then echo second > " +
                             (dir / "second").string() +
                             "; exit 9; fi' INT; echo ready; i=0; "
                             "while [ $i -lt 100 ]; do sleep 0.05; i=$((i+1)); done";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InterruptScope scope;
    run_jobs({shell_job(script, dir / "a.log")}, 1);
    ::_exit(0);  // not reached when the second signal kills this process
  }
  for (int i = 0; i < 200 && read_if_there(dir / "a.log").find("ready") == std::string::npos; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(child, SIGINT);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(child, SIGINT);
  int st = 0;
  ASSERT_EQ(::waitpid(child, &st, 0), child);
  EXPECT_TRUE(WIFSIGNALED(st) && WTERMSIG(st) == SIGINT) << st;
  for (int i = 0; i < 100 && !fs::exists(dir / "second"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_TRUE(fs::exists(dir / "second")) << read_if_there(dir / "a.log");
}

TEST(JobPool, TailOfFileKeepsTheLastLinesAsAProgressBarLeftThem) {
  const fs::path dir = testing::make_temp_dir("job-pool-tail");
  write_file_atomic(dir / "log", "one\ntwo\rtwo, redrawn\nthree\r\nfour\n");
  EXPECT_EQ(tail_of_file((dir / "log").string(), 3), "two, redrawn\nthree\nfour\n");
  EXPECT_EQ(tail_of_file((dir / "missing").string(), 3), "");
}

}  // namespace
}  // namespace cohex
