#include "sos_cpp/near/registration.h"

#include <pcl/common/transforms.h>
#include <pcl/registration/icp.h>

namespace sos {
namespace near {

Eigen::Affine3f sensorPose(const Cloud& cloud) {
  Eigen::Affine3f t = Eigen::Affine3f::Identity();
  t.translate(cloud.sensor_origin_.head<3>());
  t.rotate(cloud.sensor_orientation_);
  return t;
}

RegistrationResult registerFrames(const std::vector<Frame>& frames,
                                  const RegistrationParams& params) {
  Stopwatch watch;
  if (frames.empty()) throw InputError("no frames to register");
  RegistrationResult r;
  r.merged.reset(new Cloud);
  for (size_t i = 0; i < frames.size(); ++i) {
    if (!frames[i].cloud) throw InputError("frame " + std::to_string(i) + " has no cloud");
    Cloud::Ptr finite = finitePoints(*frames[i].cloud);
    Cloud::Ptr guess(new Cloud);
    pcl::transformPointCloud(*finite, *guess, frames[i].pose);
    if (i == 0) {
      *r.merged += *guess;
      r.fitness.push_back(0.0);
      r.icp_accepted.push_back(true);
      r.poses.push_back(frames[i].pose);
      continue;
    }
    pcl::IterativeClosestPoint<PointT, PointT> icp;
    icp.setInputSource(guess);
    icp.setInputTarget(r.merged);
    icp.setMaxCorrespondenceDistance(params.max_correspondence);
    icp.setMaximumIterations(params.max_iterations);
    icp.setTransformationEpsilon(1e-8);
    icp.setEuclideanFitnessEpsilon(1e-8);
    Cloud aligned;
    icp.align(aligned);
    const double fitness = icp.getFitnessScore(params.max_correspondence);
    const bool ok = icp.hasConverged() && fitness <= params.max_fitness;
    r.fitness.push_back(fitness);
    r.icp_accepted.push_back(ok);
    if (ok) {
      const Eigen::Affine3f correction(icp.getFinalTransformation());
      r.poses.push_back(correction * frames[i].pose);
      *r.merged += aligned;
    } else {
      r.poses.push_back(frames[i].pose);
      *r.merged += *guess;
    }
  }
  if (frames.size() > 1) r.merged = voxelDownsample(r.merged, params.voxel_leaf);
  // The merged cloud is in the fixed frame; its "sensor" is the last viewpoint (normals).
  r.merged->sensor_origin_.head<3>() = r.poses.back().translation();
  r.merged->sensor_origin_[3] = 0.0f;
  r.merged->sensor_orientation_ = Eigen::Quaternionf(r.poses.back().rotation());
  r.merged->width = r.merged->size();
  r.merged->height = 1;
  r.ms = watch.ms();
  return r;
}

}  // namespace near
}  // namespace sos
