#include "robot/vision/depth_segmentation.h"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>
// The templates instantiated here, with this build's flags, not taken from the library's precompiled ones.
#define PCL_NO_PRECOMPILE
#include <pcl/ModelCoefficients.h>
#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/method_types.h>
#include <pcl/sample_consensus/model_types.h>
#include <pcl/segmentation/comparator.h>
#include <pcl/segmentation/organized_connected_component_segmentation.h>
#include <pcl/segmentation/sac_segmentation.h>

namespace sag::vision {

namespace {

using Cloud = pcl::PointCloud<pcl::PointXYZ>;

// Two neighbouring points are one surface when nearer than tol + noise x range^2 (the range bounds the z-depth
// from above, so the tolerance errs on the joining side). PCL's EuclideanClusterComparator scales its threshold by
// z^2 alone, which is too tight near the camera.
class NoiseAwareComparator : public pcl::Comparator<pcl::PointXYZ> {
 public:
  NoiseAwareComparator(float tol_m, float per_m2) : tol_(tol_m), per_m2_(per_m2) {}
  bool compare(int a, int b) const override {
    const Eigen::Vector3f pa = (*input_)[a].getVector3fMap(), pb = (*input_)[b].getVector3fMap();
    const float t = tol_ + per_m2_ * pa.squaredNorm();
    return (pa - pb).squaredNorm() < t * t;
  }

 private:
  float tol_, per_m2_;
};

// The filtered depth's noise relative to the raw one: a 5 x 5 median of Gaussian noise has 1.25 / 5 of its sigma;
// neighbouring medians share most of their window, which lowers their difference further.
constexpr double kMedianNoise = 0.3;

}  // namespace

struct DepthSegmenter::Impl {
  Cloud::Ptr cloud{new Cloud};
  cv::Mat depth_f;                      // CV_32FC1, the filtered depth
  std::vector<int> grid_plane;          // per strided pixel: 1 + the plane it is an inlier of, 0: none
  std::vector<Eigen::Vector4f> planes;  // n . p + d = 0, |n| = 1, gravity frame of the camera
  pcl::PointCloud<pcl::Label> occ_labels;
  std::vector<pcl::PointIndices> clusters;
  std::vector<double> fraction;  // per candidate label - 1: its colour fraction
  cv::Mat split, split_labels;   // CV_8UC1 / CV_32SC1: the coloured pixels of clusters that lost the vote
};

DepthSegmenter::DepthSegmenter(const DepthSegmentationParams& p, const SegmentationParams& seg, double target_length_m,
                               double target_width_m, int width, int height)
    : impl_(std::make_unique<Impl>()),
      p_(p),
      length_m_(target_length_m),
      width_m_(target_width_m),
      w_(width),
      h_(height),
      describer_(seg, width, height) {
  if (!(p.max_range_m > 0) || p.plane_stride < 1 || p.max_planes < 0 || p.min_plane_points < 3 ||
      !(p.plane_threshold_m > 0) || !(p.cluster_tolerance_m > 0) || p.min_cluster_px < 1 || p.v_min < 0 ||
      p.v_min > 255 || !(p.shape_tol >= 0) || !(target_length_m >= target_width_m) || !(target_width_m > 0)) {
    throw std::invalid_argument("DepthSegmentationParams: inconsistent parameters (see depth_segmentation.h)");
  }
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);  // not a line per frame when RANSAC finds no plane
  SegmentationParams vote = seg;
  vote.v_min = p.v_min;
  colour_ = rgbInBox(vote);
  impl_->cloud->resize(static_cast<size_t>(w_) * h_);
  impl_->cloud->width = static_cast<uint32_t>(w_);
  impl_->cloud->height = static_cast<uint32_t>(h_);
  impl_->cloud->is_dense = false;
  impl_->depth_f.create(h_, w_, CV_32FC1);
  impl_->grid_plane.resize(static_cast<size_t>((w_ + p.plane_stride - 1) / p.plane_stride) *
                           ((h_ + p.plane_stride - 1) / p.plane_stride));
  labels_.create(h_, w_, CV_32SC1);
  impl_->split.create(h_, w_, CV_8UC1);
  impl_->split_labels.create(h_, w_, CV_32SC1);
}

