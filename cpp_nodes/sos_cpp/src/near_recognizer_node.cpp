#include "sos_cpp/near_recognizer_node.h"

#include <pcl/common/centroid.h>
#include <pcl_conversions/pcl_conversions.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/MarkerArray.h>

#include "sos_cpp/tf_wait.h"

#include <cmath>

namespace sos {

namespace {

template <typename T>
T param(ros::NodeHandle& pnh, const std::string& name, const T& fallback) {
  T value;
  pnh.param<T>(name, value, fallback);
  return value;
}

}  // namespace

NearRecognizerNode::NearRecognizerNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {
  readParameters();
  if (model_dir_.empty()) {
    model_problem_ = "no model: set ~model_dir to a directory made by ./sos train near";
  } else {
    try {
      recognizer_.reset(new near::Recognizer(near::Recognizer::load(model_dir_)));
      ROS_INFO("near_recognizer: model %s with %zu classes", model_dir_.c_str(),
               recognizer_->classes().size());
    } catch (const near::ModelError& e) {
      model_problem_ = e.what();
    }
  }
  if (!model_problem_.empty()) ROS_ERROR("near_recognizer: %s", model_problem_.c_str());
  cloud_sub_ = nh_.subscribe("camera/depth_registered/points", 2,
                             &NearRecognizerNode::cloudCallback, this);
  clusters_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("near/clusters", 1, true);
  object_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("near/object_cloud", 1, true);
  service_ = nh_.advertiseService("recognize", &NearRecognizerNode::recognize, this);
}

void NearRecognizerNode::readParameters() {
  model_dir_ = param<std::string>(pnh_, "model_dir", "");
  fixed_frame_ = param<std::string>(pnh_, "fixed_frame", "odom");
  expected_frame_ = param<std::string>(pnh_, "expected_frame", "");
  roi_radius_ = param(pnh_, "roi_radius", 0.3);
  n_frames_ = param(pnh_, "n_frames", 1);
  frame_spacing_deg_ = param(pnh_, "frame_spacing_deg", 5.0);
  frame_timeout_ = param(pnh_, "frame_timeout", 2.0);
  buffer_size_ = param(pnh_, "buffer_size", 12);
  keep_distance_ = param(pnh_, "keep_distance", 0.01);
  keep_angle_deg_ = param(pnh_, "keep_angle_deg", 1.0);
  auto& s = segmentation_;
  s.voxel_leaf = static_cast<float>(param(pnh_, "segmentation/voxel_leaf", double(s.voxel_leaf)));
  s.plane_distance =
      static_cast<float>(param(pnh_, "segmentation/plane_distance", double(s.plane_distance)));
  s.max_tilt_deg =
      static_cast<float>(param(pnh_, "segmentation/max_tilt_deg", double(s.max_tilt_deg)));
  s.cluster_tolerance = static_cast<float>(
      param(pnh_, "segmentation/cluster_tolerance", double(s.cluster_tolerance)));
  s.min_cluster_points = param(pnh_, "segmentation/min_cluster_points", s.min_cluster_points);
  s.max_height = static_cast<float>(param(pnh_, "segmentation/max_height", double(s.max_height)));
  auto& r = registration_;
  r.max_correspondence = static_cast<float>(
      param(pnh_, "registration/max_correspondence", double(r.max_correspondence)));
  r.max_iterations = param(pnh_, "registration/max_iterations", r.max_iterations);
  if (n_frames_ < 1 || n_frames_ > buffer_size_) {
    ROS_WARN("near_recognizer: ~n_frames=%d outside 1..~buffer_size=%d; using 1", n_frames_,
             buffer_size_);
    n_frames_ = 1;
  }
  if (roi_radius_ <= 0.0) {
    ROS_WARN("near_recognizer: ~roi_radius must be positive; using 0.3 m");
    roi_radius_ = 0.3;
  }
}

void NearRecognizerNode::cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg) {
  StoredFrame f;
  f.stamp = msg->header.stamp;
  f.frame_id = msg->header.frame_id;
  bool has_rgb = false, has_xyz = false;
  for (const auto& field : msg->fields) {
    if (field.name == "rgb" || field.name == "rgba") has_rgb = true;
    if (field.name == "z") has_xyz = true;
  }
  if (msg->width * msg->height == 0) {
    f.problem = "the latest cloud is empty";
  } else if (!has_xyz) {
    f.problem = "the latest cloud has no x y z fields";
  } else if (!has_rgb) {
    f.problem = "the latest cloud has no colour (rgb field); recognition needs RGB-D";
  } else if (!expected_frame_.empty() && f.frame_id != expected_frame_) {
    f.problem = "the latest cloud is in frame '" + f.frame_id + "', expected '" +
                expected_frame_ + "'";
  } else {
    try {
      auto t = tf_buffer_.lookupTransform(fixed_frame_, f.frame_id, f.stamp, tfWait(f.stamp, 0.1));
      f.pose = Eigen::Affine3f(tf2::transformToEigen(t).matrix().cast<float>());
      f.msg = msg;
    } catch (const tf2::TransformException& e) {
      f.problem = "the latest cloud's frame '" + f.frame_id + "' has no transform to '" +
                  fixed_frame_ + "': " + e.what();
    }
  }
  std::lock_guard<std::mutex> lock(mutex_);
  // A camera that has not moved adds no view: the newest replaces the last one kept, so the
  // buffer holds distinct viewpoints (~10 MB per VGA cloud) for multi-frame registration.
  if (!frames_.empty() && frames_.back().msg && f.msg) {
    const Eigen::Affine3f d = frames_.back().pose.inverse() * f.pose;
    const double angle = Eigen::AngleAxisf(d.rotation()).angle() * 180.0 / M_PI;
    if (d.translation().norm() < keep_distance_ && angle < keep_angle_deg_) frames_.pop_back();
  }
  frames_.push_back(f);
  while (static_cast<int>(frames_.size()) > buffer_size_) frames_.pop_front();
}

