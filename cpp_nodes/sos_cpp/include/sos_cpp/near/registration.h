// Multi-frame registration of one object's clouds while the robot approaches it (001 III-E):
// each frame is placed by its odometry pose, then refined by ICP against the clouds so far.
#pragma once

#include "sos_cpp/near/cloud.h"

#include <Eigen/Geometry>

#include <vector>

namespace sos {
namespace near {

struct Frame {
  Cloud::Ptr cloud;                                   // the object, in the sensor frame
  Eigen::Affine3f pose = Eigen::Affine3f::Identity(); // sensor frame in the fixed (odom) frame
};

struct RegistrationParams {
  int max_iterations = 40;               // ICP iterations per frame
  float max_correspondence = 0.03f;      // m, ICP pairing distance (odometry error bound)
  float voxel_leaf = 0.003f;             // m, merged-cloud downsampling (0 = off)
  float max_fitness = 0.0004f;           // m^2, worse mean squared error: keep odometry pose
};

struct RegistrationResult {
  Cloud::Ptr merged;                 // in the fixed frame
  std::vector<double> fitness;       // ICP mean squared error per frame (0 for the first)
  std::vector<bool> icp_accepted;    // false: ICP diverged, the odometry pose was used
  std::vector<Eigen::Affine3f> poses;// refined sensor poses
  double ms = 0.0;
};

// Throws InputError when `frames` is empty or a frame has no finite point.
RegistrationResult registerFrames(const std::vector<Frame>& frames,
                                  const RegistrationParams& params = RegistrationParams());

// The pose a PCD file stores in its VIEWPOINT field (sensor origin and orientation).
Eigen::Affine3f sensorPose(const Cloud& cloud);

}  // namespace near
}  // namespace sos
