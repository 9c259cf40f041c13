// The LED layout loader on arbitrary YAML files (tests/fuzz/corpus/led_layout/).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "uvswarm/uvdar/led_layout.hpp"
#include "uvswarm/world/yaml_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      uvswarm::fuzz::write_input(std::string_view(reinterpret_cast<const char*>(data), size), "layout.yaml");
  try {
    (void)uvswarm::uvdar::load_led_layout(path);
  } catch (const uvswarm::world::InputError&) {
    // A bad layout file: documented.
  }
  return 0;
}
