// Labelled PCD folders for training and benchmarks: ROOT/<class>/<sample>.pcd (one frame) or
// ROOT/<class>/<sample>/*.pcd (frames of one approach, in name order). Each PCD is a scene in
// the camera frame; its VIEWPOINT holds the camera pose in the odometry frame.
#pragma once

#include "sos_cpp/near/registration.h"
#include "sos_cpp/near/segmentation.h"

#include <string>
#include <vector>

namespace sos {
namespace near {

struct Sample {
  std::string label;
  std::string name;                 // path relative to ROOT
  std::vector<std::string> frames;  // PCD paths
};

// Throws InputError when `root` is not a directory or holds fewer than two classes.
std::vector<Sample> listDataset(const std::string& root, std::vector<std::string>* classes);

// "up" for a PCD frame: the odometry z axis seen from the camera when VIEWPOINT carries an
// orientation, else -y (an upright optical frame, as in PCL's sample data).
Eigen::Vector3f upInSensorFrame(const Cloud& cloud);

// Segmentation for dataset views: each crop shows one object, so small clusters are kept
// (a lying AA battery 1.6 m away has a dozen voxels above the noise band).
inline SegmentationParams datasetSegmentation() {
  SegmentationParams p;
  p.min_cluster_points = 10;
  return p;
}

struct SampleCloud {
  Cloud::Ptr object;             // registered object cloud, odometry frame
  size_t n_frames = 0;
  double segmentation_ms = 0.0;  // sum over frames
  double registration_ms = 0.0;
};

// Loads up to `max_frames` frames of `sample`, takes the largest object standing on the
// floor in each (when `segment`; else the whole frame is the object) and registers them.
// Throws InputError when a frame is unreadable or shows no object.
SampleCloud loadSample(const Sample& sample, size_t max_frames, bool segment,
                       const SegmentationParams& seg, const RegistrationParams& reg);

}  // namespace near
}  // namespace sos