DepthSegmenter::~DepthSegmenter() = default;

void DepthSegmenter::findPlanes() {
  Impl& m = *impl_;
  const int s = p_.plane_stride, gw = (w_ + s - 1) / s;
  std::fill(m.grid_plane.begin(), m.grid_plane.end(), 0);
  m.planes.clear();
  pcl::PointIndices::Ptr rest(new pcl::PointIndices);
  // The samples facing up: a row of a wall in a level view is as flat in height as a table, but faces sideways.
  const float cos_facing = static_cast<float>(std::cos(p_.facing_up_deg * M_PI / 180.0));
  const int b = p_.normal_baseline_px;
  auto at = [&](int u, int v) { return (*m.cloud)[static_cast<size_t>(v * w_ + u)].getVector3fMap(); };
  for (int v = b; v + b < h_; v += s) {
    for (int u = b; u + b < w_; u += s) {
      const int i = v * w_ + u;
      if (!std::isfinite((*m.cloud)[i].x)) continue;
      const Eigen::Vector3f n = (at(u + b, v) - at(u - b, v)).cross(at(u, v + b) - at(u, v - b));
      if (std::abs(n.z()) >= cos_facing * n.norm()) rest->indices.push_back(i);  // NaN neighbours fail
    }
  }
  pcl::SACSegmentation<pcl::PointXYZ> sac;  // RANSAC seeded with a constant (PCL's default): deterministic
  sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setAxis(Eigen::Vector3f::UnitZ());
  sac.setEpsAngle(p_.plane_max_tilt_deg * M_PI / 180.0);
  sac.setDistanceThreshold(p_.plane_threshold_m);
  sac.setMaxIterations(p_.ransac_iterations);
  sac.setInputCloud(m.cloud);
  // Each plane found leaves the pool; it is a support when its inliers spread over min_plane_extent_m both ways
  // (the top of a bottle, a can or a lying bottle's crest is a horizontal patch too, but a small one).
  for (int tries = 0; tries < 2 * p_.max_planes && static_cast<int>(m.planes.size()) < p_.max_planes &&
                      static_cast<int>(rest->indices.size()) >= p_.min_plane_points;
       ++tries) {
    pcl::PointIndices inliers;
    pcl::ModelCoefficients coef;
    sac.setIndices(rest);
    sac.segment(inliers, coef);
    if (static_cast<int>(inliers.indices.size()) < p_.min_plane_points || coef.values.size() != 4) break;
    std::vector<int> left;  // the inliers leave the pool (both lists are sorted)
    left.reserve(rest->indices.size());
    std::set_difference(rest->indices.begin(), rest->indices.end(), inliers.indices.begin(), inliers.indices.end(),
                        std::back_inserter(left));
    rest->indices.swap(left);
    if (horizontalSpread(inliers.indices) < p_.min_plane_extent_m) continue;
    Eigen::Vector4f plane(coef.values[0], coef.values[1], coef.values[2], coef.values[3]);
    plane /= plane.head<3>().norm();
    m.planes.push_back(plane);
    const int k = static_cast<int>(m.planes.size());
    for (int i : inliers.indices) m.grid_plane[static_cast<size_t>((i / w_) / s * gw + (i % w_) / s)] = k;
  }
  planes_ = static_cast<int>(m.planes.size());
}

double DepthSegmenter::horizontalSpread(const std::vector<int>& idx) const {
  Eigen::Vector2d mu = Eigen::Vector2d::Zero();
  for (int i : idx) mu += (*impl_->cloud)[static_cast<size_t>(i)].getVector3fMap().head<2>().cast<double>();
  mu /= static_cast<double>(idx.size());
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (int i : idx) {
    const Eigen::Vector2d e = (*impl_->cloud)[static_cast<size_t>(i)].getVector3fMap().head<2>().cast<double>() - mu;
    C += e * e.transpose();
  }
  C /= static_cast<double>(idx.size());
  return std::sqrt(12.0 * std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(C).eigenvalues()(0)));
}

