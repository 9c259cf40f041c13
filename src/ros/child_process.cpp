#include "child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <deque>
#include <fstream>
#include <stdexcept>
#include <thread>
#include <utility>

#include "uvswarm/geometry/check.hpp"

namespace uvswarm::ros1 {

namespace {

int exit_code(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status); }

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, std::string log_path) : log_path_(std::move(log_path)) {
  UVSWARM_CHECK(!argv.empty(), "a child process needs a program");
  // Everything the child uses is prepared before fork: only async-signal-safe calls after it.
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_ = fork();
  if (pid_ < 0) throw std::runtime_error("fork: cannot start " + argv.front());
  if (pid_ == 0) {
    // Its own group (stopped as one), SIGTERM when the parent dies, output to the log.
    setpgid(0, 0);
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    const int fd = open(log_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      dup2(fd, 1);
      dup2(fd, 2);
      close(fd);
    }
    execvp(args[0], args.data());
    std::perror(args[0]);
    _exit(127);
  }
  // The parent sets the group too: a stop() right after fork must not miss it.
  setpgid(pid_, pid_);
}

bool ChildProcess::running() {
  if (pid_ <= 0) return false;
  if (waitpid(pid_, nullptr, WNOHANG) == 0) return true;
  pid_ = -1;
  return false;
}

int ChildProcess::wait(std::chrono::milliseconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (pid_ > 0) {
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return exit_code(status);
    }
    if (std::chrono::steady_clock::now() >= end) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  stop();
  return -1;
}

void ChildProcess::stop() {
  if (pid_ <= 0) return;
  kill(-pid_, SIGINT);
  for (int i = 0; i < 100 && waitpid(pid_, nullptr, WNOHANG) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(30));
  kill(-pid_, SIGKILL);  // The whole group, also what it started and left behind.
  waitpid(pid_, nullptr, 0);
  pid_ = -1;
}

std::string ChildProcess::log_tail(int lines) const {
  std::ifstream f(log_path_);
  std::deque<std::string> last;
  for (std::string l; std::getline(f, l);) {
    last.push_back(l);
    if (static_cast<int>(last.size()) > lines) last.pop_front();
  }
  std::string out = log_path_;
  for (const auto& l : last) out += "\n  | " + l;
  return out;
}

}  // namespace uvswarm::ros1
