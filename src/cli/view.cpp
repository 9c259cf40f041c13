#include "view.hpp"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "uvswarm/world/yaml_reader.hpp"

#ifndef UVSWARM_VIEWER_DIR_DEFAULT
#define UVSWARM_VIEWER_DIR_DEFAULT "viewer"
#endif

namespace uvswarm::cli::view {

namespace fs = std::filesystem;

namespace {

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

// True when `p` (an existing path) is `root` or inside it, both resolved through symlinks.
bool inside(const fs::path& root, const fs::path& p) {
  std::error_code ec;
  const fs::path r = fs::canonical(root, ec);
  if (ec) return false;
  const fs::path c = fs::canonical(p, ec);
  if (ec) return false;
  auto ri = r.begin(), ci = c.begin();
  for (; ri != r.end(); ++ri, ++ci)
    if (ci == c.end() || *ri != *ci) return false;
  return true;
}

std::string read_whole(const fs::path& p, bool& ok) {
  std::ifstream f(p, std::ios::binary);
  std::ostringstream os;
  os << f.rdbuf();
  ok = static_cast<bool>(f) || f.eof();
  return os.str();
}

const char* reason(int status) {
  switch (status) {
    case 200: return "OK";
    case 400: return "Bad Request";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    default: return "Internal Server Error";
  }
}

bool send_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t k = ::send(fd, data, n, MSG_NOSIGNAL);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) return false;
    data += k;
    n -= static_cast<std::size_t>(k);
  }
  return true;
}

void set_timeout(int fd, int option, int seconds) {
  timeval tv{};
  tv.tv_sec = seconds;
  ::setsockopt(fd, SOL_SOCKET, option, &tv, sizeof tv);
}

// Reads one request's head, answers it, closes the connection.
void answer(int fd, const Router& router) {
  set_timeout(fd, SO_RCVTIMEO, 5);
  set_timeout(fd, SO_SNDTIMEO, 20);
  std::string head;
  char buf[4096];
  while (head.find("\r\n\r\n") == std::string::npos && head.size() < 16384) {
    const ssize_t k = ::recv(fd, buf, sizeof buf, 0);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) break;
    head.append(buf, static_cast<std::size_t>(k));
  }
  Response r;
  std::string method;
  const auto eol = head.find("\r\n");
  const std::string line = head.substr(0, eol == std::string::npos ? head.size() : eol);
  const auto sp1 = line.find(' '), sp2 = sp1 == std::string::npos ? sp1 : line.find(' ', sp1 + 1);
  if (eol == std::string::npos || sp1 == std::string::npos || sp2 == std::string::npos ||
      line.compare(sp2 + 1, 5, "HTTP/") != 0) {
    r = Response{400, "text/plain; charset=utf-8", "bad request\n"};
  } else {
    method = line.substr(0, sp1);
    r = router.handle(method, std::string_view(line).substr(sp1 + 1, sp2 - sp1 - 1));
  }
  std::string out = "HTTP/1.1 " + std::to_string(r.status) + " " + reason(r.status) + "\r\n";
  out.append("Content-Type: ").append(r.content_type).append("\r\n");
  out.append("Content-Length: ").append(std::to_string(r.body.size())).append("\r\n");
  if (r.status == 405) out.append("Allow: GET, HEAD\r\n");
  out.append("Cache-Control: no-cache\r\nX-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\n");
  if (send_all(fd, out.data(), out.size()) && method != "HEAD") send_all(fd, r.body.data(), r.body.size());
  ::shutdown(fd, SHUT_WR);
  ::close(fd);
}

}  // namespace

std::optional<std::vector<std::string>> sanitize_path(std::string_view target) {
  const auto cut = target.find_first_of("?#");
  if (cut != std::string_view::npos) target = target.substr(0, cut);
  if (target.empty() || target.front() != '/') return std::nullopt;
  std::string decoded;
  for (std::size_t i = 0; i < target.size(); ++i) {
    if (target[i] != '%') {
      decoded.push_back(target[i]);
      continue;
    }
    if (i + 2 >= target.size()) return std::nullopt;
    const int hi = hex_value(target[i + 1]), lo = hex_value(target[i + 2]);
    if (hi < 0 || lo < 0) return std::nullopt;
    decoded.push_back(static_cast<char>(hi * 16 + lo));
    i += 2;
  }
  std::vector<std::string> segments;
  std::size_t start = 0;
  while (start <= decoded.size()) {
    auto end = decoded.find('/', start);
    if (end == std::string::npos) end = decoded.size();
    const std::string seg = decoded.substr(start, end - start);
    start = end + 1;
    if (seg.empty() || seg == ".") continue;
    if (seg.front() == '.') return std::nullopt;  // "..", and hidden files (.git, .partial-...)
    for (char c : seg)
      if (c == '\\' || static_cast<unsigned char>(c) < 0x20 || c == 0x7f) return std::nullopt;
    segments.push_back(seg);
  }
  return segments;
}

std::string_view content_type(std::string_view name) {
  const auto dot = name.rfind('.');
  std::string ext = dot == std::string_view::npos ? std::string() : std::string(name.substr(dot + 1));
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json" || ext == "map") return "application/json";
  if (ext == "csv") return "text/csv; charset=utf-8";
  if (ext == "txt" || ext == "md") return "text/plain; charset=utf-8";
  if (ext == "png") return "image/png";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "ico") return "image/x-icon";
  return "application/octet-stream";
}

fs::path viewer_dir() {
  const char* env = std::getenv("UVSWARM_VIEWER_DIR");
  if (env != nullptr && *env != '\0') return fs::path(env);
  return fs::path(UVSWARM_VIEWER_DIR_DEFAULT);
}

