// Metric depth and top-down rows from a readback of the offscreen buffer (bottom-up rows): sim::Renderer's, and the
// viewer's, which renders the eye-in-hand camera in its own window's GL context (app/viewer.cpp).
#pragma once

#include <mujoco/mujoco.h>

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace sag::sim {

// Perspective depth buffer d in [0, 1] -> eye-space z: z = near / (1 - d (1 - near/far)), with near = znear *
// extent and far = zfar * extent (m->vis.map, m->stat.extent); d = 1 (cleared, the background) reads far exactly.
struct DepthLinearizer {
  explicit DepthLinearizer(const mjModel* m)
      : near(static_cast<float>(m->vis.map.znear * m->stat.extent)),
        far(static_cast<float>(m->vis.map.zfar * m->stat.extent)),
        k(static_cast<float>(1.0 - (m->vis.map.znear * m->stat.extent) / (m->vis.map.zfar * m->stat.extent))) {}
  float operator()(float d) const { return d >= 1.0f ? far : near / (1.0f - d * k); }
  // A 24-bit depth value (the high 24 bits of a GL_UNSIGNED_INT_24_8 word) as the float glReadPixels gives for
  // GL_DEPTH_COMPONENT / GL_FLOAT: Mesa's unpack, z / (2^24 - 1) in double, then rounded; exact, so that either
  // readback gives the same metres (EyeInHand.DroppingTheGeomsOutsideTheViewAndTheDirectReadbackChangeNoPixel).
  static float unorm24(uint32_t z24s8) { return static_cast<float>((z24s8 >> 8) * (1.0 / 16777215.0)); }
  float near, far, k;
};

// Rows of a depth readback (bottom-up) -> metres (top-down), unit(raw) being the buffer value in [0, 1].
template <typename Raw, typename ToUnit>
inline void linearizeRows(const mjModel* m, const Raw* raw_bottom_up, int width, int height, float* depth_top_down,
                          ToUnit unit) {
  const DepthLinearizer lin(m);
  for (int r = 0; r < height; ++r) {
    const Raw* src = raw_bottom_up + static_cast<size_t>(height - 1 - r) * width;
    float* dst = depth_top_down + static_cast<size_t>(r) * width;
    for (int c = 0; c < width; ++c) dst[c] = lin(unit(src[c]));
  }
}

// raw_bottom_up: mjr_readPixels' rows (bottom-up); depth_top_down: width * height metres, row 0 the top.
inline void depthFromBuffer(const mjModel* m, const float* raw_bottom_up, int width, int height,
                            float* depth_top_down) {
  linearizeRows(m, raw_bottom_up, width, height, depth_top_down, [](float d) { return d; });
}

// The same from a GL_DEPTH_STENCIL / GL_UNSIGNED_INT_24_8 readback (depth in the high 24 bits): the buffer's
// own format, which the driver copies without converting each pixel to a float.
inline void depthFromDepthStencil(const mjModel* m, const uint32_t* raw_bottom_up, int width, int height,
                                  float* depth_top_down) {
  linearizeRows(m, raw_bottom_up, width, height, depth_top_down, DepthLinearizer::unorm24);
}

// RGB rows bottom-up (mjr_readPixels) -> top-down, or back (the same flip).
inline void flipRows(const uint8_t* src, int width, int height, uint8_t* dst) {
  const size_t row = 3 * static_cast<size_t>(width);
  for (int r = 0; r < height; ++r) std::memcpy(dst + row * r, src + row * (height - 1 - r), row);
}

// RGBA rows bottom-up (a GL_RGBA / GL_UNSIGNED_BYTE readback, the colour buffer's own layout) -> RGB top-down.
inline void rgbFromRgbaRows(const uint8_t* rgba_bottom_up, int width, int height, uint8_t* rgb_top_down) {
  for (int r = 0; r < height; ++r) {
    const uint8_t* src = rgba_bottom_up + 4 * static_cast<size_t>(height - 1 - r) * width;
    uint8_t* dst = rgb_top_down + 3 * static_cast<size_t>(r) * width;
    for (int c = 0; c < width; ++c) {
      dst[3 * c] = src[4 * c];
      dst[3 * c + 1] = src[4 * c + 1];
      dst[3 * c + 2] = src[4 * c + 2];
    }
  }
}

}  // namespace sag::sim
