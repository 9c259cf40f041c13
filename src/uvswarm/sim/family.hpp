// Scenario families: a family file gives ranges or choices instead of values, and each draw of a
// campaign is one scenario built from it (schema: docs/scenarios.md, "Scenario families").
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/world/yaml_reader.hpp"

namespace uvswarm::sim {

/// What a family's draws have in common: where the obstacles are and what they are.
enum class FamilyKind { kForest, kGap, kWall, kPillars, kOpen };

/// One drawn parameter: its key under `draw:` and its range (lo = hi: fixed).
struct FamilyParam {
  std::string key;
  world::MapReader::Range range;
  bool integer = false;
};

/// A loaded, validated family file.
struct Family {
  std::string file;                    ///< Path as given.
  std::string name;                    ///< `name`, or the kind's name.
  FamilyKind kind = FamilyKind::kOpen;
  std::vector<FamilyParam> params;     ///< Every parameter of the kind, in schema order, defaults filled in.
  YAML::Node root;                     ///< The file's tree; each draw writes its drawn keys into `root["scenario"]`.
  std::shared_ptr<world::YamlSource> source;

  const FamilyParam& param(const std::string& key) const;
};

/// Reads and checks a family file (unknown keys, min > max, out-of-range values: InputError with
/// file:line:col). Nothing is drawn yet.
Family load_family(const std::string& path);

/// A draw whose values cannot make a scenario (the start region cannot hold the swarm, the pillars
/// do not fit, an obstacle covers the start or the goal): the campaign draws again.
class DrawFailure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// One drawn scenario.
struct Draw {
  std::vector<std::pair<std::string, double>> values;  ///< Drawn parameter -> value (campaign.csv's draw.* columns).
  std::string yaml;                                    ///< The scenario file's text (draws/NNN.yaml), `overrides` included.
  Scenario scenario;                                   ///< The same, loaded and validated.
};

/// A drawn value as the draw files and campaign.csv write it: at most 4 decimals, whole numbers
/// without any ("9", "0.0626").
std::string format_drawn(double v);

/// Draws scenario `index` of a campaign with seed `campaign_seed` (`attempt` counts redraws). The
/// values depend only on (campaign_seed, index, attempt). `overrides` ("key=value", the campaign's
/// --set) are applied to every draw and written into its file. Throws DrawFailure (draw again) or
/// world::InputError (bad --set, or a bad key in the family's `scenario:` part).
Draw draw_scenario(Family& family, std::uint64_t campaign_seed, int index, int attempt,
                   const std::vector<std::string>& overrides);

}  // namespace uvswarm::sim
