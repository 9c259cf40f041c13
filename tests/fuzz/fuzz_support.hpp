// Shared by the fuzz targets (docs/fuzzing.md): the file loaders read paths, so a target writes its
// input into a file of its own temporary directory first. Every target catches only the documented
// errors (world::InputError for a bad file): any other exception escapes, std::terminate aborts, and
// libFuzzer reports a crash and keeps the input.
#pragma once

#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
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

// The scale caps of the loader targets. A scenario's cost grows with the world it asks for, by design:
// the forest throws 200 darts per trunk asked for and the start region 2000 per UAV, all of them when
// the region is full (docs/fuzzing.md, "The scale caps"). Those budgets are the product's and stay;
// these targets fuzz parsing, checking and placement at a scale whose worst case stays under libFuzzer's
// 1 s per input in the instrumented build, and skip inputs that ask for more.
inline constexpr double kMaxFuzzTrunks = 1000;  // 200 000 darts
inline constexpr double kMaxFuzzUavs = 20;      // 50 000 darts

/// A number at `node` if it is one, else `fallback` (the loader reports what is wrong with it).
inline double number_or(const YAML::Node& node, double fallback) {
  try {
    return node && node.IsScalar() ? node.as<double>() : fallback;
  } catch (const YAML::Exception&) {
    return fallback;
  }
}

/// True when a scenario tree asks for more UAVs or trunks than the caps.
inline bool over_scale_caps(const YAML::Node& root) {
  try {
    if (!root.IsMap()) return false;
    const YAML::Node swarm = root["swarm"];
    if (swarm && swarm.IsMap()) {
      if (number_or(swarm["count"], 0) > kMaxFuzzUavs) return true;
      const YAML::Node start = swarm["start"];
      if (start && start.IsMap() && start["positions"] && start["positions"].IsSequence() &&
          static_cast<double>(start["positions"].size()) > kMaxFuzzUavs)
        return true;
    }
    const YAML::Node world = root["world"];
    if (world && world.IsMap() && world["forest"] && world["forest"].IsMap()) {
      const YAML::Node f = world["forest"];
      const auto xy = [&](const char* key, int i, double fallback) {
        const YAML::Node v = f[key];
        return v && v.IsSequence() && v.size() == 2 ? number_or(v[i], fallback) : fallback;
      };
      // The loader's defaults where a key is missing (world::ForestSpec: 10 m x 10 m at 0.05 / m^2).
      const double area = (xy("max", 0, 10) - xy("min", 0, 0)) * (xy("max", 1, 10) - xy("min", 1, 0));
      if (!(std::abs(number_or(f["density"], 0.05) * area) <= kMaxFuzzTrunks)) return true;
    }
  } catch (const YAML::Exception&) {
  }
  return false;
}

}  // namespace uvswarm::fuzz
