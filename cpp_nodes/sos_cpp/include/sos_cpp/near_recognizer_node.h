// The near_recognizer node: keeps the latest camera clouds with their poses, stores approach
// frames on ~capture, and answers sos_msgs/Recognize with sos::near::NearPipeline (the same
// entry point and parameters as sos_near_classify, the lockstep missions' recognizer).
#pragma once

#include "sos_cpp/diagnostics.h"
#include "sos_cpp/near/pipeline.h"

#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sos_msgs/Recognize.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace sos {

// Parameters of the node itself (the pipeline's are near::NearParams); see
// config/near_recognizer.yaml for units and ranges.
struct NearNodeParams {
  std::string model_dir, fixed_frame = "odom", expected_frame;
  int n_frames = 1, buffer_size = 12, max_captures = 8;
  double frame_spacing_deg = 5.0, frame_timeout = 2.0, keep_distance = 0.01, keep_angle_deg = 1.0;
  double capture_wait = 1.0, capture_max_age = 120.0;
  near::NearParams pipeline;
};

// Reads and checks every parameter; throws ParamError naming the first bad or unknown one.
NearNodeParams readNearNodeParams(const ParamReader& r);

class NearRecognizerNode {
 public:
  // Throws ParamError for a bad parameter; a model that cannot be loaded is logged as an
  // ERROR and answered on every request.
  NearRecognizerNode(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  struct StoredFrame {
    // Kept as the message (converted only when asked): 30 Hz conversions would cost a core.
    sensor_msgs::PointCloud2ConstPtr msg;  // sensor frame; null when `problem` says why
    near::NearFrame pose;                  // position and orientation in fixed_frame (no cloud)
    ros::Time stamp;
    std::string frame_id;
    std::string problem;                   // bad input: empty, colourless, no transform, ...
    std::string cause;                     // the problem's kind, for diagnostics' counts
  };
  // Bad input to a request: the status and sentence of the answer.
  struct Refusal {
    std::string status, message;
  };

  void cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg);
  StoredFrame store(const sensor_msgs::PointCloud2ConstPtr& msg);
  bool capture(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  bool recognize(sos_msgs::Recognize::Request& req, sos_msgs::Recognize::Response& res);
  // Fills res or throws Refusal.
  void recognizeOrRefuse(const sos_msgs::Recognize::Request& req, sos_msgs::Recognize::Response& res);
  // The frames to register: the captured ones, else the newest (and older ones by bearing).
  std::vector<StoredFrame> chooseFrames(const Eigen::Vector3d& goal, size_t wanted);
  StoredFrame newestUsable(const ros::Time& not_before, double wait_s);
  Eigen::Vector3d targetInFixedFrame(const geometry_msgs::PointStamped& target);
  void fillAnswer(const near::NearResult& r, const std::vector<std::string>& queries,
                  const std::vector<StoredFrame>& frames, sos_msgs::Recognize::Response& res);
  void publishClusters(const near::FrameReport& f, const StoredFrame& frame);

  ros::NodeHandle nh_, pnh_;
  NearNodeParams params_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  Diagnostics diag_;
  ros::Subscriber cloud_sub_;
  ros::Publisher clusters_pub_, object_pub_;
  ros::ServiceServer service_, capture_service_;

  std::mutex mutex_;
  std::condition_variable cloud_arrived_;
  std::deque<StoredFrame> frames_;    // newest last
  std::deque<StoredFrame> captured_;  // approach frames stored by ~capture, oldest first
  uint32_t next_object_id_ = 0;

  std::unique_ptr<near::NearPipeline> pipeline_;
  std::string model_problem_;
};

}  // namespace sos