void DepthSegmenter::buildCloud(const float* depth_m, const CameraIntrinsics& K, const Eigen::Matrix3d& cam_rot) {
  Impl& m = *impl_;
  // 1. The filtered depth, deprojected into the camera's gravity frame (z up).
  cv::medianBlur(cv::Mat(h_, w_, CV_32FC1, const_cast<float*>(depth_m)), m.depth_f, 5);
  const Eigen::Matrix3f R = cam_rot.cast<float>();
  const float far = static_cast<float>(p_.max_range_m);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h_; ++v) {
    const float* z = m.depth_f.ptr<float>(v);
    for (int u = 0; u < w_; ++u) {
      pcl::PointXYZ& q = (*m.cloud)[static_cast<size_t>(v * w_ + u)];
      const float Z = z[u];
      if (!(Z > 0.05f && Z <= far) || (!self_.empty() && self_[static_cast<size_t>(v * w_ + u)])) {
        q.x = q.y = q.z = nan;
        continue;
      }
      const Eigen::Vector3f pc(Z * (u - static_cast<float>(K.cx)) / static_cast<float>(K.fx),
                               Z * (v - static_cast<float>(K.cy)) / static_cast<float>(K.fy), Z);
      q.getVector3fMap() = R * pc;
    }
  }
}

void DepthSegmenter::dropPlanePixels() {
  Impl& m = *impl_;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float noise = static_cast<float>(kMedianNoise * p_.depth_rms_per_m2);
  // The support planes' pixels leave the cloud.
  const int s = p_.plane_stride, gw = (w_ + s - 1) / s, gh = (h_ + s - 1) / s;
  for (int v = 0; v < h_ && planes_ > 0; ++v) {
    for (int u = 0; u < w_; ++u) {
      pcl::PointXYZ& q = (*m.cloud)[static_cast<size_t>(v * w_ + u)];
      if (!std::isfinite(q.x)) continue;
      const Eigen::Vector3f pt = q.getVector3fMap();
      const float band = std::max(static_cast<float>(p_.plane_threshold_m), 2.5f * noise * pt.squaredNorm());
      const int gu = u / s, gv = v / s;
      for (int k = 0; k < planes_; ++k) {
        if (std::abs(m.planes[k].head<3>().dot(pt) + m.planes[k].w()) >= band) continue;
        bool near_inliers = false;  // next to this plane's inliers in the image
        for (int dv = -1; dv <= 1 && !near_inliers; ++dv) {
          for (int du = -1; du <= 1 && !near_inliers; ++du) {
            const int a = gu + du, b = gv + dv;
            near_inliers =
                a >= 0 && b >= 0 && a < gw && b < gh && m.grid_plane[static_cast<size_t>(b * gw + a)] == k + 1;
          }
        }
        if (near_inliers) {
          q.x = q.y = q.z = nan;
          break;
        }
      }
    }
  }
}

void DepthSegmenter::cluster() {
  Impl& m = *impl_;
  // 3. The objects: connected components of the rest.
  auto cmp = std::make_shared<NoiseAwareComparator>(
      static_cast<float>(p_.cluster_tolerance_m),
      3.0f * std::sqrt(2.0f) * static_cast<float>(kMedianNoise * p_.depth_rms_per_m2));
  cmp->setInputCloud(m.cloud);
  pcl::OrganizedConnectedComponentSegmentation<pcl::PointXYZ, pcl::Label> occ(cmp);
  occ.setInputCloud(m.cloud);
  m.clusters.clear();
  m.occ_labels.clear();  // segment() resizes the labels, keeping a previous frame's: they must go first
  occ.segment(m.occ_labels, m.clusters);
}

