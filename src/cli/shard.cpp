#include "shard.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "output_dir.hpp"
#include "uvswarm/sim/recorder.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::cli {

namespace fs = std::filesystem;
using json = nlohmann::ordered_json;
using world::InputError;

namespace {
constexpr int kShardFormat = 1;  // shard.json's layout; merge refuses any other.

std::size_t to_size(const std::string& t, bool& ok) {
  std::size_t used = 0;
  unsigned long long v = 0;
  try { v = std::stoull(t, &used); } catch (const std::exception&) { used = 0; }
  ok = used == t.size() && !t.empty() && t[0] != '-' && t[0] != '+';
  return static_cast<std::size_t>(v);
}

std::string run_name(std::size_t k) {
  char name[24];
  std::snprintf(name, sizeof name, "%03zu", k);
  return name;
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  f.close();
  if (!f) throw std::runtime_error(path + ": cannot write the file");
}

// A shard's record, read and checked for the fields merge uses.
struct Part {
  std::string dir;
  json rec;
  std::size_t index = 0, count = 0, runs = 0;
};

Part read_part(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw InputError("merge: " + dir + ": no such directory");
  const std::string path = (fs::path(dir) / "shard.json").string();
  if (!fs::exists(path, ec))
    throw InputError("merge: " + dir + ": not a shard (no shard.json): give the --out directories of sweep or campaign runs with --shard I/N");
  Part p{dir, {}, 0, 0, 0};
  std::ifstream f(path);
  try {
    p.rec = json::parse(f);
    if (p.rec.at("format").get<int>() != kShardFormat) throw std::runtime_error("format");
    p.index = p.rec.at("shard").at("index").get<std::size_t>();
    p.count = p.rec.at("shard").at("count").get<std::size_t>();
    p.runs = p.rec.at("runs").get<std::size_t>();
    const std::string command = p.rec.at("command").get<std::string>();
    if (command != "sweep" && command != "campaign") throw std::runtime_error("command");
    for (const auto& row : p.rec.at("rows")) {
      row.at("index").get<std::size_t>();
      row.at("lead").get<std::vector<std::string>>();
      for (const auto& kv : row.at("fields")) kv.get<std::pair<std::string, std::string>>();
    }
    p.rec.at("header").get<std::vector<std::string>>();
    p.rec.at("kept").get<std::vector<std::size_t>>();
    p.rec.at("identity");
    if (p.count == 0 || p.index >= p.count) throw std::runtime_error("shard");
  } catch (const std::exception&) {
    throw InputError(path + ":1:1: not a shard record of this uvswarm (unreadable, or written by another version)");
  }
  return p;
}

// The first key of `a` whose value differs in `b` (or that `b` lacks), else "".
std::string first_difference(const json& a, const json& b) {
  for (const auto& [key, v] : a.items())
    if (!b.contains(key) || b.at(key) != v) return key;
  for (const auto& [key, v] : b.items())
    if (!a.contains(key)) return key;
  return "";
}
}  // namespace

Shard parse_shard(const std::string& text) {
  if (text.empty()) return {};
  const auto bad = [&] {
    return InputError("--shard " + text + ": expected I/N with 0 <= I < N, e.g. --shard 0/4 .. --shard 3/4");
  };
  const auto slash = text.find('/');
  if (slash == std::string::npos) throw bad();
  bool ok_i = false, ok_n = false;
  const std::size_t i = to_size(text.substr(0, slash), ok_i), n = to_size(text.substr(slash + 1), ok_n);
  if (!ok_i || !ok_n || n == 0 || i >= n) throw bad();
  return {true, i, n};
}

void check_shard_size(const Shard& shard, std::size_t runs, const std::string& what) {
  if (shard.on && shard.count > runs)
    throw InputError("--shard " + shard.label() + ": more shards than the " + std::to_string(runs) + " " + what +
                     ": use at most --shard I/" + std::to_string(runs));
}

std::string file_digest(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::uint64_t h = 14695981039346656037ull;
  for (char c; f.get(c);) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  char hex[24];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

std::string csv_cell(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string() || v.is_structured()) {  // A list (offset_W_m, agents_why) as its JSON, quoted.
    const std::string s = v.is_string() ? v.get<std::string>() : v.dump();
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string quoted = "\"";
    for (char c : s) quoted += c == '"' ? std::string("\"\"") : std::string(1, c);
    return quoted + "\"";
  }
  return v.dump();
}

