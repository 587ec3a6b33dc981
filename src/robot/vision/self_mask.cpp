#include "robot/vision/self_mask.h"

#include <memory>

namespace sag::vision {

namespace {

bool inSubtree(const mjModel* m, int body, int root) {
  for (; body > 0; body = m->body_parentid[body]) {
    if (body == root) return true;
  }
  return root == 0;
}

}  // namespace

std::vector<uint8_t> gripperSelfMask(const mjModel* m, int cam_id, const CameraIntrinsics& K, double min_depth_m) {
  std::vector<uint8_t> mask(static_cast<size_t>(K.width) * static_cast<size_t>(K.height), 0);
  if (!m || cam_id < 0 || cam_id >= m->ncam) return mask;
  const int root = m->body_parentid[m->cam_bodyid[cam_id]];
  std::unique_ptr<mjData, void (*)(mjData*)> d(mj_makeData(m), mj_deleteData);
  for (int j = 0; j < m->njnt; ++j) {
    const int t = m->jnt_type[j];
    if (!inSubtree(m, m->jnt_bodyid[j], root) || (t != mjJNT_SLIDE && t != mjJNT_HINGE) || !m->jnt_limited[j]) continue;
    d->qpos[m->jnt_qposadr[j]] = m->jnt_range[2 * j + 1];
  }
  mj_fwdPosition(m, d.get());  // geom and camera poses

  std::vector<int> geoms;
  for (int g = 0; g < m->ngeom; ++g) {
    if (m->geom_group[g] <= 2 && inSubtree(m, m->geom_bodyid[g], root)) geoms.push_back(g);
  }
  const mjtNum* p = d->cam_xpos + 3 * cam_id;
  const mjtNum* R = d->cam_xmat + 9 * cam_id;  // world <- MuJoCo camera (x right, y up, looking along -z)
  for (int v = 0; v < K.height; ++v) {
    for (int u = 0; u < K.width; ++u) {
      // The pixel's ray at unit z-depth: optical (x, y, 1) is MuJoCo camera (x, -y, -1); the ray's parameter
      // at a hit is then its z-depth.
      const Eigen::Vector2d n = K.normalised(u, v);
      const mjtNum c[3] = {n.x(), -n.y(), -1.0};
      mjtNum dir[3];
      mju_mulMatVec(dir, R, c, 3, 3);
      for (const int g : geoms) {
        const mjtNum z = m->geom_type[g] == mjGEOM_MESH
                             ? mj_rayMesh(m, d.get(), g, p, dir)
                             : mju_rayGeom(d->geom_xpos + 3 * g, d->geom_xmat + 9 * g, m->geom_size + 3 * g, p, dir,
                                           m->geom_type[g]);
        if (z >= K.near_m && z < min_depth_m) {
          mask[static_cast<size_t>(v) * static_cast<size_t>(K.width) + static_cast<size_t>(u)] = 255;
          break;
        }
      }
    }
  }
  return mask;
}

}  // namespace sag::vision
