// ros1::ChildProcess (src/ros/child_process.hpp) with /bin/sh as the child: exit codes, the log,
// PATH lookup, a program that cannot start, and stop() taking the child's whole process group.
#include "child_process.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace {

using uvswarm::ros1::ChildProcess;
using namespace std::chrono_literals;
namespace fs = std::filesystem;

class ChildProcessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("uvswarm_child_test_" + std::to_string(getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::string read(const std::string& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

TEST_F(ChildProcessTest, ExitCodeAndBothStreamsInTheLog) {
  ChildProcess c({"/bin/sh", "-c", "echo out; echo err >&2; exit 3"}, path("a.log"));
  EXPECT_EQ(c.wait(10s), 3);
  EXPECT_FALSE(c.running());
  EXPECT_EQ(c.pid(), -1);
  EXPECT_EQ(read(path("a.log")), "out\nerr\n");
}

TEST_F(ChildProcessTest, FindsAProgramOnThePath) {
  ChildProcess c({"sh", "-c", "exit 0"});
  EXPECT_EQ(c.wait(10s), 0);
}

TEST_F(ChildProcessTest, AProgramThatCannotStartExits127AndSaysWhy) {
  ChildProcess c({path("no_such_program")}, path("b.log"));
  EXPECT_EQ(c.wait(10s), 127);
  EXPECT_NE(read(path("b.log")).find("no_such_program"), std::string::npos) << read(path("b.log"));
}

TEST_F(ChildProcessTest, LogTailQuotesTheLastLines) {
  ChildProcess c({"/bin/sh", "-c", "for i in 1 2 3 4 5 6 7; do echo line$i; done"}, path("c.log"));
  ASSERT_EQ(c.wait(10s), 0);
  EXPECT_EQ(c.log_tail(2), path("c.log") + "\n  | line6\n  | line7");
}

TEST_F(ChildProcessTest, StopEndsTheWholeGroupAlsoWhatIgnoresSigint) {
  // The shell starts a grandchild that ignores SIGINT (as a stuck node might): SIGKILL to the group
  // takes it too.
  auto c = std::make_unique<ChildProcess>(
      std::vector<std::string>{"/bin/sh", "-c", "trap '' INT; sleep 100 & echo $! > " + path("pid") + "; wait"});
  for (int i = 0; i < 500 && read(path("pid")).empty(); ++i) std::this_thread::sleep_for(10ms);
  const pid_t group = c->pid();
  const pid_t grandchild = static_cast<pid_t>(std::stol(read(path("pid"))));
  EXPECT_TRUE(c->running());
  EXPECT_EQ(getpgid(grandchild), group);  // Its own group, with what it started.
  c->stop();
  EXPECT_FALSE(c->running());
  // The grandchild is gone, or dead and waiting to be reaped by whoever adopted it (a zombie).
  const auto dead = [&] {
    std::string stat = read("/proc/" + std::to_string(grandchild) + "/stat");
    const auto paren = stat.rfind(')');
    return stat.empty() || (paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] == 'Z');
  };
  for (int i = 0; i < 200 && !dead(); ++i) std::this_thread::sleep_for(10ms);
  EXPECT_TRUE(dead());
}

TEST_F(ChildProcessTest, WaitStopsAChildStillRunningAtTheTimeout) {
  ChildProcess c({"/bin/sh", "-c", "sleep 100"});
  EXPECT_EQ(c.wait(100ms), -1);
  EXPECT_FALSE(c.running());
}

}  // namespace