bool NearRecognizerNode::recognize(sos_msgs::Recognize::Request& req,
                                   sos_msgs::Recognize::Response& res) {
  res.result.object_id = next_object_id_++;
  res.result.header.frame_id = fixed_frame_;
  res.result.header.stamp = ros::Time::now();
  try {
    recognizeOrThrow(req, res);
    res.result.success = true;
  } catch (const std::exception& e) {
    // Bad input is an answer, not a crash: the caller reads `error` and the node serves on.
    res.result.success = false;
    res.result.error = e.what();
    ROS_WARN("near_recognizer: %s", e.what());
  }
  return true;
}

void NearRecognizerNode::recognizeOrThrow(const sos_msgs::Recognize::Request& req,
                                          sos_msgs::Recognize::Response& res) {
  using std::runtime_error;
  if (!recognizer_) throw runtime_error(model_problem_);
  std::vector<std::string> queries = req.queries;
  if (queries.empty()) queries = recognizer_->classes();
  std::vector<StoredFrame> frames;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    frames.assign(frames_.rbegin(), frames_.rend());  // newest first
  }
  if (frames.empty()) {
    throw runtime_error("no cloud received on " + cloud_sub_.getTopic());
  }
  const StoredFrame& newest = frames.front();
  if (!newest.problem.empty()) throw runtime_error(newest.problem);
  const double age = (ros::Time::now() - newest.stamp).toSec();
  if (frame_timeout_ > 0 && age > frame_timeout_) {
    throw runtime_error("the latest cloud is " + std::to_string(age) + " s old");
  }
  if (req.target.header.frame_id.empty()) throw runtime_error("the target has no frame_id");
  Eigen::Vector3f goal;
  try {
    // Time 0: the latest transform; a target is a place, not a moment.
    auto t = tf_buffer_.lookupTransform(fixed_frame_, req.target.header.frame_id, ros::Time(0),
                                        ros::Duration(0.2));
    const Eigen::Vector3d p(req.target.point.x, req.target.point.y, req.target.point.z);
    goal = (tf2::transformToEigen(t) * p).cast<float>();
  } catch (const tf2::TransformException& e) {
    throw runtime_error("cannot express the target (frame '" + req.target.header.frame_id +
                        "') in '" + fixed_frame_ + "': " + e.what());
  }
  const float radius = req.roi_radius > 0 ? req.roi_radius : static_cast<float>(roi_radius_);
  const size_t wanted = req.n_frames > 0 ? req.n_frames : static_cast<size_t>(n_frames_);

  // Frames at least frame_spacing_deg apart as seen from the target, newest first.
  std::vector<const StoredFrame*> chosen;
  double last_bearing = 0.0;
  for (const auto& f : frames) {
    if (chosen.size() >= wanted) break;
    if (!f.problem.empty() || !f.msg) continue;
    const Eigen::Vector3f d = f.pose.translation() - goal;
    const double bearing = std::atan2(d.y(), d.x()) * 180.0 / M_PI;
    if (!chosen.empty()) {
      double diff = std::fabs(bearing - last_bearing);
      diff = std::min(diff, 360.0 - diff);
      if (diff < frame_spacing_deg_) continue;
    }
    chosen.push_back(&f);
    last_bearing = bearing;
  }

  std::vector<near::Frame> objects;
  for (size_t i = 0; i < chosen.size(); ++i) {
    const StoredFrame& f = *chosen[i];
    near::SegmentationParams p = segmentation_;
    p.up = f.pose.rotation().transpose() * Eigen::Vector3f::UnitZ();
    near::Roi roi;
    roi.center = f.pose.inverse() * goal;
    roi.radius = radius;
    near::Cloud cloud;
    pcl::fromROSMsg(*f.msg, cloud);
    near::SegmentationResult seg = near::Segmenter(p).segment(cloud, roi);
    const int k = near::nearestCluster(seg, roi.center, radius);
    if (i == 0) publishClusters(seg, f.frame_id, f.stamp, k);
    if (k < 0) {
      if (i == 0) {
        throw runtime_error("no object within " + std::to_string(radius) + " m of (" +
                            std::to_string(goal.x()) + ", " + std::to_string(goal.y()) +
                            ") in " + fixed_frame_);
      }
      continue;  // an older frame that missed the object adds nothing
    }
    objects.push_back(near::Frame{seg.clusters[k].cloud, f.pose});
  }
  near::RegistrationResult reg = near::registerFrames(objects, registration_);
  near::Recognition rec = recognizer_->recognize(*reg.merged);
  std::vector<double> probs = recognizer_->queryProbabilities(rec, queries);

  Eigen::Vector4f c;
  pcl::compute3DCentroid(*reg.merged, c);
  auto& out = res.result;
  out.header.stamp = newest.stamp;
  out.position.x = c.x();
  out.position.y = c.y();
  out.position.z = c.z();
  out.classes = queries;
  size_t best = 0;
  for (size_t i = 0; i < probs.size(); ++i) {
    out.probabilities.push_back(static_cast<float>(probs[i]));
    if (probs[i] > probs[best]) best = i;
  }
  out.best_class = queries[best];
  out.confidence = static_cast<float>(probs[best]);
  out.n_points = static_cast<uint32_t>(reg.merged->size());
  out.n_frames = static_cast<uint32_t>(objects.size());
  pcl::toROSMsg(*reg.merged, res.cloud);
  res.cloud.header = out.header;
  object_pub_.publish(res.cloud);
}