std::vector<std::pair<std::string, std::string>> summary_cells(const json& summary) {
  std::vector<std::pair<std::string, json>> flat;
  sim::flatten_json(summary, "", flat);
  std::vector<std::pair<std::string, std::string>> cells;
  for (const auto& [key, v] : flat)
    if (key != "seed") cells.emplace_back(key, csv_cell(v));
  return cells;
}

std::string table_csv(const std::vector<std::string>& lead_header, const std::vector<TableRow>& rows) {
  std::vector<std::string> columns;
  std::set<std::string> seen;
  for (const auto& r : rows)
    for (const auto& [key, v] : r.fields)
      if (seen.insert(key).second) columns.push_back(key);
  std::string csv;
  for (std::size_t i = 0; i < lead_header.size(); ++i) csv += (i ? "," : "") + lead_header[i];
  for (const auto& c : columns) csv += "," + c;
  csv += "\n";
  for (const auto& r : rows) {
    std::map<std::string, const std::string*> by_key;
    for (const auto& [key, v] : r.fields) by_key.emplace(key, &v);
    for (std::size_t i = 0; i < r.lead.size(); ++i) csv += (i ? "," : "") + r.lead[i];
    for (const auto& c : columns) {
      const auto it = by_key.find(c);
      csv += "," + (it == by_key.end() ? std::string() : *it->second);
    }
    csv += "\n";
  }
  return csv;
}

std::vector<std::size_t> closest_rows(const std::vector<TableRow>& rows) {
  const auto min_distance = [](const TableRow& r) {
    return r.min_uav_distance_m.is_number() ? r.min_uav_distance_m.get<double>() : std::numeric_limits<double>::infinity();
  };
  std::vector<const TableRow*> order;
  for (const auto& r : rows) order.push_back(&r);
  std::stable_sort(order.begin(), order.end(), [&](const TableRow* a, const TableRow* b) {
    const double da = min_distance(*a), db = min_distance(*b);
    return da < db || (da == db && a->index < b->index);
  });
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < order.size() && i < kKeptRuns; ++i) kept.push_back(order[i]->index);
  return kept;
}

json shard_record(const std::string& command, const json& identity, const Shard& shard, std::size_t runs,
                  const std::vector<std::string>& lead_header, const std::vector<TableRow>& rows,
                  const std::vector<std::size_t>& kept) {
  json rec;
  rec["format"] = kShardFormat;
  rec["command"] = command;
  rec["identity"] = identity;
  rec["shard"] = {{"index", shard.index}, {"count", shard.count}};
  rec["runs"] = runs;
  rec["header"] = lead_header;
  rec["kept"] = kept;
  json out_rows = json::array();
  for (const auto& r : rows) {
    json fields = json::array();
    for (const auto& [key, v] : r.fields) fields.push_back({key, v});
    out_rows.push_back({{"index", r.index}, {"lead", r.lead}, {"fields", fields}, {"min_uav_distance_m", r.min_uav_distance_m}});
  }
  rec["rows"] = std::move(out_rows);
  return rec;
}

