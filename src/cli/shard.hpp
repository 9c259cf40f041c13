// Sharded sweeps and campaigns (`--shard I/N`) and `uvswarm merge`: the tables both commands write,
// a shard's record of what it is (shard.json), and the merge that joins the shards into the output
// of the unsharded run. docs/ARCHITECTURE.md, "Shards and merge".
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace uvswarm::cli {

/// Which part of a run list to run: run k belongs to shard k % count (round robin, so each shard
/// gets every grid value and draw size alike).
struct Shard {
  bool on = false;  ///< Off: the whole list, and no shard.json.
  std::size_t index = 0, count = 1;
  bool has(std::size_t k) const { return !on || k % count == index; }
  std::string label() const { return std::to_string(index) + "/" + std::to_string(count); }
};

/// "I/N" with 0 <= I < N; "" is off. world::InputError otherwise.
Shard parse_shard(const std::string& text);

/// Throws world::InputError when the shard has no run (N larger than the list).
void check_shard_size(const Shard& shard, std::size_t runs, const std::string& what);

/// FNV-1a 64 of a file's bytes, 16 hex digits (identifies the scenario or family file a shard ran).
std::string file_digest(const std::string& path);

/// One CSV row: the leading cells (grid values and seed; draw, attempts, seed, drawn values) and the
/// run's summary fields, flattened and already formatted as CSV cells.
struct TableRow {
  std::size_t index = 0;  ///< Position in the whole (unsharded) run list.
  std::vector<std::string> lead;
  std::vector<std::pair<std::string, std::string>> fields;
  nlohmann::ordered_json min_uav_distance_m;  ///< For the campaign's closest draws (null: no pair).
};

/// The summary's fields as CSV cells (the summary's own "seed" left out: the leading seed column has it).
std::vector<std::pair<std::string, std::string>> summary_cells(const nlohmann::ordered_json& summary);

/// A CSV cell: null is empty; a string with a comma, quote or newline is quoted.
std::string csv_cell(const nlohmann::ordered_json& v);

/// The CSV text: the leading header, then every field that any row has, in order of first
/// appearance; a row without a field has an empty cell there. Rows in the order given.
std::string table_csv(const std::vector<std::string>& lead_header, const std::vector<TableRow>& rows);

/// DIR/shard.json of a shard: the command, its identity (everything that decides the runs and the
/// rows), I, N, the number of runs in the whole list, the header and this shard's rows; `kept`: the
/// campaign's recorded run directories (runs/NNN).
nlohmann::ordered_json shard_record(const std::string& command, const nlohmann::ordered_json& identity,
                                    const Shard& shard, std::size_t runs, const std::vector<std::string>& lead_header,
                                    const std::vector<TableRow>& rows, const std::vector<std::size_t>& kept);

/// `uvswarm merge DIR... --out OUT`: checks that the DIRs are the N shards of one sweep or campaign,
/// each once, complete, and writes into OUT what the unsharded command writes (sweep.csv; or
/// campaign.csv, draws/ and runs/ of the closest draws). world::InputError before anything is written
/// otherwise.
int cmd_merge(const std::vector<std::string>& dirs, const std::string& out, bool quiet);

/// How many of the closest draws a campaign records in full (runs/NNN).
inline constexpr std::size_t kKeptRuns = 3;

/// The campaign's closest draws: the rows sorted by minimum distance (null last), ties by index,
/// the first kKeptRuns of them; returns their indices.
std::vector<std::size_t> closest_rows(const std::vector<TableRow>& rows);

}  // namespace uvswarm::cli
