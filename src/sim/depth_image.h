// Metric depth and top-down rows from what mjr_readPixels returns: sim::Renderer's readback, and the viewer's, which
// renders the eye-in-hand camera in its own window's GL context (app/viewer.cpp).
#pragma once

#include <mujoco/mujoco.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace sag::sim {

// Perspective depth buffer d in [0, 1] -> eye-space z: z = near / (1 - d (1 - near/far)), with near = znear *
// extent and far = zfar * extent (m->vis.map, m->stat.extent); d = 1 (cleared, the background) reads far exactly.
// raw_bottom_up: mjr_readPixels' rows (bottom-up); depth_top_down: width * height metres, row 0 the top.
inline void depthFromBuffer(const mjModel* m, const float* raw_bottom_up, int width, int height,
                            float* depth_top_down) {
  const double near = m->vis.map.znear * m->stat.extent;
  const double far = m->vis.map.zfar * m->stat.extent;
  const float nearf = static_cast<float>(near), farf = static_cast<float>(far);
  const float k = static_cast<float>(1.0 - near / far);
  for (int r = 0; r < height; ++r) {
    const float* src = raw_bottom_up + static_cast<size_t>(height - 1 - r) * width;
    float* dst = depth_top_down + static_cast<size_t>(r) * width;
    for (int c = 0; c < width; ++c) dst[c] = src[c] >= 1.0f ? farf : nearf / (1.0f - src[c] * k);
  }
}

// RGB rows bottom-up (mjr_readPixels) -> top-down, or back (the same flip).
inline void flipRows(const uint8_t* src, int width, int height, uint8_t* dst) {
  const size_t row = 3 * static_cast<size_t>(width);
  for (int r = 0; r < height; ++r) std::memcpy(dst + row * r, src + row * (height - 1 - r), row);
}

}  // namespace sag::sim