int cmd_merge(const std::vector<std::string>& dirs, const std::string& out, bool quiet) {
  std::vector<Part> parts;
  for (const auto& d : dirs) parts.push_back(read_part(d));
  const Part& first = parts.front();
  const std::string command = first.rec["command"].get<std::string>();

  // One command, one identity, one N.
  for (const Part& p : parts) {
    if (p.rec["command"] != first.rec["command"])
      throw InputError("merge: " + first.dir + " is a shard of a " + command + ", " + p.dir + " of a " +
                       p.rec["command"].get<std::string>());
    std::string diff = first_difference(first.rec["identity"], p.rec["identity"]);
    if (diff.empty() && p.runs != first.runs) diff = "runs";
    if (diff.empty() && p.rec["header"] != first.rec["header"]) diff = "header";
    if (!diff.empty())
      throw InputError("merge: " + first.dir + " and " + p.dir + " are shards of different " + command + "s (their '" +
                       diff + "' differs)");
    if (p.count != first.count)
      throw InputError("merge: " + first.dir + " is shard " + std::to_string(first.index) + "/" +
                       std::to_string(first.count) + ", " + p.dir + " shard " + std::to_string(p.index) + "/" +
                       std::to_string(p.count) + ": not parts of one split");
  }
  // Each shard once, none missing.
  const std::size_t n = first.count, runs = first.runs;
  std::vector<const Part*> owner(n, nullptr);
  for (const Part& p : parts) {
    if (owner[p.index] != nullptr)
      throw InputError("merge: " + owner[p.index]->dir + " and " + p.dir + " are both shard " +
                       std::to_string(p.index) + "/" + std::to_string(n));
    owner[p.index] = &p;
  }
  std::string missing;
  for (std::size_t i = 0; i < n; ++i)
    if (owner[i] == nullptr) missing += (missing.empty() ? "" : ", ") + std::to_string(i) + "/" + std::to_string(n);
  if (!missing.empty())
    throw InputError("merge: missing shard" + std::string(missing.find(',') != std::string::npos ? "s " : " ") +
                     missing + " of the " + command + " (all " + std::to_string(n) + " are needed)");

  // Every shard's rows are exactly its share of the run list; its files are there.
  std::vector<TableRow> rows(runs);
  std::vector<const Part*> row_owner(runs, nullptr);
  for (const Part& p : parts) {
    const std::string where = (fs::path(p.dir) / "shard.json").string();
    std::size_t count = 0;
    for (const auto& r : p.rec["rows"]) {
      const std::size_t k = r["index"].get<std::size_t>();
      if (k >= runs || k % n != p.index || row_owner[k] != nullptr)
        throw InputError(where + ":1:1: row " + std::to_string(k) + " is not one of shard " + std::to_string(p.index) +
                         "/" + std::to_string(n) + "'s runs (the record was edited)");
      row_owner[k] = &p;
      TableRow& row = rows[k];
      row.index = k;
      row.lead = r["lead"].get<std::vector<std::string>>();
      for (const auto& kv : r["fields"]) row.fields.push_back(kv.get<std::pair<std::string, std::string>>());
      row.min_uav_distance_m = r["min_uav_distance_m"];
      ++count;
      if (command == "campaign" && !fs::exists(fs::path(p.dir) / "draws" / (run_name(k) + ".yaml")))
        throw InputError("merge: " + p.dir + "/draws/" + run_name(k) + ".yaml: missing (the shard's directory is incomplete)");
    }
    const std::size_t expected = runs / n + (p.index < runs % n ? 1 : 0);
    if (count != expected)
      throw InputError(where + ":1:1: " + std::to_string(count) + " rows, shard " + std::to_string(p.index) + "/" +
                       std::to_string(n) + " of " + std::to_string(runs) + " runs has " + std::to_string(expected) +
                       " (an unfinished or edited shard)");
  }
  // The closest draws overall are among each shard's closest (same order: distance, then index).
  std::vector<std::size_t> kept;
  if (command == "campaign") {
    kept = closest_rows(rows);
    for (std::size_t k : kept) {
      const auto& shard_kept = row_owner[k]->rec["kept"];
      if (std::find(shard_kept.begin(), shard_kept.end(), k) == shard_kept.end() ||
          !fs::is_directory(fs::path(row_owner[k]->dir) / "runs" / run_name(k)))
        throw InputError("merge: " + row_owner[k]->dir + "/runs/" + run_name(k) +
                         ": missing (the shard's directory is incomplete)");
    }
  }
  // The output must not replace an input.
  const fs::path out_path = fs::weakly_canonical(fs::absolute(out));
  for (const Part& p : parts) {
    const fs::path in = fs::weakly_canonical(fs::absolute(p.dir));
    const auto mismatch = std::mismatch(out_path.begin(), out_path.end(), in.begin(), in.end());
    if (mismatch.first == out_path.end())
      throw InputError("merge: --out " + out + " would replace the shard " + p.dir + ": choose another --out");
  }

  StagedDir dir(out);
  const std::string csv_name = command + ".csv";
  write_file(dir.path() + "/" + csv_name, table_csv(first.rec["header"].get<std::vector<std::string>>(), rows));
  if (command == "campaign") {
    fs::create_directories(dir.path() + "/draws");
    for (std::size_t k = 0; k < runs; ++k)
      fs::copy_file(fs::path(row_owner[k]->dir) / "draws" / (run_name(k) + ".yaml"),
                    fs::path(dir.path()) / "draws" / (run_name(k) + ".yaml"));
    for (std::size_t k : kept) {
      const fs::path to = fs::path(dir.path()) / "runs" / run_name(k);
      fs::create_directories(to);
      fs::copy(fs::path(row_owner[k]->dir) / "runs" / run_name(k), to, fs::copy_options::recursive);
    }
  }
  dir.commit();
  if (!quiet) {
    std::printf("%zu shards, %zu runs -> %s/%s\n", n, runs, out.c_str(), csv_name.c_str());
    if (!kept.empty()) {
      std::printf("  closest draws, recorded:");
      for (std::size_t k : kept) std::printf(" %s/runs/%s", out.c_str(), run_name(k).c_str());
      std::printf("\n");
    }
  }
  return 0;
}

}  // namespace uvswarm::cli
