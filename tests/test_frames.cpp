// Frame sequences on the command line (cli/frames.h, cli/frame_runner.h): the ranges
// --frames takes and refuses, the file name of each frame, and the runner's failure
// rule (a failing frame stops the run: no frame starts after its batch, the failure
// named by its frame number).
#include "cli/frame_runner.h"
#include "cli/frames.h"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

std::string rangeError(const std::string& text) {
  try {
    cli::parseFrameRange("--frames", text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(FrameRange, Forms) {
  EXPECT_EQ(cli::parseFrameRange("--frames", "1-3").frames(), (std::vector<long>{1, 2, 3}));
  EXPECT_EQ(cli::parseFrameRange("--frames", "7").frames(), (std::vector<long>{7}));
  EXPECT_EQ(cli::parseFrameRange("--frames", "1-6:2").frames(), (std::vector<long>{1, 3, 5}));
  EXPECT_EQ(cli::parseFrameRange("--frames", "0-0").frames(), (std::vector<long>{0}));
  EXPECT_EQ(cli::parseFrameRange("--frames", "1-100000").frames().size(), 100000u);
}

TEST(FrameRange, Refused) {
  EXPECT_EQ(rangeError("5-2"), "--frames '5-2': the last frame (2) is before the first (5)");
  for (const char* bad : {"x", "", "-3", "-3-2", "1-", "1--2", "1-2-3", "1.5", "1-3x", " 1-3",
                          "1234567890"})
    EXPECT_NE(rangeError(bad).find("expected A-B, A-B:STEP or N"), std::string::npos) << bad;
  EXPECT_NE(rangeError("1-5:0").find("the step must be"), std::string::npos);
  EXPECT_NE(rangeError("1-5:").find("the step must be"), std::string::npos);
  EXPECT_NE(rangeError("4:2").find("a step needs a range"), std::string::npos);
  EXPECT_NE(rangeError("1-100001").find("100001 frames, more than the 100000"), std::string::npos);
  EXPECT_NE(rangeError("0-999999999").find("more than the 100000"), std::string::npos);
  EXPECT_EQ(rangeError("0-999999999:10000"), "");  // 100000 frames
}

TEST(FramePath, Names) {
  EXPECT_EQ(cli::framePath("out.vdb", 1), "out_0001.vdb");
  EXPECT_EQ(cli::framePath("dir/out.vdb", 12), "dir/out_0012.vdb");
  EXPECT_EQ(cli::framePath("out", 3), "out_0003");
  EXPECT_EQ(cli::framePath("my.dir/out", 3), "my.dir/out_0003");  // a dot in the directory
  EXPECT_EQ(cli::framePath(".hidden", 3), ".hidden_0003");
  EXPECT_EQ(cli::framePath("a.b.png", 3), "a.b_0003.png");
  EXPECT_EQ(cli::framePath("out.vdb", 123456), "out_123456.vdb");  // wider than the padding
  EXPECT_EQ(cli::framePath("out_####.vdb", 7), "out_0007.vdb");
  EXPECT_EQ(cli::framePath("out_##.vdb", 123), "out_123.vdb");
  EXPECT_EQ(cli::framePath("a#b_###.vdb", 5), "a#b_005.vdb");  // the last run of #
  EXPECT_EQ(cli::framePath("d#/out.vdb", 5), "d#/out_0005.vdb");  // not in the directory
  EXPECT_TRUE(cli::hasFramePattern("x/out_####.vdb"));
  EXPECT_FALSE(cli::hasFramePattern("x#/out.vdb"));
}

TEST(FrameRunner, EveryFrameOnceAndReportsWhole) {
  std::mutex mu;
  std::multiset<long> ran;
  std::vector<std::string> printed;
  cli::FrameRunOptions opt;
  opt.jobs = 3;
  opt.print = [&](const std::string& s) { printed.push_back(s); };
  const std::vector<long> frames = cli::parseFrameRange("--frames", "1-10").frames();
  cli::FrameRunStats st = cli::runFrames(frames, opt, [&](long f) {
    return cli::FrameWork([&, f] {
      std::lock_guard<std::mutex> lock(mu);
      ran.insert(f);
      return "frame " + std::to_string(f) + "\nline two\n";
    });
  });
  EXPECT_EQ(st.frames, 10u);
  EXPECT_EQ(ran, std::multiset<long>(frames.begin(), frames.end()));
  ASSERT_EQ(printed.size(), 10u);
  for (const std::string& p : printed) EXPECT_NE(p.find("\nline two\n"), std::string::npos) << p;
}

TEST(FrameRunner, FailureStopsTheRun) {
  std::mutex mu;
  std::set<long> prepared, done;
  cli::FrameRunOptions opt;
  opt.jobs = 2;
  opt.print = [](const std::string&) {};
  try {
    cli::runFrames(cli::parseFrameRange("--frames", "1-8").frames(), opt, [&](long f) {
      prepared.insert(f);
      return cli::FrameWork([&, f]() -> std::string {
        if (f == 4) throw std::runtime_error("bad frame");
        std::lock_guard<std::mutex> lock(mu);
        done.insert(f);
        return "";
      });
    });
    ADD_FAILURE() << "no FrameFailure";
  } catch (const cli::FrameFailure& e) {
    EXPECT_EQ(e.frame, 4);
    EXPECT_STREQ(e.what(), "frame 4: bad frame");
    EXPECT_EQ(e.finished, 3u);  // 1, 2 and 3 (its batch-mate)
  }
  EXPECT_EQ(prepared, (std::set<long>{1, 2, 3, 4}));  // batches {1, 2}, {3, 4}; none after
  EXPECT_EQ(done, (std::set<long>{1, 2, 3}));
}

TEST(FrameRunner, PrepareFailureNamesItsFrame) {
  cli::FrameRunOptions opt;
  opt.jobs = 1;
  try {
    cli::runFrames({5, 6, 7}, opt, [&](long f) {
      if (f == 6) throw std::runtime_error("scene error");
      return cli::FrameWork([] { return std::string(); });
    });
    ADD_FAILURE() << "no FrameFailure";
  } catch (const cli::FrameFailure& e) {
    EXPECT_EQ(e.frame, 6);
    EXPECT_EQ(e.finished, 1u);
  }
}

}  // namespace
