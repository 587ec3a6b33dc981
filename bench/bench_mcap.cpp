// The recording thread's cost per item of run.mcap (app/mcap_channels.h), on a frame and a tick of visual-servo
// as the run records them: one received frame (JPEG colour, and with depth: the 16-bit PNG too, base64, chunked,
// zstd), one sampled tick (the six state channels, /tf, /scene). bench/mcap_overhead.sh measures what they cost a
// whole run (its real-time factor with and without run.mcap, in interleaved rounds).
#include <benchmark/benchmark.h>

#include <filesystem>
#include <memory>

#include "app/mcap_channels.h"
#include "app/scenario.h"
#include "app/simulation.h"
#include "sim/rendered_camera.h"

namespace {

using namespace sag;

struct Recorded {
  app::Scenario s = app::loadScenario("visual-servo", {});
  app::Simulation sim{s};
  sim::RenderedCamera camera{sim.world().model(), sim.world().robotIds().camera, s.sim.camera_width,
                             s.sim.camera_height, 0, s.sim.camera_sensor, s.sim.camera_textures};
  app::McapTick tick;
  app::McapFrame frame;
  std::string path = (std::filesystem::temp_directory_path() / "sag_bench_mcap.mcap").string();

  Recorded() {
    sim.setFrameSource(&camera);
    sim.keepFrames(true, true);
    while (!sim.frameDelivered() || sim.record().t_s < 0.5) sim.step();
    const mjData* d = sim.world().data();
    tick.rec = sim.record();
    tick.xpos.assign(d->xpos, d->xpos + 3 * sim.world().model()->nbody);
    tick.xquat.assign(d->xquat, d->xquat + 4 * sim.world().model()->nbody);
    frame.t_s = tick.rec.t_s;
    frame.stamp_s = sim.lastFrameStamp();
    frame.image = sim.lastFrame();
  }
};

Recorded& recorded() {
  static Recorded r;
  return r;
}

void BM_McapFrame(benchmark::State& state) {
  Recorded& r = recorded();
  app::McapChannels ch(r.s, r.sim.world().model(), r.path);
  r.frame.with_depth = state.range(0) != 0;
  for (auto _ : state) ch.frame(r.frame);
  ch.close();
  state.SetLabel(r.frame.with_depth ? "colour + depth" : "colour only");
}
BENCHMARK(BM_McapFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

void BM_McapTick(benchmark::State& state) {
  Recorded& r = recorded();
  app::McapChannels ch(r.s, r.sim.world().model(), r.path);
  r.tick.state = state.range(0) == 0;
  r.tick.tf = state.range(0) == 1;
  r.tick.scene = state.range(0) == 2;
  for (auto _ : state) ch.tick(r.tick);
  ch.close();
  static const char* kWhat[] = {"six state channels", "/tf", "/scene"};
  state.SetLabel(kWhat[state.range(0)]);
}
BENCHMARK(BM_McapTick)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

}  // namespace
