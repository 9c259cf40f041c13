// The scenario loader on arbitrary files and --set strings: the input's leading "--set key=value"
// lines are the overrides, the rest is the scenario file (tests/fuzz/corpus/scenario/).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "uvswarm/sim/scenario.hpp"
#include "uvswarm/world/yaml_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view text(reinterpret_cast<const char*>(data), size);
  const auto sets = uvswarm::fuzz::take_set_lines(text);
  const std::string path = uvswarm::fuzz::write_input(text, "scenario.yaml");
  try {
    // The tree the loader will read, overrides applied: skipped when over the scale caps.
    YAML::Node root = YAML::Load(std::string(text));
    uvswarm::world::YamlSource source;
    for (const std::string& set : sets) uvswarm::world::apply_override(root, set, source);
    if (uvswarm::fuzz::over_scale_caps(root)) return 0;
  } catch (const YAML::Exception&) {
  } catch (const uvswarm::world::InputError&) {
    // The loader finds the same and says so, below.
  }
  try {
    (void)uvswarm::sim::load_scenario(path, sets);
  } catch (const uvswarm::world::InputError&) {
    // A bad file or override: the documented outcome (PlacementError is one too).
  }
  return 0;
}
