// The scenario-family loader on arbitrary files, and one draw of a family that loads (with the
// input's leading "--set key=value" lines as the campaign's overrides; tests/fuzz/corpus/family/).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "uvswarm/sim/family.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto sets = uvswarm::fuzz::take_set_lines(text);
  const std::string path = uvswarm::fuzz::write_input(text, "family.yaml");
  try {
    uvswarm::sim::Family family = uvswarm::sim::load_family(path);
    (void)uvswarm::sim::draw_scenario(family, /*campaign_seed=*/1, /*index=*/0, /*attempt=*/0, sets);
  } catch (const uvswarm::world::InputError&) {
    // A bad family file, --set, or scenario part: documented.
  } catch (const uvswarm::sim::DrawFailure&) {
    // A draw that cannot make a scenario: documented (the campaign draws again).
  }
  return 0;
}
