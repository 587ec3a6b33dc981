// Plots of a run as PNG files (gnuplot, from log.csv), like the paper's figures: base track and height,
// leg torques, wrist position in the horizontal frame, when the visual servo ran the visual features, wrist
// velocities and joints, and for a behaviour tree the timeline of the SAG phases.
#pragma once

#include <string>
#include <vector>

namespace sag::app {

// Writes plots.gp and the PNGs into run_dir. Returns the PNG names written (empty if gnuplot is missing;
// `error` then says why).
std::vector<std::string> writePlots(const std::string& run_dir, bool with_vision, bool with_tree,
                                    std::string* error);

}  // namespace sag::app
