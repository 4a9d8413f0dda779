// Near recognition from approach frames (002 III-C-1, 001 III-E): the one entry point that the
// near_recognizer node and sos_near_classify (the lockstep missions' recognizer) both call.
// Per frame: the returns near the target (fixed frame), the floor plane, the small objects
// standing on it, the one nearest the target; then ICP over the frames that saw one and the
// bag-of-words SVM over every model class.
#pragma once

#include "sos_cpp/near/dataset.h"
#include "sos_cpp/near/recognizer.h"
#include "sos_cpp/near/registration.h"
#include "sos_cpp/near/segmentation.h"
#include "sos_cpp/params.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace sos {
namespace near {

// Parameters of the pipeline; YAML names in readNearParams (config/near_recognizer.yaml).
struct NearParams {
  float roi_radius = 0.45f;     // m, the object cluster's centroid within this of the target (far
                                // positions are 20-40 cm off); 0.05-1.0
  int min_points = 200;         // crop points a frame needs, else it did not see the place; 0-100000
  float crop_radius = 0.7f;     // m, returns within this (horizontally, fixed frame) of the target
                                // are segmented, floor included (0 = the whole cloud); 0-5
  float crop_max_z = 0.8f;      // m, fixed-frame height: higher returns are dropped; 0.1-5
  float floor_z = 0.015f;       // m, fixed-frame height: a return above it within roi_radius is
                                // "something there" (n_returns); 0-0.2
  float top_margin = 0.02f;     // m, a cluster reaching within this of segmentation.max_height was
                                // cut by the height band: the foot of something taller; 0-0.5
  // The segmentation the model was trained on (datasetSegmentation: small clusters are kept).
  SegmentationParams segmentation = datasetSegmentation();
  RegistrationParams registration;
};

// Reads every NearParams field from `r` (defaults for absent names) and checks its range;
// throws ParamError naming the first bad one.
NearParams readNearParams(const ParamReader& r, NearParams p = NearParams());
// The names readNearParams reads.
std::vector<std::string> nearParamNames();

// What one frame contributed.
enum class FrameStatus { Used, NoObjectCluster, NoFloor, TooFewPoints, NoFinitePoints, Empty };
// "used", "no_object_cluster", "no_floor", "too_few_points", "no_finite_points", "empty"
const char* toString(FrameStatus s);

// The kind of answer: an object recognized; the place seen but no object cluster there; the
// place not in view (no frame had min_points returns near it); no usable frame at all.
enum class NearStatus { Recognized, NoObject, NoDepth, CouldNotLook };
// "recognized", "no_object", "no_depth", "could_not_look"
const char* toString(NearStatus s);

// A frame and the sensor's pose as tf gives it (translation and quaternion): the crop takes the
// pose in double precision as tf2_eigen builds it, segmentation and ICP in float, so a node fed
// by tf and a tool reading the pose from a PCD's VIEWPOINT compute the same answer.
struct NearFrame {
  Cloud::ConstPtr cloud;                                          // sensor frame, organized or not
  Eigen::Vector3d position = Eigen::Vector3d::Zero();             // sensor origin, fixed frame
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();// sensor axes, fixed frame
  std::string name;                                               // for messages (file, stamp)

  Eigen::Isometry3d pose() const;     // Translation3d * Quaterniond, as tf2::transformToEigen
  Eigen::Affine3f floatPose() const;  // translate, rotate in float, as PCL's VIEWPOINT
};

// A PCD file's cloud with the pose it keeps in VIEWPOINT.
NearFrame viewpointFrame(const Cloud::ConstPtr& cloud, const std::string& name);

struct FrameReport {
  FrameStatus status = FrameStatus::Empty;
  std::string detail;               // the segmenter's sentence for no_floor
  size_t crop_points = 0;           // returns within the crop
  size_t returns = 0;               // of them above floor_z within roi_radius
  SegmentationResult segmentation;  // small-object clusters, sensor frame
  int chosen = -1;                  // the cluster used, index into segmentation.clusters
};

struct NearResult {
  NearStatus status = NearStatus::CouldNotLook;
  std::string message;              // one sentence when not recognized
  std::vector<FrameReport> frames;  // one per input frame, same order
  Cloud::Ptr cloud;                 // registered object cloud, fixed frame (null: none)
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  size_t n_points = 0;              // points of `cloud`
  size_t n_returns = 0;             // FrameReport::returns summed over the frames
  size_t frames_used = 0;
  float roi_radius = 0.0f;          // m, the radius used
  Recognition recognition;          // probabilities of every model class, best over all
  double ms = 0.0;                  // wall clock, whole run
  bool recognized() const { return status == NearStatus::Recognized; }
};

class NearPipeline {
 public:
  // Throws ParamError when `params` are out of range.
  NearPipeline(const NearParams& params, const Recognizer& recognizer);

  // `target` in the fixed frame; `roi_radius` > 0 overrides the parameter for this call (a
  // request's). Never throws for bad frames: each gets its status.
  NearResult run(const std::vector<NearFrame>& frames, const Eigen::Vector3d& target,
                 float roi_radius = 0.0f) const;

  const NearParams& params() const { return params_; }
  const Recognizer& recognizer() const { return recognizer_; }
  const std::vector<std::string>& classes() const { return recognizer_.classes(); }

 private:
  FrameReport examine(const NearFrame& frame, const Eigen::Vector3d& target, float radius) const;
  void classify(const std::vector<Frame>& objects, NearResult* out) const;

  NearParams params_;
  Recognizer recognizer_;
};

}  // namespace near
}  // namespace sos
