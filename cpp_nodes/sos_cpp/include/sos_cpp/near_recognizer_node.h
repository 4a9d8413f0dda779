// The near_recognizer node: keeps the latest camera clouds with their odometry poses and answers
// sos_msgs/Recognize by segmenting around the target, registering k frames and classifying.
#pragma once

#include "sos_cpp/near/recognizer.h"
#include "sos_cpp/near/registration.h"
#include "sos_cpp/near/segmentation.h"

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sos_msgs/Recognize.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <deque>
#include <memory>
#include <mutex>
#include <string>

namespace sos {

class NearRecognizerNode {
 public:
  NearRecognizerNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  struct StoredFrame {
    // Kept as the message (converted only when asked): 30 Hz conversions would cost a core.
    sensor_msgs::PointCloud2ConstPtr msg;  // sensor frame; null when `problem` says why
    Eigen::Affine3f pose;        // sensor frame in fixed_frame_
    ros::Time stamp;
    std::string frame_id;
    std::string problem;         // bad input: empty, colourless, no transform, ...
  };

  void readParameters();
  void cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg);
  bool recognize(sos_msgs::Recognize::Request& req, sos_msgs::Recognize::Response& res);
  // Fills res or throws std::runtime_error with the sentence for res.result.error.
  void recognizeOrThrow(const sos_msgs::Recognize::Request& req,
                        sos_msgs::Recognize::Response& res);
  void publishClusters(const near::SegmentationResult& seg, const std::string& frame_id,
                       const ros::Time& stamp, int chosen);

  ros::NodeHandle nh_, pnh_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  ros::Subscriber cloud_sub_;
  ros::Publisher clusters_pub_, object_pub_;
  ros::ServiceServer service_;

  std::mutex mutex_;
  std::deque<StoredFrame> frames_;
  uint32_t next_object_id_ = 0;

  std::unique_ptr<near::Recognizer> recognizer_;
  std::string model_problem_;

  // Parameters (see config/near_recognizer.yaml for units and ranges).
  std::string model_dir_, fixed_frame_, expected_frame_;
  double roi_radius_ = 0.3, frame_timeout_ = 2.0, frame_spacing_deg_ = 5.0;
  double keep_distance_ = 0.01, keep_angle_deg_ = 1.0;
  int n_frames_ = 1, buffer_size_ = 12;
  near::SegmentationParams segmentation_;
  near::RegistrationParams registration_;
};

}  // namespace sos
