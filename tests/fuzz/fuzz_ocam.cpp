// The OCamCalib loader on arbitrary text files (tests/fuzz/corpus/ocam/), and the loaded model's
// projections, which must hold for any model the loader accepts.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz_support.hpp"
#include "uvswarm/uvdar/camera_model.hpp"
#include "uvswarm/world/yaml_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path =
      uvswarm::fuzz::write_input(std::string_view(reinterpret_cast<const char*>(data), size), "calib_results.txt");
  try {
    const uvswarm::uvdar::OcamModel m = uvswarm::uvdar::load_ocam_model(path);
    // Any accepted model projects the image's corners and centre without a fault (the values may be
    // meaningless outside the calibrated circle, but never UB).
    for (const double row : {0.0, m.xc_row_px, m.height_px - 1.0})
      for (const double col : {0.0, m.yc_col_px, m.width_px - 1.0})
        (void)uvswarm::uvdar::world2cam(m, uvswarm::uvdar::cam2world(m, row, col));
  } catch (const uvswarm::world::InputError&) {
    // A bad calibration file: documented.
  }
  return 0;
}
