// Cost of one eye-in-hand RGB-D frame on scene_arena.xml as a run takes it: the scene (CameraScene::update,
// mjv_updateScene, culling) + mjr_render + readback + flip + depth linearisation, with the camera's settings
// (camera.textures false, the default: textured geoms in their mean colour) and with the floor's texture
// (textures:1); and of one frame of the run's video view (960 x 540, skybox and textured floor). Wall-clock time
// (UseRealTime): Mesa's llvmpipe rasterises on worker threads, so the CPU time of the calling thread would
// under-report.
#include "sim/renderer.h"

#include <benchmark/benchmark.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

struct Arena {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  int cam = -1;
  std::unique_ptr<sag::sim::Renderer> renderer;  // as sim::RenderedCamera makes it
  std::unique_ptr<sag::sim::Renderer> video;     // the run's video view (its default size)

  Arena() {
    char err[1024] = "";
    const std::string path = std::string(SAG_SOURCE_DIR) + "/models/scene_arena.xml";
    m = mj_loadXML(path.c_str(), nullptr, err, sizeof(err));
    if (!m) throw std::runtime_error("cannot load " + path + ": " + err);
    d = mj_makeData(m);
    mj_forward(m, d);
    cam = mj_name2id(m, mjOBJ_CAMERA, "eye_in_hand");
    if (cam < 0) throw std::runtime_error("no camera eye_in_hand");
    lookAtStool();
    renderer = std::make_unique<sag::sim::Renderer>(m, 640, 480);
    video = std::make_unique<sag::sim::Renderer>(m, 960, 540);
    std::fprintf(stderr, "render backend: %s\n", renderer->backend());
  }
  // A typical approach view instead of the default pose (arm straight up, camera seeing sky): turn the
  // whole robot (free base) so that the camera at (0.3, 0.3, 1.1) m looks along +x, 25 deg down, at the
  // stool and the bottle, with the textured floor filling the image.
  void lookAtStool() {
    const double* Rc = d->cam_xmat + 9 * cam;
    const double t = 25.0 * M_PI / 180.0;
    const double fwd[3] = {std::cos(t), 0, -std::sin(t)}, x[3] = {0, -1, 0}, z[3] = {-fwd[0], -fwd[1], -fwd[2]};
    double y[3];
    mju_cross(y, z, x);
    const double Rd[9] = {x[0], y[0], z[0], x[1], y[1], z[1], x[2], y[2], z[2]};
    double Q[9];
    mju_mulMatMatT(Q, Rd, Rc, 3, 3, 3);  // base starts unrotated, so its new orientation is Rd Rc^T
    mju_mat2Quat(d->qpos + 3, Q);
    mj_forward(m, d);
    const double target[3] = {0.3, 0.3, 1.1};
    for (int i = 0; i < 3; ++i) d->qpos[i] += target[i] - d->cam_xpos[3 * cam + i];
    mj_forward(m, d);
  }

  ~Arena() {
    renderer.reset();  // GL resources before the model
    video.reset();
    mj_deleteData(d);
    mj_deleteModel(m);
  }
};

Arena& arena() {
  static Arena a;  // one GL context for all benchmarks
  return a;
}

// Args: width, height, textures (0: the camera's default, 1: camera.textures true).
void BM_EyeInHandRgbd(benchmark::State& state) {
  Arena& a = arena();
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  sag::sim::CameraScene scene(a.m, state.range(2) != 0);
  sag::sim::RgbdFrame frame;
  scene.update(a.d, a.cam);
  a.renderer->renderCamera(scene, w, h, frame);  // first call sizes the buffers
  for (auto _ : state) {
    scene.update(a.d, a.cam);
    a.renderer->renderCamera(scene, w, h, frame);
    benchmark::DoNotOptimize(frame.depth_m.data());
    benchmark::ClobberMemory();
  }
  state.SetLabel(a.renderer->backend());
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The video's view (app/video_recorder.h draws it the same way): the robot and the stool from 3.2 m.
void BM_VideoView(benchmark::State& state) {
  Arena& a = arena();
  const int w = static_cast<int>(state.range(0)), h = static_cast<int>(state.range(1));
  sag::sim::FreeView v;
  for (int i = 0; i < 3; ++i) v.lookat[i] = a.d->qpos[i];
  v.distance = 3.2;
  v.azimuth_deg = 135;
  std::vector<uint8_t> rgb;
  a.video->renderView(a.d, v, w, h, rgb);
  for (auto _ : state) {
    a.video->renderView(a.d, v, w, h, rgb);
    benchmark::DoNotOptimize(rgb.data());
    benchmark::ClobberMemory();
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK(BM_VideoView)->Args({960, 540})->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_EyeInHandRgbd)
    ->ArgNames({"w", "h", "textures"})
    ->Args({640, 480, 0})
    ->Args({640, 480, 1})
    ->Args({320, 240, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