Router::Router(fs::path viewer_root, fs::path run_root)
    : viewer_root_(std::move(viewer_root)), run_root_(std::move(run_root)) {}

std::optional<fs::path> Router::resolve(std::string_view target, bool* refused) const {
  if (refused) *refused = false;
  const auto segs = sanitize_path(target);
  if (!segs) {
    if (refused) *refused = true;
    return std::nullopt;
  }
  const fs::path* root = &viewer_root_;
  fs::path p;
  if (segs->empty()) {
    p = viewer_root_ / "index.html";
  } else if ((*segs)[0] == "run") {
    if (segs->size() != 2) return std::nullopt;  // only the files directly in the run directory
    root = &run_root_;
    p = run_root_ / (*segs)[1];
  } else {
    if ((*segs)[0] == "node_modules" && (segs->size() < 2 || (*segs)[1] != "three")) return std::nullopt;
    p = viewer_root_;
    for (const auto& s : *segs) p /= s;
  }
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) return std::nullopt;
  if (!inside(*root, p)) {  // a symlink out of the root
    if (refused) *refused = true;
    return std::nullopt;
  }
  return p;
}

Response Router::handle(std::string_view method, std::string_view target) const {
  if (method != "GET" && method != "HEAD") return {405, "text/plain; charset=utf-8", "only GET and HEAD\n"};
  bool refused = false;
  const auto p = resolve(target, &refused);
  if (refused) return {403, "text/plain; charset=utf-8", "forbidden\n"};
  if (!p) return {404, "text/plain; charset=utf-8", "not found\n"};
  bool ok = false;
  std::string body = read_whole(*p, ok);
  if (!ok) return {404, "text/plain; charset=utf-8", "cannot read\n"};
  return {200, std::string(content_type(p->filename().string())), std::move(body)};
}

Server::Server(Router router, int port) : router_(std::move(router)) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(std::string("cannot open a socket: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::bind(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd_, 64) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("cannot listen on 127.0.0.1:" + std::to_string(port) + ": " + err);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
}

Server::~Server() {
  if (fd_ >= 0) ::close(fd_);
}

void Server::serve(const std::atomic<bool>& stop) {
  // One thread per connection, so that an idle connection (a browser's preconnect) never blocks
  // the others; they end within their socket timeouts. serve() waits for them before returning.
  std::atomic<int> active{0};
  while (!stop) {
    pollfd pfd{fd_, POLLIN, 0};
    const int ready = ::poll(&pfd, 1, 200);
    if (ready <= 0) continue;  // timeout, or EINTR (Ctrl-C): check `stop`
    const int c = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
    if (c < 0) continue;
    ++active;
    std::thread([c, this, &active] {
      answer(c, router_);
      --active;
    }).detach();
  }
  while (active > 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
}

void check_run_dir(const std::string& dir) {
  std::error_code ec;
  const std::string where = dir + ":1:1: ";
  if (!fs::exists(dir, ec)) throw world::InputError(where + "no such directory");
  if (!fs::is_directory(dir, ec)) throw world::InputError(where + "not a directory");
  for (const char* f : {"world.json", "trajectories.csv"})
    if (!fs::is_regular_file(fs::path(dir) / f, ec))
      throw world::InputError(where + "not a run directory (no " + f + "; `uvswarm run SCENARIO --out DIR` makes one)");
}

void add_view_command(CLI::App& app, ViewOptions& o) {
  o.command = app.add_subcommand("view", "Replay a run in the browser: serve the 3D viewer and DIR on 127.0.0.1; "
                                         "print the address.");
  o.command->add_option("dir", o.dir, "Run directory (written by `uvswarm run ... --out DIR`)")->required();
  o.command->add_option("--port", o.port, "TCP port on 127.0.0.1 (default 8765; 0: any free port, printed)")
      ->check(CLI::Range(0, 65535));
  o.command->footer(
      "\nPrints http://127.0.0.1:PORT/ on stdout, then serves until Ctrl-C (exit 0). Open the address in a\n"
      "browser: the world, the UAVs and their trails in 3D with a time slider; click a UAV for its UV\n"
      "camera views and its estimated neighbors against the truth (docs/viewer.md). Only 127.0.0.1 is\n"
      "served, nothing is fetched from the internet. The viewer's files: the source tree's viewer/ with\n"
      "three.js installed by `npm ci --prefix viewer` (make build does it), or $UVSWARM_VIEWER_DIR.\n"
      "Not a run directory (no world.json or trajectories.csv): exit 2 with \"DIR:1:1: message\".");
}

int cmd_view(const std::string& dir, int port, const std::atomic<bool>& stop) {
  check_run_dir(dir);
  const fs::path viewer = viewer_dir();
  for (const char* f : {"index.html", "node_modules/three/build/three.module.js"}) {
    std::error_code ec;
    if (!fs::is_regular_file(viewer / f, ec))
      throw std::runtime_error("the viewer's files are incomplete: no " + (viewer / f).string() +
                               " (three.js: `npm ci --prefix viewer`, or `make build`; another copy: set UVSWARM_VIEWER_DIR)");
  }
  Server server(Router(viewer, dir), port);
  std::printf("http://127.0.0.1:%d/\n", server.port());
  std::fflush(stdout);
  std::fprintf(stderr, "uvswarm view: serving %s on 127.0.0.1 only; Ctrl-C stops\n", dir.c_str());
  server.serve(stop);
  return 0;
}

}  // namespace uvswarm::cli::view