void DepthSegmenter::voteByColour(const uint8_t* rgb) {
  Impl& m = *impl_;
  // 4. The colour vote of each cluster large enough; the candidates labelled 1 .. n. A cluster that loses the vote
  // but holds min_cluster_px pixels of the colour is split by it: the target merged with its support (a seat too
  // small in view to be found as a plane) or with a hand that holds it.
  m.fraction.clear();
  m.split.setTo(0);
  const uint64_t* table = colour_->data();
  int* lab = labels_.ptr<int>(0);
  uint8_t* split = m.split.ptr<uint8_t>(0);
  bool any_split = false;
  for (const pcl::PointIndices& cluster : m.clusters) {
    const auto& idx = cluster.indices;
    if (static_cast<int>(idx.size()) < p_.min_cluster_px) continue;
    size_t coloured = 0;
    for (int i : idx) coloured += inBox(table, rgb + 3 * static_cast<size_t>(i));
    const double f = static_cast<double>(coloured) / idx.size();
    if (f >= p_.min_colour_fraction) {
      m.fraction.push_back(f);
      const int label = static_cast<int>(m.fraction.size());
      for (int i : idx) lab[i] = label;
    } else if (static_cast<int>(coloured) >= p_.min_cluster_px) {
      for (int i : idx) split[i] = inBox(table, rgb + 3 * static_cast<size_t>(i)) ? 255 : 0;
      any_split = true;
    }
  }
  if (any_split) {
    const int parts = cv::connectedComponents(m.split, m.split_labels, 8, CV_32S);
    const int first = static_cast<int>(m.fraction.size());
    m.fraction.resize(static_cast<size_t>(first + parts - 1), 1.0);
    const int* part = m.split_labels.ptr<int>(0);
    for (size_t i = 0; i < m.split.total(); ++i) {
      if (part[i]) lab[i] = first + part[i];
    }
  }
}

int DepthSegmenter::detectAll(const uint8_t* rgb, const float* depth_m, const CameraIntrinsics& K, double stamp_s,
                              const Eigen::Matrix3d& cam_rot, Candidates& out) {
  Impl& m = *impl_;
  const Eigen::Vector3d up_optical = cam_rot.transpose() * Eigen::Vector3d::UnitZ();
  labels_.setTo(0);
  if (!rgb || !depth_m) return describer_.describeLabels(labels_, 1, depth_m, K, stamp_s, out, up_optical);
  buildCloud(depth_m, K, cam_rot);
  findPlanes();
  dropPlanePixels();
  cluster();
  voteByColour(rgb);
  const int n =
      describer_.describeLabels(labels_, static_cast<int>(m.fraction.size()) + 1, depth_m, K, stamp_s, out, up_optical);
  for (int i = 0; i < n; ++i) {
    Detection& d = out.det[static_cast<size_t>(i)];
    const int label = describer_.keptLabel(i);
    d.colour_fraction = m.fraction[static_cast<size_t>(label - 1)];
    shapeOf(label, K, d);
    d.axis_optical = cam_rot.transpose() * d.axis_optical;
  }
  return n;
}

