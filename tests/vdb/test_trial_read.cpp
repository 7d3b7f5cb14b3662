// The trial read's watch over its child (fileio/vdb_trial_read.h): a child that sleeps
// without CPU (as one stuck on a lock held at the fork does) is killed and tried again,
// but not one waiting for a child of its own (a sanitizer's symbolizer), and after
// every attempt is stuck the file is read without the trial rather than refused; a
// child that spins is stopped by its CPU-time limit with the file named; a
// child kept busy by a loaded machine is neither; a corrupt length meets the memory
// limit, in sanitizer builds too (a regression seed of the fuzzer).
#include "fileio/vdb_trial_read.h"

#include <openvdb/openvdb.h>

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <ctime>
#include <chrono>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace {

std::string smallFile() {
  openvdb::initialize();
  static const std::string path = [] {
    auto g = openvdb::FloatGrid::create(0.f);
    g->setName("density");
    for (int i = 0; i < 20; ++i) g->tree().setValue(openvdb::Coord(i, i, 2 * i), 1.f + i);
    std::string p = testsupport::tempPath("trial_read.vdb");
    openvdb::io::File(p).write({g});
    return p;
  }();
  return path;
}

void sleepForever() {
  for (;;) ::pause();  // asleep, no CPU: what a child stuck on a lock looks like
}

void spinFor(double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  volatile unsigned long x = 0;
  while (std::chrono::steady_clock::now() < end) x = x + 1;
}

// Spins until this process has used `seconds` of CPU time.
void workFor(double seconds) {
  volatile unsigned long x = 0;
  for (;;) {
    timespec t{};
    ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    if (double(t.tv_sec) + 1e-9 * double(t.tv_nsec) >= seconds) return;
    for (int i = 0; i < 100000; ++i) x = x + 1;
  }
}

}  // namespace

TEST(TrialRead, AValidFileIsChecked) {
  // Not "by one child": under the sanitizers a child is stuck from the fork now and then
  // (the reason for the retries); in a plain build it is one child every time.
  const fileio::TrialReadOutcome o = fileio::trialReadVdbFile(smallFile());
  EXPECT_TRUE(o.checked);
  EXPECT_LT(o.stuckChildren, 3);
}

TEST(TrialRead, AStuckChildIsTriedAgain) {
  fileio::TrialReadOptions opt;
  opt.cpuSeconds = 2;  // the wall-clock backstop (20 s) ends the test if retrying is broken
  opt.stuckSeconds = 0.5;
  opt.inChild = [](int attempt) {
    if (attempt == 0) sleepForever();
  };
  const auto t0 = std::chrono::steady_clock::now();
  const fileio::TrialReadOutcome o = fileio::trialReadVdbFile(smallFile(), opt);
  EXPECT_TRUE(o.checked) << "the second child read the file";
  EXPECT_GE(o.stuckChildren, 1);  // more only if a sanitizer's lock also caught the next child
  EXPECT_LT(o.stuckChildren, 3);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 30);
}

TEST(TrialRead, OnlyStuckChildrenMeanTheFileIsReadWithoutTheTrial) {
  fileio::TrialReadOptions opt;
  opt.cpuSeconds = 2;
  opt.stuckSeconds = 0.3;
  opt.attempts = 3;
  opt.inChild = [](int) { sleepForever(); };
  fileio::TrialReadOutcome o;
  EXPECT_NO_THROW(o = fileio::trialReadVdbFile(smallFile(), opt)) << "a stuck child says nothing about the file";
  EXPECT_FALSE(o.checked);
  EXPECT_EQ(o.stuckChildren, 3);
}

TEST(TrialRead, AChildWaitingForItsOwnChildIsNotStuck) {
  // What a sanitizer's report does: fork llvm-symbolizer and wait for it, asleep, longer
  // than stuckSeconds on a busy machine. Taken for stuck, every attempt was, and the
  // corrupt file was read in the calling process (the sanitizer then reported there).
  fileio::TrialReadOptions opt;
  opt.cpuSeconds = 2;
  opt.stuckSeconds = 0.3;
  opt.inChild = [](int) {
    pid_t p = ::fork();
    if (p == 0) {
      ::usleep(1200 * 1000);  // four times stuckSeconds, asleep
      ::_exit(0);
    }
    int status = 0;
    if (p > 0) ::waitpid(p, &status, 0);
  };
  fileio::TrialReadOutcome o;
  EXPECT_NO_THROW(o = fileio::trialReadVdbFile(smallFile(), opt));
  // Taken for stuck, every attempt would be (3, unchecked). Not "none stuck": under the
  // sanitizers a child is stuck from the fork now and then (AValidFileIsChecked).
  EXPECT_TRUE(o.checked);
  EXPECT_LT(o.stuckChildren, 3);
}

TEST(TrialRead, ASpinningChildIsStoppedByItsCpuLimit) {
  fileio::TrialReadOptions opt;
  opt.cpuSeconds = 1;
  opt.stuckSeconds = 0.5;  // a spinning child is busy, never "stuck"
  opt.inChild = [](int) { spinFor(60); };
  try {
    fileio::trialReadVdbFile(smallFile(), opt);
    FAIL() << "a child that spins past its CPU limit must fail the trial";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(smallFile()), std::string::npos) << what;
    EXPECT_NE(what.find("took longer than 1 s of CPU time"), std::string::npos) << what;
  }
}

TEST(TrialRead, ABusyMachineDoesNotMakeAWorkingChildStuckOrLate) {
  // Two spinning threads per core compete with a child that needs 1.2 s of CPU against
  // a 2 s CPU limit: its wall time is longer than the limit (about 3 s on 2 cores), but
  // its CPU time keeps moving and stays under the limit, so it is neither stuck nor late.
  const unsigned n = 2 * std::max(1u, std::thread::hardware_concurrency());
  std::atomic<bool> done{false};
  std::vector<std::thread> load;
  for (unsigned i = 0; i < n; ++i)
    load.emplace_back([&done] {
      volatile unsigned long x = 0;
      while (!done) x = x + 1;
    });
  fileio::TrialReadOptions opt;
  opt.cpuSeconds = 2;
  opt.stuckSeconds = 0.5;
  opt.inChild = [](int) { workFor(1.2); };
  const auto t0 = std::chrono::steady_clock::now();
  fileio::TrialReadOutcome o;
  EXPECT_NO_THROW(o = fileio::trialReadVdbFile(smallFile(), opt));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  done = true;
  for (auto& t : load) t.join();
  EXPECT_TRUE(o.checked) << "a working child taken for stuck would be so every attempt";
  EXPECT_LE(o.stuckChildren, 1);  // 0 in a plain build; see AValidFileIsChecked
  std::printf("the working child took %.1f s of wall time for 1.2 s of CPU\n", wall);
}

// fuzz/regressions/vdb/trial-read-memory-hog.vdb (the long fuzz_vdb run): a mutated
// Blender smoke file whose corrupt length asks the reader for more memory than the
// limit. A plain build's child meets RLIMIT_AS; a sanitizer build's had no limit and
// allocated 9.3 GB for 64 s (a fuzzer timeout) until RLIMIT_DATA bounded it.
TEST(TrialRead, ACorruptLengthMeetsTheMemoryLimit) {
  openvdb::initialize();
  const std::string path = std::string(FIELDVOL_SOURCE_DIR) + "/fuzz/regressions/vdb/trial-read-memory-hog.vdb";
  try {
    fileio::trialReadVdbFile(path);
    FAIL() << "the file must fail its trial read";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path), std::string::npos) << what;
    EXPECT_NE(what.find("more than 1.0 GiB of memory"), std::string::npos) << what;
  }
}