void NearRecognizerNode::publishClusters(const near::SegmentationResult& seg,
                                         const std::string& frame_id, const ros::Time& stamp,
                                         int chosen) {
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  markers.markers.push_back(clear);
  for (size_t i = 0; i < seg.clusters.size(); ++i) {
    const auto& cl = seg.clusters[i];
    visualization_msgs::Marker m;
    m.header.frame_id = frame_id;
    m.header.stamp = stamp;
    m.ns = "near_clusters";
    m.id = static_cast<int>(i);
    m.type = visualization_msgs::Marker::CUBE;
    m.action = visualization_msgs::Marker::ADD;
    const Eigen::Vector3f mid = 0.5f * (cl.min + cl.max), size = cl.size();
    m.pose.position.x = mid.x();
    m.pose.position.y = mid.y();
    m.pose.position.z = mid.z();
    m.pose.orientation.w = 1.0;
    m.scale.x = std::max(size.x(), 0.01f);
    m.scale.y = std::max(size.y(), 0.01f);
    m.scale.z = std::max(size.z(), 0.01f);
    const bool picked = static_cast<int>(i) == chosen;
    m.color.r = picked ? 0.1f : 0.9f;
    m.color.g = picked ? 0.9f : 0.6f;
    m.color.b = 0.1f;
    m.color.a = 0.5f;
    markers.markers.push_back(m);
  }
  clusters_pub_.publish(markers);
}

}  // namespace sos