int DepthSegmenter::nearby(const Eigen::Vector3d& point, double within_m, int u, int v, NearbyObjects& out,
                           double max_radius_m) const {
  const Impl& m = *impl_;
  out.count = 0;
  const bool in_image = u >= 0 && v >= 0 && u < w_ && v < h_;
  const uint32_t own = in_image ? m.occ_labels[static_cast<size_t>(v * w_ + u)].label : ~0u;
  std::array<double, NearbyObjects::kCapacity> dist{};
  for (size_t c = 0; c < m.clusters.size(); ++c) {
    const auto& idx = m.clusters[c].indices;
    if (static_cast<int>(idx.size()) < p_.min_cluster_px || c == own) continue;
    Eigen::Vector3d mu = Eigen::Vector3d::Zero();
    for (int i : idx) mu += (*m.cloud)[static_cast<size_t>(i)].getVector3fMap().cast<double>();
    mu /= static_cast<double>(idx.size());
    const double d = (mu - point).head<2>().norm();
    if (d > within_m) continue;
    NearbyObject o;
    o.centre = mu;
    o.top_m = -std::numeric_limits<double>::infinity();
    for (int i : idx) {
      const Eigen::Vector3d q = (*m.cloud)[static_cast<size_t>(i)].getVector3fMap().cast<double>();
      o.radius_m = std::max(o.radius_m, (q - mu).head<2>().norm());
      o.top_m = std::max(o.top_m, q.z());
    }
    if (o.radius_m > max_radius_m) continue;  // a wall, the floor's far end: not an object beside the target
    int k = std::min(out.count, NearbyObjects::kCapacity - 1);  // insertion by distance, the farthest falls off
    if (out.count == NearbyObjects::kCapacity && d >= dist[static_cast<size_t>(k)]) continue;
    for (; k > 0 && dist[static_cast<size_t>(k - 1)] > d; --k) {
      out.obj[static_cast<size_t>(k)] = out.obj[static_cast<size_t>(k - 1)];
      dist[static_cast<size_t>(k)] = dist[static_cast<size_t>(k - 1)];
    }
    out.obj[static_cast<size_t>(k)] = o;
    dist[static_cast<size_t>(k)] = d;
    out.count = std::min(out.count + 1, NearbyObjects::kCapacity);
  }
  return out.count;
}

void DepthSegmenter::shapeOf(int label, const CameraIntrinsics& K, Detection& d) const {
  const Impl& m = *impl_;
  // The silhouette's principal extents: a rectangle of sides a, b has sigma a / sqrt(12), b / sqrt(12) along them.
  // The label's pixels lie in its box; those without a point (no depth) count in 2-D only.
  Eigen::Vector2d mu = Eigen::Vector2d::Zero();
  Eigen::Vector3d mu3 = Eigen::Vector3d::Zero();
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  Eigen::Matrix3d C3 = Eigen::Matrix3d::Zero();
  long n = 0, n3 = 0;
  for (int pass = 0; pass < 2; ++pass) {  // the means, then the covariances about them
    for (int v = d.bbox_y; v < d.bbox_y + d.bbox_h; ++v) {
      const int* lab = labels_.ptr<int>(v);
      for (int u = d.bbox_x; u < d.bbox_x + d.bbox_w; ++u) {
        if (lab[u] != label) continue;
        const Eigen::Vector2d px(u, v);
        const Eigen::Vector3d p = (*m.cloud)[static_cast<size_t>(v * w_ + u)].getVector3fMap().cast<double>();
        const bool has_point = p.allFinite();
        if (pass == 0) {
          mu += px, ++n;
          if (has_point) mu3 += p, ++n3;
          continue;
        }
        C += (px - mu) * (px - mu).transpose();
        if (has_point) C3 += (p - mu3) * (p - mu3).transpose();
      }
    }
    if (pass == 0) {
      mu /= static_cast<double>(std::max(1L, n));
      mu3 /= static_cast<double>(std::max(1L, n3));
    }
  }
  C /= static_cast<double>(std::max(1L, n));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(C);
  const double scale = std::sqrt(12.0) * (d.hasDepth() ? d.depth_m : NAN) / K.fx;
  d.extent_minor_m = std::sqrt(std::max(0.0, eig.eigenvalues()(0))) * scale;
  d.extent_major_m = std::sqrt(std::max(0.0, eig.eigenvalues()(1))) * scale;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig3(C3);
  d.axis_optical = eig3.eigenvectors().col(2);  // gravity frame here; the caller turns it into the optical frame
  const double tol = 1.0 + p_.shape_tol;
  d.shape_checked = true;
  // Cut by the border or hidden in part by a nearer surface, an object is only not larger than it is.
  const bool cut = d.at_border || d.occluded;
  d.shape_ok = d.extent_minor_m <= tol * width_m_ && d.extent_major_m <= tol * length_m_ &&
               (cut || d.extent_major_m * tol >= width_m_);
}

}  // namespace sag::vision
