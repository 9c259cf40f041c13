// `uvswarm figure-data`: the data behind the paper's figures that the run files do not hold
// (tools/report/report.py plots them; docs/RESULTS.md lists the figures).
//
//   figure-data fig6 SCENARIO --out DIR [--seed N] [--set k=v]... [--every S]
//       One run; every S seconds a snapshot of agent 0's onboard model: its own state (truth and
//       estimate), the obstacles it extracted from its laser (circles, segments, scan points, in H),
//       the virtual particles (x_iv, v_iv in H) and the forces of the step (f_b, f_n, f, v in H).
//       -> DIR/fig6.json
//   figure-data fig13 --out DIR [--seed N] [--duration S]
//       A static ground UVDAR observer (the paper's camera pair on a tripod, 1 m above the ground) and one UAV
//       flying a slow Lissajous path 4-13 m in front of its right camera: rendered frames through the
//       onboard pipeline and NeighborFilter, compared with the truth in range, azimuth and elevation.
//       -> DIR/fig13.csv (10 Hz), DIR/fig13.json (errors: RMSE, median, quantiles)
//   figure-data uvframe SCENARIO --time T --out DIR [--seed N] [--set k=v]... [--agent I] [--camera C]
//       Runs a scenario at a uvdar level to T, then (within the next 0.3 s) keeps the frame of the
//       camera that decodes the most markers (or of the given agent/camera): DIR/frame.png (the 8-bit
//       image), DIR/frame.json (detections, decoder tracks with IDs, the truth's blobs, the agent's
//       neighbor estimates and the truth projected into the image).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace uvswarm::cli {

struct FigureDataOptions {
  CLI::App* command = nullptr;  ///< The `figure-data` subcommand (parsed when *command is true).
  std::string what;             ///< fig6, fig13 or uvframe.
  std::string scenario;
  std::string out;
  std::string seed = "1";
  std::vector<std::string> sets;
  double every_s = 0.5;         ///< fig6: snapshot period, s.
  double duration_s = 300.0;    ///< fig13: flight time, s.
  double time_s = 20.0;         ///< uvframe: when to look, s.
  int agent = -1;               ///< uvframe: -1 = choose.
  int camera = -1;              ///< uvframe: -1 = choose.
  bool quiet = false;
};

/// Registers the `figure-data` subcommand on `app`; the options live in `opt` (must outlive parsing).
void add_figure_data_command(CLI::App& app, FigureDataOptions& opt);

/// Runs it. Throws world::InputError on bad input (exit 2 in main), std::exception otherwise.
int run_figure_data_command(const FigureDataOptions& opt);

}  // namespace uvswarm::cli
