// The GL-free half of drawing: the view's markers, the external view's and the camera's mjvScene (with the
// frustum culling), shared by the renderer, the video's thread and the viewer. No GL call here.
#include <algorithm>
#include <cmath>

#include "sim/mujoco_errors.h"
#include "sim/renderer.h"

namespace sag::sim {

bool ViewMarkers::addArrow(const double from[3], const double to[3], const float rgba[4], double width_m) {
  if (n_arrows >= kMaxArrows) return false;
  const double dx = to[0] - from[0], dy = to[1] - from[1], dz = to[2] - from[2];
  if (!(dx * dx + dy * dy + dz * dz >= 1e-6)) return true;  // < 1 mm (or NaN): nothing to point with
  ViewArrow& a = arrows[n_arrows++];
  for (int i = 0; i < 3; ++i) {
    a.from[i] = from[i];
    a.to[i] = to[i];
  }
  for (int i = 0; i < 4; ++i) a.rgba[i] = rgba[i];
  a.width_m = width_m;
  return true;
}

bool ViewMarkers::addSphere(const double pos[3], double radius_m, const float rgba[4]) {
  if (n_spheres >= kMaxSpheres) return false;
  if (!(std::isfinite(pos[0]) && std::isfinite(pos[1]) && std::isfinite(pos[2]) && radius_m > 0)) return true;
  ViewSphere& s = spheres[n_spheres++];
  for (int i = 0; i < 3; ++i) s.pos[i] = pos[i];
  s.radius_m = radius_m;
  for (int i = 0; i < 4; ++i) s.rgba[i] = rgba[i];
  return true;
}

bool ViewMarkers::addSegment(const double a[3], const double b[3], const float rgba[4], double radius_m) {
  if (n_segments >= kMaxSegments) return false;
  bool finite = radius_m > 0;
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(a[i]) && std::isfinite(b[i]);
  if (!finite) return true;
  ViewSegment& s = segments[n_segments++];
  for (int i = 0; i < 3; ++i) {
    s.a[i] = a[i];
    s.b[i] = b[i];
  }
  for (int i = 0; i < 4; ++i) s.rgba[i] = rgba[i];
  s.radius_m = radius_m;
  return true;
}

int addMarkers(mjvScene& scn, const ViewMarkers& mk) {
  // Appended to the geoms mjv_updateScene just made (decor category, no model object), as MuJoCo's own
  // decorations are. camdist (the transparency sort key) is the distance to the head position, the mean of
  // the two eyes (world = model space: the scene is not scaled or translated).
  const mjvGLCamera* eye = scn.camera;
  const float head[3] = {0.5f * (eye[0].pos[0] + eye[1].pos[0]), 0.5f * (eye[0].pos[1] + eye[1].pos[1]),
                         0.5f * (eye[0].pos[2] + eye[1].pos[2])};
  const mjtNum zero[3] = {0, 0, 0};
  const mjtNum eye3[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  int drawn = 0;
  auto finish = [&](mjvGeom& g) {
    g.emission = 0.25f;  // a little self-lit: markers stay readable on the shaded side
    const float dx = g.pos[0] - head[0], dy = g.pos[1] - head[1], dz = g.pos[2] - head[2];
    g.camdist = std::sqrt(dx * dx + dy * dy + dz * dz);
    g.transparent = g.rgba[3] < 1.0f;
    ++scn.ngeom;
    ++drawn;
  };
  const int n_arrows = std::clamp(mk.n_arrows, 0, ViewMarkers::kMaxArrows);
  const int n_spheres = std::clamp(mk.n_spheres, 0, ViewMarkers::kMaxSpheres);
  for (int i = 0; i < n_arrows && scn.ngeom < scn.maxgeom; ++i) {
    const ViewArrow& a = mk.arrows[i];
    const double dx = a.to[0] - a.from[0], dy = a.to[1] - a.from[1], dz = a.to[2] - a.from[2];
    if (!(dx * dx + dy * dy + dz * dz >= 1e-6)) continue;  // degenerate (also when set by hand)
    mjvGeom& g = scn.geoms[scn.ngeom];
    mjv_initGeom(&g, mjGEOM_ARROW, zero, zero, eye3, a.rgba);
    mjv_makeConnector(&g, mjGEOM_ARROW, a.width_m, a.from[0], a.from[1], a.from[2], a.to[0], a.to[1], a.to[2]);
    // MuJoCo 2.2's renderer draws an arrow over half of size[2] (render_gl3.c: the shaft over 2/6 of it, the
    // cone over 1/6), so twice the connector length puts the tip at `to` (test_video_overlay checks pixels).
    g.size[2] *= 2.0f;
    finish(g);
  }
  for (int i = 0; i < n_spheres && scn.ngeom < scn.maxgeom; ++i) {
    const ViewSphere& s = mk.spheres[i];
    const mjtNum size[3] = {s.radius_m, s.radius_m, s.radius_m};
    mjvGeom& g = scn.geoms[scn.ngeom];
    mjv_initGeom(&g, mjGEOM_SPHERE, size, s.pos, eye3, s.rgba);
    finish(g);
  }
  const int n_segments = std::clamp(mk.n_segments, 0, ViewMarkers::kMaxSegments);
  for (int i = 0; i < n_segments && scn.ngeom < scn.maxgeom; ++i) {
    const ViewSegment& s = mk.segments[i];
    mjvGeom& g = scn.geoms[scn.ngeom];
    mjv_initGeom(&g, mjGEOM_CAPSULE, zero, zero, eye3, s.rgba);
    mjv_makeConnector(&g, mjGEOM_CAPSULE, s.radius_m, s.a[0], s.a[1], s.a[2], s.b[0], s.b[1], s.b[2]);
    finish(g);
  }
  return drawn;
}

namespace {

// The options and scene both scene kinds share: sites hidden (markers such as the TCP dot, not things a camera
// sees; the video draws its own), no shadows or reflections (extra passes on a CPU rasteriser).
void makeScene(const mjModel* m, mjvOption& opt, mjvPerturb& pert, mjvScene& scn) {
  mjv_defaultOption(&opt);
  for (int i = 0; i < mjNGROUP; ++i) opt.sitegroup[i] = 0;
  mjv_defaultPerturb(&pert);
  mjv_defaultScene(&scn);
  {
    MujocoErrorsThrow trap;
    mjv_makeScene(m, &scn, std::max(1000, 2 * m->ngeom + 100));
  }
  scn.flags[mjRND_SHADOW] = 0;
  scn.flags[mjRND_REFLECTION] = 0;
}

}  // namespace

ViewScene::ViewScene(const mjModel* m) : m_(m) {
  if (!m) throw std::invalid_argument("ViewScene: null mjModel");
  makeScene(m, opt_, pert_, scn_);  // the skybox on
}

ViewScene::~ViewScene() { mjv_freeScene(&scn_); }

int ViewScene::update(const mjData* d, const FreeView& v, const ViewMarkers* markers) {
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FREE;
  for (int i = 0; i < 3; ++i) cam.lookat[i] = v.lookat[i];
  cam.distance = v.distance;
  cam.azimuth = v.azimuth_deg;
  cam.elevation = v.elevation_deg;
  // mjv_updateScene only reads the state; the non-const pointer is MuJoCo's API.
  mjv_updateScene(m_, const_cast<mjData*>(d), &opt_, &pert_, &cam, mjCAT_ALL, &scn_);
  updated_ = true;
  return markers ? addMarkers(scn_, *markers) : 0;
}

// Drop the geoms of scn whose bounding sphere lies wholly outside the view frustum mjr_render will set for a
// viewport of this aspect (its glFrustum: the mean of the scene's two cameras, the half-width matching the
// aspect). Such a geom adds no pixel (no shadows or reflections are drawn), so the image is the same without it.
// Only geoms of the model are tested (their bounding radius is the model's geom_rbound); planes, decor and the
// rest stay. Returns how many were dropped.
int cullOutsideFrustum(const mjModel* m, mjvScene& scn, double aspect) {
  if (scn.enabletransform) return 0;  // the scene's own model transform: not allowed for here
  const mjvGLCamera c = mjv_averageCamera(scn.camera, scn.camera + 1);
  const double half_w = 0.5 * aspect * (c.frustum_top - c.frustum_bottom);
  const double left = c.frustum_center - half_w, right = c.frustum_center + half_w;
  const double bottom = c.frustum_bottom, top = c.frustum_top, near = c.frustum_near, far = c.frustum_far;
  // Side planes through the eye, as inward normals in (x right, y up, z forward) of the eye frame.
  const auto unit = [](double a, double b, double cc) {
    const double l = std::sqrt(a * a + b * b + cc * cc);
    return std::array<double, 3>{a / l, b / l, cc / l};
  };
  const std::array<std::array<double, 3>, 4> planes = {unit(near, 0, -left), unit(-near, 0, right),
                                                        unit(0, near, -bottom), unit(0, -near, top)};
  const double fwd[3] = {c.forward[0], c.forward[1], c.forward[2]}, up[3] = {c.up[0], c.up[1], c.up[2]};
  double rgt[3];
  mju_cross(rgt, fwd, up);
  constexpr double kMargin = 0.01;  // [m], for the float pose and the facets' corners
  int kept = 0;
  for (int i = 0; i < scn.ngeom; ++i) {
    const mjvGeom& g = scn.geoms[i];
    bool inside = true;
    if (g.objtype == mjOBJ_GEOM && g.objid >= 0 && g.objid < m->ngeom && g.type != mjGEOM_PLANE &&
        g.type != mjGEOM_HFIELD) {
      const double r = m->geom_rbound[g.objid] + kMargin;
      const double v[3] = {g.pos[0] - c.pos[0], g.pos[1] - c.pos[1], g.pos[2] - c.pos[2]};
      const double e[3] = {mju_dot3(v, rgt), mju_dot3(v, up), mju_dot3(v, fwd)};
      inside = e[2] + r >= near && e[2] - r <= far;
      for (const auto& p : planes) inside = inside && p[0] * e[0] + p[1] * e[1] + p[2] * e[2] >= -r;
    }
    if (inside) scn.geoms[kept++] = g;
  }
  const int dropped = scn.ngeom - kept;
  scn.ngeom = kept;
  return dropped;
}

CameraScene::CameraScene(const mjModel* m, bool textures) : m_(m), textures_(textures) {
  if (!m) throw std::invalid_argument("CameraScene: null mjModel");
  if (!textures) {
    tex_mean_.resize(m->ntex);
    for (int i = 0; i < m->ntex; ++i) {
      const long n = static_cast<long>(m->tex_width[i]) * m->tex_height[i];
      double sum[3] = {0, 0, 0};
      const mjtByte* rgb = m->tex_rgb + m->tex_adr[i];
      for (long k = 0; k < n; ++k)
        for (int c = 0; c < 3; ++c) sum[c] += rgb[3 * k + c];
      for (int c = 0; c < 3; ++c) tex_mean_[i][c] = n > 0 ? static_cast<float>(sum[c] / (255.0 * n)) : 1.0f;
    }
  }
  makeScene(m, opt_, pert_, scn_);
  // The skybox is a textured box at ~0.7 far that writes depth: off, so that the background reads exactly far
  // (and one full-screen pass less).
  scn_.flags[mjRND_SKYBOX] = 0;
}

CameraScene::~CameraScene() { mjv_freeScene(&scn_); }

void CameraScene::update(const mjData* d, int cam_id) {
  if (cam_id < 0 || cam_id >= m_->ncam)
    throw std::out_of_range("CameraScene::update: camera id " + std::to_string(cam_id) + " not in model");
  cam_id_ = cam_id;
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = cam_id;
  // mjv_updateScene only reads the state; the non-const pointer is MuJoCo's API.
  mjv_updateScene(m_, const_cast<mjData*>(d), &opt_, &pert_, &cam, mjCAT_ALL, &scn_);
  if (textures_) return;
  for (int i = 0; i < scn_.ngeom; ++i) {
    mjvGeom& g = scn_.geoms[i];
    if (g.texid < 0 || g.texid >= static_cast<int>(tex_mean_.size())) continue;
    for (int c = 0; c < 3; ++c) g.rgba[c] *= tex_mean_[g.texid][c];  // MuJoCo modulates the texture by rgba
    g.texid = -1;
  }
}


}  // namespace sag::sim
