#include "uvswarm/world/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

namespace uvswarm::world {

namespace {

std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Levenshtein distance, for "did you mean" hints.
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

YAML::Node load_yaml_file(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path + ":1:1: cannot read the file (" +
                     (std::filesystem::exists(path, ec) ? "not a regular file" : "no such file") + ")");
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsDefined() || root.IsNull()) throw InputError(path + ":1:1: the file is empty");
    return root;
  } catch (const YAML::ParserException& e) {
    throw InputError(path + ":" + std::to_string(e.mark.line + 1) + ":" + std::to_string(e.mark.column + 1) +
                     ": YAML syntax error: " + e.msg);
  } catch (const YAML::BadFile&) {
    throw InputError(path + ":1:1: cannot open the file");
  }
}

void apply_override(YAML::Node& root, const std::string& assignment, YamlSource& source) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError("--set " + assignment + ": expected key=value, e.g. --set swarm.count=5");
  const std::string key = assignment.substr(0, eq);
  const std::string value = assignment.substr(eq + 1);
  std::vector<std::string> parts;
  std::stringstream ss(key);
  for (std::string part; std::getline(ss, part, '.');) {
    if (part.empty()) throw InputError("--set " + assignment + ": empty component in the key '" + key + "'");
    parts.push_back(part);
  }
  YAML::Node value_node;
  try {
    value_node = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + assignment + ": the value is not valid YAML: " + e.msg);
  }
  if (!value_node.IsScalar() && !value_node.IsSequence() && !value_node.IsNull())
    throw InputError("--set " + assignment + ": the value must be a scalar or a list");
  if (!root.IsMap()) throw InputError("--set " + assignment + ": the scenario is not a map of key: value");
  YAML::Node cur;
  cur.reset(root);
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!cur.IsMap()) throw InputError("--set " + assignment + ": '" + parts[i - 1] + "' is not a map");
    YAML::Node next = cur[parts[i]];
    if (!next.IsDefined() || next.IsNull()) {
      cur[parts[i]] = YAML::Node(YAML::NodeType::Map);
      next = cur[parts[i]];
    }
    YAML::Node tmp;
    tmp.reset(next);
    cur.reset(tmp);
  }
  if (!cur.IsMap())
    throw InputError("--set " + assignment + ": the key before '" + parts.back() + "' is not a map");
  cur[parts.back()] = value_node;
  source.overrides[key] = assignment;
}

MapReader::MapReader(const YAML::Node& node, std::string path, std::shared_ptr<const YamlSource> source)
    : path_(std::move(path)), source_(std::move(source)) {
  node_.reset(node);
  if (!node_.IsMap()) {
    const std::string what = path_.empty() ? "the scenario" : "'" + path_ + "'";
    throw InputError(where(node_, path_) + ": " + what + " must be a map of key: value");
  }
}

bool MapReader::has(const std::string& key) const {
  const YAML::Node n = node_[key];
  return n.IsDefined() && !n.IsNull();
}

bool MapReader::is_list(const std::string& key) const {
  const YAML::Node n = node_[key];
  return n.IsDefined() && n.IsSequence();
}

std::string MapReader::where(const YAML::Node& node, const std::string& key_path) const {
  // A value set on the command line is reported as the override that set it (or its parent's).
  for (std::string k = key_path; !k.empty();) {
    auto it = source_->overrides.find(k);
    if (it != source_->overrides.end()) return "--set " + it->second;
    const auto dot = k.rfind('.');
    if (dot == std::string::npos) break;
    k = k.substr(0, dot);
  }
  const YAML::Mark m = node.Mark();
  if (m.is_null()) {
    // Not from the file: a map an override created on its way (--set a.b.c=1 made 'a.b').
    for (const auto& [k, assignment] : source_->overrides)
      if (k.rfind(key_path + ".", 0) == 0) return "--set " + assignment;
    return source_->file + ":1:1";
  }
  return source_->file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

void MapReader::fail(const std::string& key, const std::string& message) const {
  if (key.empty()) throw InputError(where(node_, path_) + ": " + message);
  const YAML::Node n = node_[key];
  throw InputError(where(n.IsDefined() ? n : node_, dotted(key)) + ": " + message);
}

YAML::Node MapReader::get(const std::string& key) {
  read_.push_back(key);
  return node_[key];
}

double MapReader::to_number(const YAML::Node& n, const std::string& key) const {
  double v = 0;
  if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v))
    fail(key, "'" + dotted(key) + "' must be a finite number" +
                  (n.IsScalar() ? ", got '" + n.Scalar() + "'" : std::string()));
  return v;
}

std::optional<double> MapReader::optional_number(const std::string& key, double min, double max,
                                                 bool min_exclusive) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  const double v = to_number(n, key);
  if (v < min || (min_exclusive && v == min) || v > max) {
    std::string range;
    if (std::isfinite(min) && std::isfinite(max))
      range = (min_exclusive ? "in (" : "in [") + format_number(min) + ", " + format_number(max) + "]";
    else if (std::isfinite(min))
      range = (min_exclusive ? "> " : ">= ") + format_number(min);
    else
      range = "<= " + format_number(max);
    fail(key, "'" + dotted(key) + "' must be " + range + ", got " + format_number(v));
  }
  return v;
}

double MapReader::number(const std::string& key, double fallback, double min, double max, bool min_exclusive) {
  return optional_number(key, min, max, min_exclusive).value_or(fallback);
}

