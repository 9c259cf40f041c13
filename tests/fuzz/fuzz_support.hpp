// Shared by the fuzz targets (docs/fuzzing.md): the file loaders read paths, so a target writes its
// input into a file of its own temporary directory first. Every target catches only the documented
// errors (world::InputError for a bad file): any other exception escapes, std::terminate aborts, and
// libFuzzer reports a crash and keeps the input.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace uvswarm::fuzz {

/// A directory of this process's own under $TMPDIR (or /tmp), made once, removed at exit.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string pattern = std::string(tmp != nullptr && *tmp != '\0' ? tmp : "/tmp") + "/uvswarm-fuzz-XXXXXX";
    if (mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch_dir(), ec);
    });
    return std::filesystem::path(pattern);
  }();
  return dir;
}

/// Writes `bytes` to `name` in the scratch directory (replacing it) and returns its path.
inline std::string write_input(std::string_view bytes, const std::string& name) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path.string();
}

/// Splits off the leading lines "--set key=value" of `text` (the command line's overrides) and
/// returns them; `text` keeps the rest (the file).
inline std::vector<std::string> take_set_lines(std::string_view& text) {
  std::vector<std::string> sets;
  constexpr std::string_view kSet = "--set ";
  while (text.substr(0, kSet.size()) == kSet) {
    const std::size_t eol = text.find('\n');
    const std::string_view line = text.substr(kSet.size(), eol == std::string_view::npos ? text.npos : eol - kSet.size());
    sets.emplace_back(line);
    text.remove_prefix(eol == std::string_view::npos ? text.size() : eol + 1);
  }
  return sets;
}

}  // namespace uvswarm::fuzz
