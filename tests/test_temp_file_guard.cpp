// The temporary-file guard (fileio/temp_file_guard.h) with several guards at once, as
// the frames of a sequence write concurrently: a signal removes every guarded file (and
// only those) and the process still dies of it; the handlers go when the last guard
// does. Each case runs in a forked child, which the signal kills.
#include "fileio/temp_file_guard.h"

#include <gtest/gtest.h>

#include "support/temp_file.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

namespace {

namespace fs = std::filesystem;

void touch(const std::string& p) { testsupport::writeBytes(p, "x"); }

// Runs `body` in a child process; returns its wait status.
template <typename F>
int inChild(F body) {
  pid_t pid = ::fork();
  if (pid == 0) {
    body();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(TempFileGuard, SignalRemovesEveryGuardedFile) {
  const fs::path dir = testsupport::tempDir("guard");
  const std::string a = (dir / "a.tmp").string(), b = (dir / "b.tmp").string(),
                    c = (dir / "c.tmp").string();
  for (const auto& p : {a, b, c}) touch(p);
  int status = inChild([&] {
    fileio::TempFileGuard ga(a);
    { fileio::TempFileGuard gc(c); }  // ended: c is no longer guarded
    fileio::TempFileGuard gb(b);
    std::raise(SIGTERM);
  });
  ASSERT_TRUE(WIFSIGNALED(status));
  EXPECT_EQ(WTERMSIG(status), SIGTERM);
  EXPECT_FALSE(fs::exists(a));
  EXPECT_FALSE(fs::exists(b));
  EXPECT_TRUE(fs::exists(c));
  fs::remove_all(dir);
}

TEST(TempFileGuard, HandlersRestoredAfterTheLastGuard) {
  const fs::path dir = testsupport::tempDir("guard2");
  const std::string a = (dir / "a.tmp").string();
  touch(a);
  int status = inChild([&] {
    {
      auto g1 = std::make_unique<fileio::TempFileGuard>(a);
      auto g2 = std::make_unique<fileio::TempFileGuard>(a + "2");
      g1.reset();
      struct sigaction sa;
      sigaction(SIGTERM, nullptr, &sa);
      if (sa.sa_handler == SIG_DFL) ::_exit(3);  // one guard still lives: must be handled
    }
    struct sigaction sa;
    sigaction(SIGTERM, nullptr, &sa);
    ::_exit(sa.sa_handler == SIG_DFL ? 0 : 4);
  });
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  EXPECT_TRUE(fs::exists(a));
  fs::remove_all(dir);
}

TEST(TempFileGuard, MoreGuardsThanSlotsWait) {
  // kMaxGuards at once, then one more on another thread: it must wait for a slot, and
  // get it when one ends (no deadlock, no slot shared).
  std::vector<std::unique_ptr<fileio::TempFileGuard>> guards;
  for (int i = 0; i < fileio::TempFileGuard::kMaxGuards; ++i)
    guards.push_back(std::make_unique<fileio::TempFileGuard>("/nonexistent/" + std::to_string(i)));
  std::atomic<bool> got{false};
  std::thread t([&] {
    fileio::TempFileGuard extra("/nonexistent/extra");
    got = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(got.load());
  guards.pop_back();
  t.join();
  EXPECT_TRUE(got.load());
}

}  // namespace
