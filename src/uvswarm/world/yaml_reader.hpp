// Strict reading of YAML input files: every value is checked, every unknown key is an error,
// and every error names the place (file:line:col) and what was expected.
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "uvswarm/geometry/types.hpp"

namespace uvswarm::world {

/// Bad user input: a scenario file, an override, a command-line value.
/// what() is one line: "file:line:col: message" (or "--set key=value: message").
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& located_message) : std::runtime_error(located_message) {}
};

/// Where values came from: the file, and the `--set` overrides applied on top of it.
struct YamlSource {
  std::string file;                               ///< Path as given by the user.
  std::map<std::string, std::string> overrides;   ///< Dotted key -> "key=value" as typed.
};

/// Loads `path` as YAML; throws InputError for a missing file or a syntax error.
YAML::Node load_yaml_file(const std::string& path);

/// Applies one "dotted.key=value" override to the tree (creating maps on the way), recording it
/// in `source` so later errors about that key name the override. Throws InputError when the
/// text is not key=value or a key on the way is not a map.
void apply_override(YAML::Node& root, const std::string& assignment, YamlSource& source);

/// Reads one YAML map. Every key must be read (or explicitly skipped) before `finish()`, which
/// throws for the first unknown key, with a suggestion when one is close.
class MapReader {
 public:
  /// `node` must be a map (else InputError at its place); `path` is its dotted key ("" for root).
  MapReader(const YAML::Node& node, std::string path, std::shared_ptr<const YamlSource> source);

  bool has(const std::string& key) const;
  /// True when `key` is present and its value is a list.
  bool is_list(const std::string& key) const;
  /// True when `key`'s value came from a --set override rather than the file.
  bool overridden(const std::string& key) const { return source_->overrides.count(dotted(key)) > 0; }
  const std::string& path() const { return path_; }

  double number(const std::string& key, double fallback, double min = -kInf, double max = kInf,
                bool min_exclusive = false);
  std::optional<double> optional_number(const std::string& key, double min = -kInf, double max = kInf,
                                        bool min_exclusive = false);
  int integer(const std::string& key, int fallback, int min, int max);
  bool boolean(const std::string& key, bool fallback);
  std::string text(const std::string& key, const std::string& fallback);
  /// A string that must be one of `choices`.
  std::string choice(const std::string& key, const std::string& fallback,
                     std::initializer_list<const char*> choices);
  geometry::Vec3 vec3(const std::string& key, const geometry::Vec3& fallback);
  geometry::Vec2 vec2(const std::string& key, const geometry::Vec2& fallback);
  /// A list of [x, y, z] triples.
  std::vector<geometry::Vec3> vec3_list(const std::string& key);

  /// A value that is one number (lo = hi) or a range [lo, hi] with lo <= hi, both within
  /// [min, max] (min excluded when `min_exclusive`); whole numbers only when `integer`.
  struct Range { double lo = 0.0, hi = 0.0; };
  Range range(const std::string& key, Range fallback, double min, double max, bool min_exclusive = false,
              bool integer = false);

  /// A nested map (must be present when `required`; an empty reader otherwise).
  std::optional<MapReader> map(const std::string& key);
  /// Items of a list of maps.
  std::vector<MapReader> map_list(const std::string& key);

  /// Throws InputError at `key` (or at this map when key is empty).
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  /// Throws for the first key that was never read.
  void finish() const;

  static constexpr double kInf = std::numeric_limits<double>::infinity();

 private:
  YAML::Node get(const std::string& key);
  std::string where(const YAML::Node& node, const std::string& dotted) const;
  std::string dotted(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  double to_number(const YAML::Node& node, const std::string& key) const;

  YAML::Node node_;
  std::string path_;
  std::shared_ptr<const YamlSource> source_;
  std::vector<std::string> read_;
};

}  // namespace uvswarm::world
