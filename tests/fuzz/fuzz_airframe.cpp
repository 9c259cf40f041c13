// The airframe loader on arbitrary YAML files (tests/fuzz/corpus/airframe/).
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "uvswarm/flight/airframe.hpp"
#include "uvswarm/world/yaml_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      uvswarm::fuzz::write_input(std::string_view(reinterpret_cast<const char*>(data), size), "airframe.yaml");
  try {
    (void)uvswarm::flight::load_airframe(path);
  } catch (const uvswarm::world::InputError&) {
    // A bad airframe file: documented.
  }
  return 0;
}
