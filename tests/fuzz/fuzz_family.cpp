// The scenario-family loader on arbitrary files, and one draw of a family that loads (with the
// input's leading "--set key=value" lines as the campaign's overrides; tests/fuzz/corpus/family/).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "fuzz_support.hpp"
#include "uvswarm/sim/family.hpp"

namespace {

// The family's largest draw over the scale caps (fuzz_support.hpp): the most UAVs, or the densest
// forest on the largest rectangle a route can span. The forest covers the route's bounding box
// (a x b) grown by its width w on each axis; each leg adds at most sqrt(2) times its length to
// a + b, so the area is at most (L / sqrt(2) + w)^2 for a route of length L. A draw is loaded twice
// (checked, then from its own file): half the scenario target's trunks.
bool over_scale_caps(const uvswarm::sim::Family& f) {
  const auto hi = [&](const char* key) { return f.param(key).range.hi; };
  if (hi("count") > uvswarm::fuzz::kMaxFuzzUavs) return true;
  if (f.kind != uvswarm::sim::FamilyKind::kForest) return false;
  const double side = hi("goals") * hi("goal_distance") / std::sqrt(2.0) + hi("width");
  return hi("density") * side * side > uvswarm::fuzz::kMaxFuzzTrunks / 2;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto sets = uvswarm::fuzz::take_set_lines(text);
  const std::string path = uvswarm::fuzz::write_input(text, "family.yaml");
  try {
    uvswarm::sim::Family family = uvswarm::sim::load_family(path);
    if (over_scale_caps(family)) return 0;
    // A --set may resize what the draw made: a swarm over the cap, any forest key (the scenario
    // target fuzzes those within its caps).
    for (const std::string& set : sets) {
      if (set.rfind("world.forest", 0) == 0) return 0;
      if (set.rfind("swarm.count=", 0) == 0 &&
          !(std::strtod(set.c_str() + 12, nullptr) <= uvswarm::fuzz::kMaxFuzzUavs))
        return 0;
    }
    (void)uvswarm::sim::draw_scenario(family, /*campaign_seed=*/1, /*index=*/0, /*attempt=*/0, sets);
  } catch (const uvswarm::world::InputError&) {
    // A bad family file, --set, or scenario part: documented.
  } catch (const uvswarm::sim::DrawFailure&) {
    // A draw that cannot make a scenario: documented (the campaign draws again).
  }
  return 0;
}
