#include "sos_cpp/near/segmentation.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/statistical_outlier_removal.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <algorithm>
#include <cmath>

namespace sos {
namespace near {

Segmenter::Segmenter(const SegmentationParams& params) : params_(params) {}

namespace {

// Component of v orthogonal to the unit normal n.
inline Eigen::Vector3f horizontal(const Eigen::Vector3f& v, const Eigen::Vector3f& n) {
  return v - n * n.dot(v);
}

}  // namespace

SegmentationResult Segmenter::segment(const Cloud& input, const Roi& roi) const {
  Stopwatch watch;
  SegmentationResult result;
  Cloud::Ptr finite = finitePoints(input);
  result.input_points = finite->size();

  Cloud::Ptr cloud = voxelDownsample(finite, params_.voxel_leaf);
  if (cloud->size() < 3) throw InputError("the cloud has fewer than 3 points");

  pcl::SACSegmentation<PointT> sac;
  sac.setOptimizeCoefficients(true);
  sac.setMethodType(pcl::SAC_RANSAC);
  sac.setDistanceThreshold(params_.plane_distance);
  sac.setMaxIterations(params_.plane_iterations);
  if (params_.up.norm() > 0.5f) {
    sac.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    sac.setAxis(params_.up.normalized());
    sac.setEpsAngle(params_.max_tilt_deg * static_cast<float>(M_PI) / 180.0f);
  } else {
    sac.setModelType(pcl::SACMODEL_PLANE);
  }
  sac.setInputCloud(cloud);
  pcl::PointIndices inliers;
  pcl::ModelCoefficients coefficients;
  sac.segment(inliers, coefficients);
  if (inliers.indices.empty() || coefficients.values.size() != 4) {
    throw InputError("no dominant plane (floor) found in the cloud");
  }
  Eigen::Vector4f plane(coefficients.values[0], coefficients.values[1], coefficients.values[2],
                        coefficients.values[3]);
  plane /= plane.head<3>().norm();
  // Orient the normal towards the sensor (the origin of a sensor-frame cloud) so that
  // "above the floor" is a positive distance.
  if (plane[3] < 0.0f) plane = -plane;
  result.plane = plane;
  result.plane_inliers = inliers.indices.size();
  const Eigen::Vector3f n = plane.head<3>();

  // Candidate object points: above the plane band, below max_height, inside the ROI.
  Cloud::Ptr above(new Cloud);
  above->reserve(cloud->size() - inliers.indices.size());
  const Eigen::Vector3f roi_h = horizontal(roi.center, n);
  for (const auto& p : cloud->points) {
    const float h = n.dot(p.getVector3fMap()) + plane[3];
    const float r2 = p.getVector3fMap().squaredNorm();
    const float band =
        std::max(params_.min_height, params_.noise_sigmas * params_.depth_noise_k * r2);
    if (h <= band || h > params_.max_height) continue;
    if (roi.radius > 0.0f &&
        (horizontal(p.getVector3fMap(), n) - roi_h).norm() > roi.radius) {
      continue;
    }
    above->push_back(p);
  }
  if (params_.sor_mean_k > 0 && above->size() > static_cast<size_t>(params_.sor_mean_k)) {
    Cloud::Ptr denoised(new Cloud);
    pcl::StatisticalOutlierRemoval<PointT> sor;
    sor.setInputCloud(above);
    sor.setMeanK(params_.sor_mean_k);
    sor.setStddevMulThresh(params_.sor_stddev);
    sor.filter(*denoised);
    above = denoised;
  }
  if (above->empty()) {
    result.ms = watch.ms();
    return result;
  }

  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
  tree->setInputCloud(above);
  std::vector<pcl::PointIndices> groups;
  pcl::EuclideanClusterExtraction<PointT> ece;
  ece.setClusterTolerance(params_.cluster_tolerance);
  ece.setMinClusterSize(params_.min_cluster_points);
  ece.setMaxClusterSize(params_.max_cluster_points);
  ece.setSearchMethod(tree);
  ece.setInputCloud(above);
  ece.extract(groups);

  for (const auto& g : groups) {
    Cluster c;
    c.cloud.reset(new Cloud);
    c.cloud->reserve(g.indices.size());
    float low = std::numeric_limits<float>::max(), high = -low;
    c.min.setConstant(std::numeric_limits<float>::max());
    c.max.setConstant(-std::numeric_limits<float>::max());
    Eigen::Vector3f sum = Eigen::Vector3f::Zero();
    for (int i : g.indices) {
      const PointT& p = (*above)[i];
      const Eigen::Vector3f v = p.getVector3fMap();
      c.cloud->push_back(p);
      sum += v;
      c.min = c.min.cwiseMin(v);
      c.max = c.max.cwiseMax(v);
      const float h = n.dot(v) + plane[3];
      low = std::min(low, h);
      high = std::max(high, h);
    }
    c.centroid = sum / static_cast<float>(g.indices.size());
    c.height = high;
    // Walls, furniture and floating clutter are not small objects standing on the floor.
    if (low > params_.max_base_gap) continue;
    if (c.size().maxCoeff() > params_.max_extent) continue;
    c.cloud->header = input.header;
    c.cloud->width = c.cloud->size();
    c.cloud->height = 1;
    result.clusters.push_back(c);
  }
  std::sort(result.clusters.begin(), result.clusters.end(),
            [](const Cluster& a, const Cluster& b) { return a.cloud->size() > b.cloud->size(); });
  result.ms = watch.ms();
  return result;
}

int nearestCluster(const SegmentationResult& result, const Eigen::Vector3f& point,
                   float max_distance) {
  const Eigen::Vector3f n = result.plane.head<3>();
  int best = -1;
  float best_d = max_distance;
  for (size_t i = 0; i < result.clusters.size(); ++i) {
    const float d = horizontal(result.clusters[i].centroid - point, n).norm();
    if (d <= best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  return best;
}

}  // namespace near
}  // namespace sos
