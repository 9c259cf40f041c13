// A process that uvswarm's ROS side starts (roscore, a node) and owns: `uvswarm run --sil ros1`
// and the node tests use it. Plain POSIX, no ROS header.
#pragma once

#include <chrono>
#include <string>
#include <sys/types.h>
#include <vector>

namespace uvswarm::ros1 {

/// A child process in its own process group, its stdout and stderr written to `log_path`.
/// Stopped with this object: SIGINT to the group, then (after 3 s) SIGKILL to the group, so a
/// roscore's rosmaster and rosout go too. The kernel sends it SIGTERM if the parent dies first.
/// `argv[0]` is looked up on PATH when it holds no '/'; a program that cannot be started exits 127
/// with the reason in the log.
class ChildProcess {
 public:
  /// Precondition: argv is not empty. Throws std::runtime_error when fork fails.
  explicit ChildProcess(const std::vector<std::string>& argv, std::string log_path = "/dev/null");
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  ~ChildProcess() { stop(); }

  /// True until it exited (or was stopped).
  bool running();
  /// Waits at most `timeout` for it to exit: its exit code (128 + N after signal N), or -1 when it
  /// was still running (it is then stopped).
  int wait(std::chrono::milliseconds timeout);
  /// SIGINT, then SIGKILL, to its group; returns once it is reaped. Idempotent.
  void stop();
  /// Its process id (also its group's), or -1 once it exited or was stopped.
  pid_t pid() const { return pid_; }
  /// The log's path and its last `lines` lines ("\n  | " before each), for an error message.
  std::string log_tail(int lines = 5) const;

 private:
  std::string log_path_;
  pid_t pid_ = -1;
};

}  // namespace uvswarm::ros1
