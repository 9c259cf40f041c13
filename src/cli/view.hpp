// `uvswarm view DIR`: serves the replay viewer (viewer/) and one run directory on 127.0.0.1
// (docs/viewer.md). A tiny static HTTP/1.1 server on POSIX sockets: GET and HEAD only, one response
// per connection (Connection: close), one short-lived thread per connection, loopback only.
//
// URL layout:
//   /                      viewer/index.html
//   /run/NAME              DIR/NAME (regular files directly in DIR: summary.json, world.json, *.csv)
//   /node_modules/three/…  viewer/node_modules/three/… (the three.js ES module; nothing else of node_modules)
//   /PATH                  viewer/PATH
// A path is refused (403) when, after percent-decoding, a segment is "..", starts with "." or holds a
// backslash or a NUL, and when the file it names resolves (symlinks followed) outside its root.
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace uvswarm::cli::view {

/// The request target's path as clean segments: query and fragment dropped, percent-escapes decoded,
/// empty and "." segments skipped. nullopt (refused) for a target not starting with '/', a bad
/// escape, a ".." segment, a segment starting with '.', or a backslash, NUL or control character.
/// "/" gives no segments.
std::optional<std::vector<std::string>> sanitize_path(std::string_view target);

/// Content-Type for a file name, by extension (case-insensitive); application/octet-stream otherwise.
std::string_view content_type(std::string_view name);

/// Where the viewer's files are: $UVSWARM_VIEWER_DIR if set and non-empty, else the source tree's
/// viewer/ (compiled in by CMake).
std::filesystem::path viewer_dir();

/// What the server answers for one request.
struct Response {
  int status = 404;                 ///< 200, 403, 404, 405 or 400.
  std::string content_type;         ///< Of the body.
  std::string body;                 ///< File contents, or a one-line error text.
};

/// Maps URLs to the files of the viewer and of one run directory (layout above).
class Router {
 public:
  Router(std::filesystem::path viewer_root, std::filesystem::path run_root);
  /// The response to `method target` (e.g. "GET", "/run/world.json"). HEAD answers like GET (the
  /// server drops the body).
  Response handle(std::string_view method, std::string_view target) const;
  /// The file a URL maps to (existing regular file inside its root), or nullopt (refused/not found),
  /// with `refused` set when the path itself was refused.
  std::optional<std::filesystem::path> resolve(std::string_view target, bool* refused = nullptr) const;

 private:
  std::filesystem::path viewer_root_, run_root_;
};

/// A listening socket on 127.0.0.1 serving a Router until `stop` becomes true.
class Server {
 public:
  /// Binds 127.0.0.1:port (0: any free port); throws std::runtime_error when it cannot.
  Server(Router router, int port);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;
  int port() const { return port_; }
  /// Accepts and answers connections until `stop` (checked at least every 0.2 s).
  void serve(const std::atomic<bool>& stop);

 private:
  Router router_;
  int fd_ = -1;
  int port_ = 0;
};

/// Throws world::InputError "DIR:1:1: ..." unless `dir` is a run directory (holds world.json and
/// trajectories.csv).
void check_run_dir(const std::string& dir);

/// The command line of `uvswarm view`.
struct ViewOptions {
  CLI::App* command = nullptr;  ///< The subcommand (set by add_view_command).
  std::string dir;              ///< The run directory.
  int port = 8765;              ///< 0: any free port.
};

/// Adds `view DIR [--port N]` to `app`.
void add_view_command(CLI::App& app, ViewOptions& options);

/// The whole command: checks DIR and the viewer's files, prints "http://127.0.0.1:PORT/" (flushed),
/// serves until `stop`. Returns the exit status.
int cmd_view(const std::string& dir, int port, const std::atomic<bool>& stop);

}  // namespace uvswarm::cli::view
