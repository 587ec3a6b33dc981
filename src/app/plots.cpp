#include "app/plots.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;

namespace sag::app {

namespace {
struct Plot {
  const char* file;
  const char* title;
  const char* ylabel;
  const char* series;  // gnuplot "plot" arguments on log.csv
};

const Plot kPlots[] = {
    {"base_track.png", "Base track (world, top view)", "y [m]",
     "'log.csv' using 'base_x_m':'base_y_m' with lines lw 2 title 'trunk'"},
    {"base_height.png", "Base height and tilt", "[m] / [rad]",
     "'log.csv' using 't_s':'base_z_m' with lines title 'z', '' using 't_s':'ref_z_m' with lines dt 2 title 'z ref',"
     " '' using 't_s':'roll_rad' with lines title 'roll', '' using 't_s':'pitch_rad' with lines title 'pitch'"},
    {"leg_torques.png", "Leg torques (front left, front right)", "[N m]",
     "'log.csv' using 't_s':'tau_LF_HAA' with lines title 'LF HAA', '' using 't_s':'tau_LF_HFE' with lines title "
     "'LF HFE', '' using 't_s':'tau_LF_KFE' with lines title 'LF KFE', '' using 't_s':'tau_RF_KFE' with lines "
     "title 'RF KFE'"},
    {"wrist_hf.png", "Wrist point in the horizontal frame (eq. 6)", "[m]",
     "'log.csv' using 't_s':'wrist_hf_y_m' with lines title 'y', '' using 't_s':'wrist_ref_hf_y_m' with lines dt 2 "
     "title 'y ref', '' using 't_s':'wrist_hf_z_m' with lines title 'z', '' using 't_s':'wrist_ref_hf_z_m' with "
     "lines dt 2 title 'z ref'"},
};

const Plot kVisionPlots[] = {
    {"visual_features.png", "Visual features (paper Fig. 2): x, y in the projection plane, camera roll", "[-]",
     "'log.csv' using 't_s':'feature_x' with lines title 'x', '' using 't_s':'feature_y' with lines title 'y', '' "
     "using 't_s':'feature_roll' with lines title '(R_cb)_zx'"},
    {"wrist_velocity.png", "Wrist point velocity in the horizontal frame (paper Fig. 3)", "[m/s]",
     "'log.csv' using 't_s':'wrist_hf_vy_mps' with lines title 'y', '' using 't_s':'wrist_hf_vz_mps' with lines "
     "title 'z'"},
    {"wrist_joints.png", "Wrist joints: reference (eq. 10) and measured", "[rad]",
     "'log.csv' using 't_s':'q_J5' with lines title 'J5', '' using 't_s':'qref_J5' with lines dt 2 title 'J5 ref', "
     "'' using 't_s':'q_J6' with lines title 'J6', '' using 't_s':'qref_J6' with lines dt 2 title 'J6 ref', '' "
     "using 't_s':'q_J7' with lines title 'J7', '' using 't_s':'qref_J7' with lines dt 2 title 'J7 ref'"},
};
// The SAG tree's phases over time (the phase column is a name: gnuplot maps it to a number).
const Plot kTreePlot = {
    "sag_phases.png", "SAG phases (0 idle, 1 Search, 2 Approach, 3 Grasp), camera depth, gripper opening",
    "[-] / [m] / [cm]",
    "'log.csv' using 't_s':(strcol('phase') eq 'Search' ? 1 : (strcol('phase') eq 'Approach' ? 2 : "
    "(strcol('phase') eq 'Grasp' ? 3 : 0))) with steps lw 2 title 'phase', '' using 't_s':'det_depth_m' with "
    "lines title 'camera depth [m]', '' using 't_s':(100 * column('q_finger_left')) with lines title "
    "'finger opening [cm]', '' using 't_s':'cmd_vx_mps' with lines title 'forward command [m/s]'"};
}  // namespace

std::vector<std::string> writePlots(const std::string& run_dir, bool with_vision, bool with_tree,
                                    std::string* error) {
  std::vector<std::string> written;
  if (std::system("command -v gnuplot >/dev/null 2>&1") != 0) {
    if (error) *error = "gnuplot not found (scripts/install-deps.sh installs gnuplot-nox)";
    return written;
  }
  const fs::path dir(run_dir);
  std::ofstream gp(dir / "plots.gp");
  gp << "# gnuplot script of this run: cd to the run folder and `gnuplot plots.gp`\n"
        "set datafile separator ','\nset key autotitle columnhead\nset grid\n"
        "set terminal pngcairo size 1000,500 font ',10' noenhanced\n";
  auto emit = [&](const Plot& p, bool is_track) {
    gp << "set output '" << p.file << "'\nset title '" << p.title << "'\nset ylabel '" << p.ylabel << "'\n"
       << "set xlabel '" << (is_track ? "x [m]" : "t [s]") << "'\n"
       << (is_track ? "set size ratio -1\n" : "set size noratio\n") << "plot " << p.series << "\n";
    written.push_back(p.file);
  };
  bool first = true;
  for (const auto& p : kPlots) {
    emit(p, first);
    first = false;
  }
  if (with_vision) {
    for (const auto& p : kVisionPlots) emit(p, false);
  }
  if (with_tree) emit(kTreePlot, false);
  gp.close();
  const std::string cmd = "cd '" + dir.string() + "' && gnuplot plots.gp > plots.log 2>&1";
  if (std::system(cmd.c_str()) != 0) {
    if (error) *error = "gnuplot failed, see " + (dir / "plots.log").string();
    written.clear();
    return written;
  }
  // Keep gnuplot's log only if it says more than warnings (a still robot's track has an "extreme aspect ratio").
  std::ifstream log(dir / "plots.log");
  bool only_warnings = true;
  for (std::string line; std::getline(log, line);) {
    if (!line.empty() && line.find("warning:") == std::string::npos) only_warnings = false;
  }
  log.close();
  std::error_code ec;
  if (only_warnings) fs::remove(dir / "plots.log", ec);
  return written;
}

}  // namespace sag::app
