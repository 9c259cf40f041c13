// `uvswarm view`'s HTTP server (src/cli/view.hpp): path sanitization, content types, routing and
// refusals, one live request over loopback, and the command's bad-input errors.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <thread>

#include "cli/view.hpp"
#include "cli_support.hpp"

namespace uvswarm::cli::view {
namespace {

namespace fs = std::filesystem;
using Segs = std::vector<std::string>;

TEST(ViewSanitizePath, CleanPathsGiveTheirSegments) {
  EXPECT_EQ(sanitize_path("/"), Segs{});
  EXPECT_EQ(sanitize_path("/index.html"), Segs{"index.html"});
  EXPECT_EQ(sanitize_path("/src/main.js"), (Segs{"src", "main.js"}));
  EXPECT_EQ(sanitize_path("/src//./main.js"), (Segs{"src", "main.js"}));
  EXPECT_EQ(sanitize_path("/run/world.json?t=1&x=../../etc#frag"), (Segs{"run", "world.json"}));
  EXPECT_EQ(sanitize_path("/a%20b.csv"), Segs{"a b.csv"});
  EXPECT_EQ(sanitize_path("/run%2Fuv.csv"), (Segs{"run", "uv.csv"}));  // an encoded '/' is a separator
  EXPECT_EQ(sanitize_path("/a..b"), Segs{"a..b"});                     // dots inside a name are fine
}

TEST(ViewSanitizePath, RefusesTraversalHiddenFilesAndBadEscapes) {
  for (const char* bad : {"/..", "/../etc/passwd", "/src/../../x", "/%2e%2e/x", "/src/%2E%2E%2Fx", "/a%2f..%2fb",
                          "/.git/config", "/run/.partial", "/a\\b", "/a%5c..%5cb", "/a%00b", "/a%0ab", "/%zz",
                          "/a%2", "/a%", "relative/path", "", "*", "http://example.com/"})
    EXPECT_EQ(sanitize_path(bad), std::nullopt) << bad;
}

TEST(ViewContentType, ByExtensionCaseInsensitive) {
  EXPECT_EQ(content_type("index.html"), "text/html; charset=utf-8");
  EXPECT_EQ(content_type("main.js"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type("three.module.MJS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(content_type("style.css"), "text/css; charset=utf-8");
  EXPECT_EQ(content_type("world.json"), "application/json");
  EXPECT_EQ(content_type("uv.csv"), "text/csv; charset=utf-8");
  EXPECT_EQ(content_type("viewer.PNG"), "image/png");
  EXPECT_EQ(content_type("binary"), "application/octet-stream");
  EXPECT_EQ(content_type("archive.tar.gz"), "application/octet-stream");
}

// A viewer tree, a run directory and a secret file beside them.
struct Tree {
  test::ScratchDir scratch;
  fs::path viewer, run;
  Tree() {
    viewer = scratch.path() / "viewer";
    run = scratch.path() / "run";
    fs::create_directories(viewer / "src");
    fs::create_directories(viewer / "node_modules/three/build");
    fs::create_directories(viewer / "node_modules/playwright-core");
    fs::create_directories(run / "sub");
    write(viewer / "index.html", "<html>viewer</html>");
    write(viewer / "src/main.js", "export {};");
    write(viewer / "node_modules/three/build/three.module.js", "// three");
    write(viewer / "node_modules/playwright-core/index.js", "// not served");
    write(run / "world.json", "{\"cylinders\": []}");
    write(run / "sub/x.csv", "a\n");
    write(scratch.path() / "secret.txt", "secret");
    fs::create_symlink(scratch.path() / "secret.txt", viewer / "link.txt");
    fs::create_symlink(scratch.path() / "secret.txt", run / "link.csv");
  }
  static void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }
  Router router() const { return Router(viewer, run); }
};

TEST(ViewRouter, ServesTheViewerAndTheRunFiles) {
  Tree t;
  const Router r = t.router();
  Response res = r.handle("GET", "/");
  EXPECT_EQ(res.status, 200);
  EXPECT_EQ(res.body, "<html>viewer</html>");
  EXPECT_EQ(res.content_type, "text/html; charset=utf-8");
  res = r.handle("GET", "/src/main.js?v=2");
  EXPECT_EQ(res.status, 200);
  EXPECT_EQ(res.content_type, "text/javascript; charset=utf-8");
  res = r.handle("GET", "/run/world.json");
  EXPECT_EQ(res.status, 200);
  EXPECT_EQ(res.body, "{\"cylinders\": []}");
  EXPECT_EQ(res.content_type, "application/json");
  EXPECT_EQ(r.handle("HEAD", "/node_modules/three/build/three.module.js").status, 200);
}

TEST(ViewRouter, RefusesOrDoesNotFindEverythingElse) {
  Tree t;
  const Router r = t.router();
  EXPECT_EQ(r.handle("GET", "/missing.js").status, 404);
  EXPECT_EQ(r.handle("GET", "/src").status, 404);                       // a directory
  EXPECT_EQ(r.handle("GET", "/run/sub/x.csv").status, 404);             // only files directly in DIR
  EXPECT_EQ(r.handle("GET", "/run").status, 404);
  EXPECT_EQ(r.handle("GET", "/node_modules/playwright-core/index.js").status, 404);  // only three.js
  EXPECT_EQ(r.handle("GET", "/../secret.txt").status, 403);
  EXPECT_EQ(r.handle("GET", "/run/%2e%2e/secret.txt").status, 403);
  EXPECT_EQ(r.handle("GET", "/link.txt").status, 403);                  // a symlink out of the root
  EXPECT_EQ(r.handle("GET", "/run/link.csv").status, 403);
  EXPECT_EQ(r.handle("GET", "/link.txt").body, "forbidden\n");
  EXPECT_EQ(r.handle("POST", "/").status, 405);
  EXPECT_EQ(r.handle("DELETE", "/run/world.json").status, 405);
}

// One raw request over loopback; the whole response.
std::string request(int port, const std::string& text) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(port));
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return "connect failed";
  }
  ::send(fd, text.data(), text.size(), MSG_NOSIGNAL);
  std::string out;
  char buf[4096];
  for (ssize_t k; (k = ::recv(fd, buf, sizeof buf, 0)) > 0;) out.append(buf, static_cast<std::size_t>(k));
  ::close(fd);
  return out;
}

TEST(ViewServer, AnswersOverLoopbackOnAFreePort) {
  Tree t;
  Server server(t.router(), 0);
  ASSERT_GT(server.port(), 0);
  std::atomic<bool> stop{false};
  std::thread th([&] { server.serve(stop); });
  // An idle connection (a browser's preconnect) must not block the others.
  const int idle = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<std::uint16_t>(server.port()));
  ASSERT_EQ(::connect(idle, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);

  const std::string ok = request(server.port(), "GET /run/world.json HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
  EXPECT_EQ(ok.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << ok;
  EXPECT_NE(ok.find("Content-Type: application/json\r\n"), std::string::npos) << ok;
  EXPECT_NE(ok.find("Content-Length: 17\r\n"), std::string::npos) << ok;
  EXPECT_EQ(ok.substr(ok.find("\r\n\r\n") + 4), "{\"cylinders\": []}");

  const std::string head = request(server.port(), "HEAD /run/world.json HTTP/1.1\r\n\r\n");
  EXPECT_EQ(head.rfind("HTTP/1.1 200 OK\r\n", 0), 0u) << head;
  EXPECT_EQ(head.substr(head.find("\r\n\r\n") + 4), "");  // no body

  EXPECT_EQ(request(server.port(), "GET /../secret.txt HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 403 Forbidden\r\n", 0), 0u);
  EXPECT_EQ(request(server.port(), "GET /nothing HTTP/1.1\r\n\r\n").rfind("HTTP/1.1 404 Not Found\r\n", 0), 0u);
  EXPECT_EQ(request(server.port(), "nonsense\r\n\r\n").rfind("HTTP/1.1 400 Bad Request\r\n", 0), 0u);
  ::close(idle);
  stop = true;
  th.join();
}

TEST(ViewServer, ABusyPortIsAnError) {
  Tree t;
  Server first(t.router(), 0);
  EXPECT_THROW(Server(t.router(), first.port()), std::runtime_error);
}

TEST(ViewCommand, BadDirectoriesExit2WithOneLocatedLine) {
  using test_support::run_cli;
  test::ScratchDir dir;
  const std::string missing = (dir.path() / "nope").string();
  auto r = run_cli("view " + test_support::quote(missing), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, missing + ":1:1: no such directory\n");
  EXPECT_EQ(r.out, "");

  const fs::path empty = dir.path() / "empty";
  fs::create_directories(empty);
  r = run_cli("view " + test_support::quote(empty.string()), dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, empty.string() + ":1:1: not a run directory (no world.json; `uvswarm run SCENARIO --out DIR` makes one)\n");

  r = run_cli("view " + test_support::quote(empty.string()) + " --port 70000", dir);
  EXPECT_EQ(r.status, 2);
  r = run_cli("view --help", dir);
  EXPECT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("--port"), std::string::npos);
  EXPECT_NE(r.out.find("docs/viewer.md"), std::string::npos);
}

}  // namespace
}  // namespace uvswarm::cli::view
