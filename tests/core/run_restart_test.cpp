// A rerun of a killed run (docs/reliability.md, "Kill-and-resume"): its metrics.csv holds only its
// own rows under one header, and a second process never writes into a run directory in use.
//
// A sweep stopped with SIGTERM left its `mdqn train` child running; the rerun's new process of the
// same run removed and recreated metrics.csv, and the old process's next flush, which opened the
// file by its path, appended its buffered rows (steps 6587..7012) to the new file; the new rows
// followed, and summary.json failed with "expected a step after the previous row's 7012, got 16".
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/run_files.h"
#include "core/trainer.h"
#include "tests/support/catch_torch.h"
#include "tests/support/file_bytes.h"
#include "tests/support/temp_dir.h"
#include "tests/support/tiny_run.h"

namespace fs = std::filesystem;
using mdqn::core::EpisodeRow;
using mdqn::core::MetricsCsv;

namespace {
std::string header_line() { return std::string(MetricsCsv::header()) + "\n"; }

// Holds <dir>/run.lock as another `mdqn train` of the run would (flock(2) locks belong to an open
// file, so a second open in this process conflicts with it as another process's would).
struct OtherWriter {
  explicit OtherWriter(const fs::path& dir) {
    fs::create_directories(dir);
    fd = ::open((dir / "run.lock").c_str(), O_RDWR | O_CREAT, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::flock(fd, LOCK_EX | LOCK_NB) == 0);
    REQUIRE(::write(fd, "4242\n", 5) == 5);
  }
  ~OtherWriter() { ::close(fd); }
  int fd = -1;
};
}  // namespace

TEST_CASE("Run restart: rows a replaced metrics.csv's writer still holds never reach the new file",
          "[core][run_files][restart]") {
  mdqn::testing::TempDir dir;
  const std::string p = (dir.path() / "metrics.csv").string();
  EpisodeRow row;
  MetricsCsv killed(p, 3600.0);  // the first attempt, its last rows still buffered
  for (const int64_t step : {6587, 7012}) {
    row.step = step;
    killed.append(row);
  }
  // The rerun's fresh start replaces the file; the first attempt, still alive, then flushes.
  fs::remove(p);
  MetricsCsv rerun(p, 3600.0);
  killed.flush();
  row.step = 16;
  rerun.append(row);
  rerun.flush();
  const std::string text = mdqn::testing::read_bytes(p);
  CHECK(text.rfind(header_line(), 0) == 0);
  CHECK(text.find("6587,") == std::string::npos);
  CHECK(text.find("7012,") == std::string::npos);
  CHECK(mdqn::core::read_episode_returns(p).steps == std::vector<int64_t>{16});
}

TEST_CASE("Run restart: a fresh metrics.csv is the header alone, whatever the file held",
          "[core][run_files][restart]") {
  mdqn::testing::TempDir dir;
  const std::string stale = "6587,0,1,1,10,,,1,0.4,100\n7012,1,2,1,10,,,1,0.4,100\n";
  // Rows without a header (what a stale flush between a remove and a reopen leaves) and rows under one.
  for (const std::string& before : {stale, header_line() + stale}) {
    const std::string p = dir.write("metrics.csv", before);
    {
      MetricsCsv fresh(p, 3600.0, MetricsCsv::Start::kFresh);
      EpisodeRow row;
      row.step = 16;
      fresh.append(row);
      fresh.flush();
    }
    CHECK(mdqn::testing::read_bytes(p).rfind(header_line() + "16,", 0) == 0);
    CHECK(mdqn::core::read_episode_returns(p).steps == std::vector<int64_t>{16});
  }
  // Continuing a file whose first line is not the header would put rows under the wrong columns.
  const std::string p = dir.write("metrics.csv", stale);
  CHECK_THROWS_WITH(MetricsCsv(p, 3600.0, MetricsCsv::Start::kContinue),
                    Catch::Contains(p + ":1: expected the header") && Catch::Contains("6587,0"));
  // A resume's cut always leaves the header first, and never a row that does not follow the last.
  MetricsCsv::truncate_after(dir.write("metrics.csv", stale + "16,2,1,1,10,,,1,0.4,100\n"), 10000);
  CHECK(mdqn::testing::read_bytes(p) == header_line() + stale);
}

TEST_CASE("Run restart: a second trainer of a run directory in use is refused and writes nothing",
          "[core][trainer][restart]") {
  mdqn::testing::TempDir dir;
  const fs::path run = dir.path() / "run";
  const mdqn::core::ExperimentConfig c = mdqn::testing::tiny_config("dqn", 120);
  {
    OtherWriter other(run);
    const std::string theirs = header_line() + "16,0,1,1,16,,,1,0.4,100\n";
    fs::create_directories(run);
    std::ofstream(run / "metrics.csv") << theirs;
    CHECK_THROWS_WITH(mdqn::core::train(c, run.string(), mdqn::testing::quiet_options()),
                      Catch::Contains(run.string() + ": run directory is in use by another process (pid 4242") &&
                          Catch::Contains((run / "run.lock").string()));
    CHECK(mdqn::testing::read_bytes((run / "metrics.csv").string()) == theirs);
    CHECK_FALSE(fs::exists(run / "config.yaml"));
    CHECK_FALSE(fs::exists(run / "train.log"));

    // In a population, every directory is locked before any is written: the free one is untouched.
    const fs::path free_run = dir.path() / "free";
    CHECK_THROWS_WITH(mdqn::core::train_population({{c, free_run.string()}, {c, run.string()}}),
                      Catch::Contains(run.string() + ": run directory is in use"));
    CHECK_FALSE(fs::exists(free_run / "metrics.csv"));
    CHECK_FALSE(fs::exists(free_run / "config.yaml"));
  }
  // Once the other writer is gone (its process ended: the kernel drops the lock), the run trains,
  // from the start, into a metrics.csv of its own rows only.
  const auto s = mdqn::core::train(c, run.string(), mdqn::testing::quiet_options());
  CHECK(s.steps == 120);
  const std::string csv = mdqn::testing::read_bytes((run / "metrics.csv").string());
  CHECK(csv.rfind(header_line(), 0) == 0);
  CHECK(csv.find("\n16,0,1,1,16,") == std::string::npos);
  CHECK_NOTHROW(mdqn::core::read_episode_returns((run / "metrics.csv").string()));
  // The lock is released when the trainer returns: the same process can take the run up again.
  CHECK_NOTHROW(mdqn::core::train(c, run.string(), mdqn::testing::quiet_options()));
}
