// The whole run loop (app::runScenario, as `sag run --no-video` runs it: physics, controllers, perception, the
// log, the metrics, the plots) on visual-servo-trot, with the 640x480 camera at 30 Hz and without it; reports
// both real-time factors, their ratio, and the render-bound efficiency (issue 12: real-time factor x camera
// rate x median render time, 1 when the run costs no more than rendering its frames). Wall-clock time: the
// camera renders on its own thread (sim/rendered_camera.h). docs/performance.md has the table behind it.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "app/runner.h"
#include "app/scenario.h"

namespace {

nlohmann::json runOnce(const std::vector<std::string>& sets, const std::string& tag) {
  const auto s = sag::app::loadScenario("visual-servo-trot", sets);
  sag::app::RunOptions o;
  o.out_dir = (std::filesystem::temp_directory_path() / ("sag_bench_run_loop_" + tag)).string();
  o.video = false;
  o.progress = false;
  return sag::app::runScenario(s, o).summary;
}

// Arg: camera.render_threads (0: the camera renders on the physics thread).
void BM_VisualServoTrotRunLoop(benchmark::State& state) {
  const std::string threads = std::to_string(state.range(0));
  const std::vector<std::string> base = {"scenario.duration_s=4"};
  double rtf_camera = 0, rtf_none = 0, efficiency = 0, render_ms = 0;
  for (auto _ : state) {
    auto with = base;
    with.push_back("camera.render_threads=" + threads);
    const auto cam = runOnce(with, "camera");
    auto without = base;
    without.insert(without.end(), {"camera.enabled=false", "vision.enabled=false"});
    const auto none = runOnce(without, "none");
    rtf_camera = cam["real_time_factor"].get<double>();
    rtf_none = none["real_time_factor"].get<double>();
    efficiency = cam.value("render_bound_efficiency", 0.0);
    render_ms = cam["timing"]["camera_render_ms"].value("median", 0.0);
  }
  state.counters["rtf_camera"] = rtf_camera;
  state.counters["rtf_no_camera"] = rtf_none;
  state.counters["ratio"] = rtf_none > 0 ? rtf_camera / rtf_none : 0;
  state.counters["render_bound_eff"] = efficiency;
  state.counters["render_ms_median"] = render_ms;
}
BENCHMARK(BM_VisualServoTrotRunLoop)->Arg(0)->Arg(1)->ArgName("render_threads")->Iterations(1)->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
