// Objects standing on the dominant plane (002 III-C-1): RANSAC plane, statistical outlier
// removal, Euclidean clustering, optionally restricted to a region around an expected position.
#pragma once

#include "sos_cpp/near/cloud.h"

#include <Eigen/Core>

#include <vector>

namespace sos {
namespace near {

struct SegmentationParams {
  float voxel_leaf = 0.005f;          // m, downsampling before RANSAC (0 = off); range 0-0.02
  float plane_distance = 0.015f;      // m, RANSAC inlier band around the plane; range 0.005-0.05
  int plane_iterations = 300;         // RANSAC iterations; range 50-5000
  // Expected plane normal in the cloud's frame (e.g. base_link z seen from the camera); zero
  // = unknown, take the dominant plane of any orientation.
  Eigen::Vector3f up = Eigen::Vector3f::Zero();
  float max_tilt_deg = 15.0f;         // deg, allowed angle between plane normal and `up`
  // A point belongs to an object when it is higher above the plane than
  // max(min_height, noise_sigmas * depth_noise_k * range^2): the Kinect's depth noise grows with
  // the square of the range, so thin objects survive near the camera and floor noise far away
  // does not become objects.
  float min_height = 0.008f;          // m; range 0.003-0.03
  float depth_noise_k = 0.0012f;      // 1/m, sigma_z = k z^2 (catkin_ws_config/kinect.yaml)
  float noise_sigmas = 3.0f;
  int sor_mean_k = 20;                // neighbours for statistical outlier removal (0 = off)
  float sor_stddev = 1.5f;            // drop points farther than mean + k * sigma
  float cluster_tolerance = 0.02f;    // m, Euclidean clustering distance; range 0.005-0.05
  int min_cluster_points = 40;        // points (after downsampling)
  int max_cluster_points = 60000;     // points
  float max_height = 0.6f;            // m above the plane: small floor objects only
  float max_extent = 0.6f;            // m, largest side of a cluster's box
  float max_base_gap = 0.04f;         // m, lowest point to plane: the object stands on it
};

// Horizontal disc around an expected object position (a ground point of the far guess).
struct Roi {
  Eigen::Vector3f center = Eigen::Vector3f::Zero();
  float radius = 0.0f;  // m, 0 = whole cloud
};

struct Cluster {
  Cloud::Ptr cloud;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  Eigen::Vector3f min = Eigen::Vector3f::Zero();
  Eigen::Vector3f max = Eigen::Vector3f::Zero();
  float height = 0.0f;  // m, highest point above the plane
  Eigen::Vector3f size() const { return max - min; }
};

struct SegmentationResult {
  Eigen::Vector4f plane = Eigen::Vector4f::Zero();  // n.x, n.y, n.z, d; n points to the sensor
  size_t plane_inliers = 0;                          // in the downsampled cloud
  size_t input_points = 0;                           // finite points before downsampling
  std::vector<Cluster> clusters;                     // largest first
  double ms = 0.0;
};

class Segmenter {
 public:
  explicit Segmenter(const SegmentationParams& params = SegmentationParams());

  // `cloud` is in the sensor frame (sensor at the origin, e.g. camera_rgb_optical_frame).
  // Throws InputError for empty/all-NaN clouds and when no plane is found.
  SegmentationResult segment(const Cloud& cloud, const Roi& roi = Roi()) const;

  const SegmentationParams& params() const { return params_; }

 private:
  SegmentationParams params_;
};

// Index of the cluster whose centroid is closest (horizontally, in the plane) to `point`,
// or -1 when there is none within `max_distance` (m).
int nearestCluster(const SegmentationResult& result, const Eigen::Vector3f& point,
                   float max_distance);

}  // namespace near
}  // namespace sos