int MapReader::integer(const std::string& key, int fallback, int min, int max) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  long long v = 0;
  if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v))
    fail(key, "'" + dotted(key) + "' must be an integer" + (n.IsScalar() ? ", got '" + n.Scalar() + "'" : ""));
  if (v < min || v > max)
    fail(key, "'" + dotted(key) + "' must be in [" + std::to_string(min) + ", " + std::to_string(max) +
                  "], got " + std::to_string(v));
  return static_cast<int>(v);
}

bool MapReader::boolean(const std::string& key, bool fallback) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  bool v = false;
  if (!n.IsScalar() || !YAML::convert<bool>::decode(n, v))
    fail(key, "'" + dotted(key) + "' must be true or false");
  return v;
}

std::string MapReader::text(const std::string& key, const std::string& fallback) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsScalar()) fail(key, "'" + dotted(key) + "' must be a string");
  return n.Scalar();
}

std::string MapReader::choice(const std::string& key, const std::string& fallback,
                              std::initializer_list<const char*> choices) {
  const std::string v = text(key, fallback);
  std::string list;
  for (const char* c : choices) {
    if (v == c) return v;
    list += (list.empty() ? "" : ", ") + std::string(c);
  }
  fail(key, "'" + dotted(key) + "' must be one of " + list + ", got '" + v + "'");
}

geometry::Vec3 MapReader::vec3(const std::string& key, const geometry::Vec3& fallback) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsSequence() || n.size() != 3) fail(key, "'" + dotted(key) + "' must be a list [x, y, z]");
  return {to_number(n[0], key), to_number(n[1], key), to_number(n[2], key)};
}

geometry::Vec2 MapReader::vec2(const std::string& key, const geometry::Vec2& fallback) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  if (!n.IsSequence() || n.size() != 2) fail(key, "'" + dotted(key) + "' must be a list [x, y]");
  return {to_number(n[0], key), to_number(n[1], key)};
}

std::vector<geometry::Vec3> MapReader::vec3_list(const std::string& key) {
  const YAML::Node n = get(key);
  std::vector<geometry::Vec3> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) fail(key, "'" + dotted(key) + "' must be a list of [x, y, z]");
  for (const YAML::Node& item : n) {
    if (!item.IsSequence() || item.size() != 3)
      throw InputError(where(item, dotted(key)) + ": each item of '" + dotted(key) + "' must be [x, y, z]");
    geometry::Vec3 v;
    for (int i = 0; i < 3; ++i) {
      double x = 0;
      if (!item[i].IsScalar() || !YAML::convert<double>::decode(item[i], x) || !std::isfinite(x))
        throw InputError(where(item[i], dotted(key)) + ": '" + dotted(key) + "' holds a non-number");
      v[i] = x;
    }
    out.push_back(v);
  }
  return out;
}

MapReader::Range MapReader::range(const std::string& key, Range fallback, double min, double max, bool min_exclusive,
                                  bool integer) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  const std::string what = "'" + dotted(key) + "'";
  const std::string bounds = (min_exclusive ? "(" : "[") + format_number(min) + ", " + format_number(max) + "]";
  const auto check = [&](const YAML::Node& item) {
    const double v = to_number(item, key);
    if ((min_exclusive ? v <= min : v < min) || v > max)
      throw InputError(where(item, dotted(key)) + ": " + what + " must be in " + bounds + ", got " + format_number(v));
    if (integer && v != std::floor(v))
      throw InputError(where(item, dotted(key)) + ": " + what + " must be a whole number, got " + format_number(v));
    return v;
  };
  if (n.IsScalar()) {
    const double v = check(n);
    return {v, v};
  }
  if (!n.IsSequence() || n.size() != 2) fail(key, what + " must be a number or a range [min, max]");
  const Range r{check(n[0]), check(n[1])};
  if (r.lo > r.hi)
    fail(key, what + ": the range's min " + format_number(r.lo) + " is larger than its max " + format_number(r.hi));
  return r;
}

std::optional<MapReader> MapReader::map(const std::string& key) {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  if (!n.IsMap()) fail(key, "'" + dotted(key) + "' must be a map of key: value");
  return MapReader(n, dotted(key), source_);
}

std::vector<MapReader> MapReader::map_list(const std::string& key) {
  const YAML::Node n = get(key);
  std::vector<MapReader> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) fail(key, "'" + dotted(key) + "' must be a list");
  for (std::size_t i = 0; i < n.size(); ++i) out.emplace_back(n[i], dotted(key) + "." + std::to_string(i), source_);
  return out;
}

void MapReader::finish() const {
  // YAML forbids a key twice in one map; yaml-cpp accepts it and would silently use one of them.
  std::vector<std::pair<std::string, YAML::Mark>> seen;
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    for (const auto& [k, first] : seen)
      if (k == key) {
        const YAML::Mark m = kv.first.Mark();
        throw InputError(source_->file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1) +
                         ": duplicate key '" + dotted(key) + "' (first at line " + std::to_string(first.line + 1) +
                         ")");
      }
    seen.emplace_back(key, kv.first.Mark());
  }
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    if (std::find(read_.begin(), read_.end(), key) != read_.end()) continue;
    std::string hint;
    std::size_t best = 3;
    for (const std::string& known : read_) {
      const std::size_t d = edit_distance(key, known);
      if (d < best) { best = d; hint = known; }
    }
    throw InputError(where(kv.first, dotted(key)) + ": unknown key '" + dotted(key) + "'" +
                     (hint.empty() ? "" : " (did you mean '" + dotted(hint) + "'?)"));
  }
}

}  // namespace uvswarm::world
