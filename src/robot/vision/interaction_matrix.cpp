#include "robot/vision/interaction_matrix.h"

namespace sag::vision {

Eigen::Matrix<double, 2, 6> pointInteraction(double x, double y, double Z) {
  const double iZ = 1.0 / Z;
  Eigen::Matrix<double, 2, 6> L;
  L << -iZ, 0.0, x * iZ, x * y, -(1.0 + x * x), y,  //
      0.0, -iZ, y * iZ, 1.0 + y * y, -x * y, -x;
  return L;
}

Eigen::Matrix<double, 1, 6> rollInteraction(const Eigen::Matrix3d& R_cb) {
  Eigen::Matrix<double, 1, 6> L;
  L << 0.0, 0.0, 0.0, 0.0, -R_cb(2, 2), R_cb(2, 1);
  return L;
}

Eigen::Matrix<double, 3, 6> interactionMatrix(double x, double y, double Z, const Eigen::Matrix3d& R_cb) {
  Eigen::Matrix<double, 3, 6> L;
  L.topRows<2>() = pointInteraction(x, y, Z);
  L.row(2) = rollInteraction(R_cb);
  return L;
}

Eigen::Vector3d features(const Detection& d, const CameraIntrinsics& K, const Eigen::Matrix3d& R_cb) {
  const Eigen::Vector2d xy = K.normalised(d.center_px.x(), d.center_px.y());
  return {xy.x(), xy.y(), R_cb(2, 0)};
}

}  // namespace sag::vision
