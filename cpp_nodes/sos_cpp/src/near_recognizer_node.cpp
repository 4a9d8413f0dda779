#include "sos_cpp/near_recognizer_node.h"

#include <pcl_conversions/pcl_conversions.h>
#include <tf2_eigen/tf2_eigen.h>
#include <visualization_msgs/MarkerArray.h>

#include "sos_cpp/ros_params.h"
#include "sos_cpp/tf_wait.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

namespace sos {

namespace {

using Msg = sos_msgs::RecognitionResult;

const std::vector<std::string> kNodeNames = {
    "model_dir", "fixed_frame", "expected_frame", "n_frames", "frame_spacing_deg",
    "frame_timeout", "buffer_size", "keep_distance", "keep_angle_deg", "capture_wait",
    "capture_max_age", "max_captures",
    "classes", "model_problem"};  // what the node reports (a respawned node finds them set)

std::string fmt(double v, int precision = 3) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

near::NearFrame poseOf(const geometry_msgs::TransformStamped& t) {
  near::NearFrame f;
  const auto& p = t.transform.translation;
  const auto& q = t.transform.rotation;
  f.position = Eigen::Vector3d(p.x, p.y, p.z);
  f.orientation = Eigen::Quaterniond(q.w, q.x, q.y, q.z);
  return f;
}

}  // namespace

NearNodeParams readNearNodeParams(const ParamReader& r) {
  NearNodeParams p;
  r.get("model_dir", &p.model_dir);
  r.get("fixed_frame", &p.fixed_frame);
  r.get("expected_frame", &p.expected_frame);
  if (p.fixed_frame.empty()) throw ParamError(params::describe(r, "fixed_frame") + " is empty");
  params::number(r, "n_frames", &p.n_frames, 1, 6);
  params::number(r, "buffer_size", &p.buffer_size, 1, 30);
  params::number(r, "max_captures", &p.max_captures, 1, 30);
  params::number(r, "frame_spacing_deg", &p.frame_spacing_deg, 0.0, 30.0, "deg");
  params::number(r, "frame_timeout", &p.frame_timeout, 0.0, 60.0, "s");
  params::number(r, "keep_distance", &p.keep_distance, 0.0, 1.0, "m");
  params::number(r, "keep_angle_deg", &p.keep_angle_deg, 0.0, 30.0, "deg");
  params::number(r, "capture_wait", &p.capture_wait, 0.0, 10.0, "s");
  params::number(r, "capture_max_age", &p.capture_max_age, 1.0, 3600.0, "s");
  if (p.n_frames > p.buffer_size) {
    throw ParamError(params::describe(r, "n_frames") + " = " + std::to_string(p.n_frames) +
                     " exceeds ~buffer_size = " + std::to_string(p.buffer_size));
  }
  p.pipeline = near::readNearParams(r);
  std::vector<std::string> known = kNodeNames;
  for (const auto& n : near::nearParamNames()) known.push_back(n);
  const auto extra = params::unknown(r, known);
  if (!extra.empty()) {
    throw ParamError("unknown " + params::describe(r, extra.front()) +
                     " (config/near_recognizer.yaml lists the parameters)");
  }
  return p;
}

NearRecognizerNode::NearRecognizerNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_), diag_(nh) {
  params_ = readNearNodeParams(RosParams(pnh_));
  if (params_.model_dir.empty()) {
    model_problem_ = "no model: set ~model_dir to a directory made by ./sos train near";
  } else {
    try {
      pipeline_.reset(new near::NearPipeline(params_.pipeline, near::Recognizer::load(params_.model_dir)));
      ROS_INFO("near_recognizer: model %s with %zu classes, ROI %.2f m", params_.model_dir.c_str(),
               pipeline_->classes().size(), params_.pipeline.roi_radius);
      diag_.model("BoW + SVM, " + std::to_string(pipeline_->classes().size()) + " classes", params_.model_dir);
    } catch (const near::ModelError& e) {
      model_problem_ = "cannot load the model in " + params_.model_dir + ": " + e.what();
    }
  }
  // What it can recognise, for the executive to check a goal's queries against (empty with
  // ~model_problem saying why when there is no model).
  pnh_.setParam("classes", pipeline_ ? pipeline_->classes() : std::vector<std::string>());
  pnh_.setParam("model_problem", model_problem_);
  if (!model_problem_.empty()) {
    ROS_ERROR("near_recognizer: %s", model_problem_.c_str());
    diag_.setProblem(model_problem_);
  }
  diag_.expect("cloud");
  cloud_sub_ = nh_.subscribe("camera/depth_registered/points", 2,
                             &NearRecognizerNode::cloudCallback, this);
  clusters_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("near/clusters", 1, true);
  object_pub_ = nh_.advertise<sensor_msgs::PointCloud2>("near/object_cloud", 1, true);
  service_ = nh_.advertiseService("recognize", &NearRecognizerNode::recognize, this);
  capture_service_ = pnh_.advertiseService("capture", &NearRecognizerNode::capture, this);
}

NearRecognizerNode::StoredFrame NearRecognizerNode::store(const sensor_msgs::PointCloud2ConstPtr& msg) {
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
    f.cause = "empty";
  } else if (!has_xyz) {
    f.problem = "the latest cloud has no x y z fields";
    f.cause = "no xyz";
  } else if (!has_rgb) {
    f.problem = "the latest cloud has no colour (rgb field); recognition needs RGB-D";
    f.cause = "no rgb";
  } else if (msg->data.size() < static_cast<size_t>(msg->row_step) * msg->height) {
    f.problem = "the latest cloud is truncated (data shorter than row_step x height)";
    f.cause = "truncated";
  } else if (!params_.expected_frame.empty() && f.frame_id != params_.expected_frame) {
    f.problem = "the latest cloud is in frame '" + f.frame_id + "', expected '" +
                params_.expected_frame + "'";
    f.cause = "frame";
  } else {
    try {
      const auto t = lookupAt(tf_buffer_, params_.fixed_frame, f.frame_id, f.stamp, 0.1);
      diag_.tf(params_.fixed_frame, f.frame_id, t);
      f.pose = poseOf(t);
      f.msg = msg;
    } catch (const tf2::TransformException& e) {
      f.problem = "the latest cloud's frame '" + f.frame_id + "' has no transform to '" +
                  params_.fixed_frame + "': " + e.what();
      diag_.tfFailed(params_.fixed_frame, f.frame_id, e.what());
    }
  }
  return f;
}

void NearRecognizerNode::cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg) {
  StoredFrame f = store(msg);
  if (f.msg) {
    diag_.ok("cloud");
  } else if (!f.cause.empty()) {  // a failed tf lookup is reported by store()
    diag_.refuse("cloud", f.cause, f.problem);
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    // A camera that has not moved adds no view: the newest replaces the last one kept, so the
    // buffer holds distinct viewpoints (~10 MB per VGA cloud) for multi-frame registration.
    if (!frames_.empty() && frames_.back().msg && f.msg) {
      const Eigen::Isometry3d d = frames_.back().pose.pose().inverse() * f.pose.pose();
      const double angle = Eigen::AngleAxisd(d.rotation()).angle() * 180.0 / M_PI;
      if (d.translation().norm() < params_.keep_distance && angle < params_.keep_angle_deg) {
        frames_.pop_back();
      }
    }
    frames_.push_back(f);
    while (static_cast<int>(frames_.size()) > params_.buffer_size) frames_.pop_front();
  }
  cloud_arrived_.notify_all();
}

// The newest cloud, after waiting up to wait_s for one stamped at or after not_before; throws
// Refusal (could_not_look) when there is none, it is bad, or it is stale.
NearRecognizerNode::StoredFrame NearRecognizerNode::newestUsable(const ros::Time& not_before,
                                                                 double wait_s) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (wait_s > 0) {
    cloud_arrived_.wait_for(lock, std::chrono::duration<double>(wait_s), [&] {
      return !frames_.empty() && frames_.back().stamp >= not_before;
    });
  }
  if (frames_.empty()) {
    throw Refusal{Msg::STATUS_COULD_NOT_LOOK, "no cloud received on " + cloud_sub_.getTopic()};
  }
  const StoredFrame newest = frames_.back();
  if (!newest.problem.empty()) throw Refusal{Msg::STATUS_COULD_NOT_LOOK, newest.problem};
  const double age = (ros::Time::now() - newest.stamp).toSec();
  if (params_.frame_timeout > 0 && age > params_.frame_timeout) {
    throw Refusal{Msg::STATUS_COULD_NOT_LOOK, "the latest cloud is " + fmt(age) + " s old (~frame_timeout " +
                                                  fmt(params_.frame_timeout) + " s)"};
  }
  return newest;
}

bool NearRecognizerNode::capture(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
  try {
    const StoredFrame f = newestUsable(ros::Time::now(), params_.capture_wait);
    std::lock_guard<std::mutex> lock(mutex_);
    captured_.push_back(f);
    while (static_cast<int>(captured_.size()) > params_.max_captures) captured_.pop_front();
    const Eigen::Vector3d& p = f.pose.position;
    res.success = true;
    res.message = "captured approach frame " + std::to_string(captured_.size()) + " (camera at " +
                  fmt(p.x()) + ", " + fmt(p.y()) + " in " + params_.fixed_frame + ")";
  } catch (const Refusal& r) {
    res.success = false;
    res.message = "nothing captured: " + r.message;
    ROS_WARN("near_recognizer: %s", res.message.c_str());
    diag_.error(res.message);
  }
  return true;
}

bool NearRecognizerNode::recognize(sos_msgs::Recognize::Request& req,
                                   sos_msgs::Recognize::Response& res) {
  res.result.object_id = next_object_id_++;
  res.result.header.frame_id = params_.fixed_frame;
  res.result.header.stamp = ros::Time::now();
  try {
    recognizeOrRefuse(req, res);
  } catch (const Refusal& r) {
    // Bad input is an answer, not a crash: the caller reads `status` and the node serves on.
    res.result.success = false;
    res.result.status = r.status;
    res.result.error = r.message;
    ROS_WARN("near_recognizer: %s: %s", r.status.c_str(), r.message.c_str());
    diag_.error(r.status + ": " + r.message);
  }
  return true;
}

Eigen::Vector3d NearRecognizerNode::targetInFixedFrame(const geometry_msgs::PointStamped& target) {
  if (target.header.frame_id.empty()) throw Refusal{Msg::STATUS_ERROR, "the target has no frame_id"};
  try {
    // Time 0: the latest transform; a target is a place, not a moment.
    auto t = tf_buffer_.lookupTransform(params_.fixed_frame, target.header.frame_id, ros::Time(0),
                                        ros::Duration(0.2));
    diag_.tf(params_.fixed_frame, target.header.frame_id, t);
    return tf2::transformToEigen(t) * Eigen::Vector3d(target.point.x, target.point.y, target.point.z);
  } catch (const tf2::TransformException& e) {
    throw Refusal{Msg::STATUS_ERROR, "cannot express the target (frame '" + target.header.frame_id +
                                         "') in '" + params_.fixed_frame + "': " + e.what()};
  }
}

std::vector<NearRecognizerNode::StoredFrame> NearRecognizerNode::chooseFrames(
    const Eigen::Vector3d& goal, size_t wanted) {
  std::vector<StoredFrame> chosen;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const ros::Time now = ros::Time::now();
    for (const auto& f : captured_) {
      if ((now - f.stamp).toSec() <= params_.capture_max_age) chosen.push_back(f);
    }
    captured_.clear();  // one approach, one recognition
  }
  if (!chosen.empty()) return chosen;
  chosen.push_back(newestUsable(ros::Time(0), 0.0));
  if (wanted <= 1) return chosen;
  std::vector<StoredFrame> older;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    older.assign(frames_.rbegin(), frames_.rend());  // newest first
  }
  // Older frames at least frame_spacing_deg apart as seen from the target.
  auto bearing = [&](const StoredFrame& f) {
    const Eigen::Vector3d d = f.pose.position - goal;
    return std::atan2(d.y(), d.x()) * 180.0 / M_PI;
  };
  double last = bearing(chosen.front());
  for (const auto& f : older) {
    if (chosen.size() >= wanted) break;
    if (!f.msg || f.stamp >= chosen.front().stamp) continue;
    double diff = std::fabs(bearing(f) - last);
    diff = std::min(diff, 360.0 - diff);
    if (diff < params_.frame_spacing_deg) continue;
    chosen.push_back(f);
    last = bearing(f);
  }
  return chosen;
}

void NearRecognizerNode::recognizeOrRefuse(const sos_msgs::Recognize::Request& req,
                                           sos_msgs::Recognize::Response& res) {
  if (!pipeline_) throw Refusal{Msg::STATUS_ERROR, model_problem_};
  const auto& classes = pipeline_->classes();
  res.result.classes = classes;
  std::vector<std::string> queries = req.queries;
  if (queries.empty()) queries = classes;
  for (const auto& q : queries) {
    if (std::find(classes.begin(), classes.end(), q) == classes.end()) {
      throw Refusal{Msg::STATUS_ERROR, "the model does not know the object '" + q + "'"};
    }
  }
  if (req.roi_radius != 0 && !(req.roi_radius >= 0.05f && req.roi_radius <= 1.0f)) {
    throw Refusal{Msg::STATUS_ERROR, "roi_radius " + fmt(req.roi_radius) + " is outside 0.05 - 1.0 m"};
  }
  const Eigen::Vector3d goal = targetInFixedFrame(req.target);
  const size_t wanted = req.n_frames > 0 ? req.n_frames : static_cast<size_t>(params_.n_frames);
  const std::vector<StoredFrame> stored = chooseFrames(goal, wanted);
  std::vector<near::NearFrame> frames;
  for (const auto& s : stored) {
    near::NearFrame f = s.pose;
    near::Cloud::Ptr cloud(new near::Cloud);
    pcl::fromROSMsg(*s.msg, *cloud);
    f.cloud = cloud;
    f.name = s.frame_id + " at " + fmt(s.stamp.toSec(), 12);
    frames.push_back(f);
  }
  const near::NearResult r = pipeline_->run(frames, goal, req.roi_radius);
  fillAnswer(r, queries, stored, res);
}

void NearRecognizerNode::fillAnswer(const near::NearResult& r, const std::vector<std::string>& queries,
                                    const std::vector<StoredFrame>& frames,
                                    sos_msgs::Recognize::Response& res) {
  auto& out = res.result;
  out.header.stamp = frames.front().stamp;
  out.status = near::toString(r.status);
  out.success = r.recognized();
  out.error = r.message;
  out.n_returns = static_cast<uint32_t>(r.n_returns);
  out.n_frames = static_cast<uint32_t>(r.frames_used);
  for (const auto& f : r.frames) out.frame_status.push_back(near::toString(f.status));
  publishClusters(r.frames.front(), frames.front());
  if (!r.cloud) return;
  out.position.x = r.centroid.x();
  out.position.y = r.centroid.y();
  out.position.z = r.centroid.z();
  out.n_points = static_cast<uint32_t>(r.n_points);
  pcl::toROSMsg(*r.cloud, res.cloud);
  res.cloud.header = out.header;
  object_pub_.publish(res.cloud);
  if (!r.recognized()) return;
  const auto& probs = r.recognition.probabilities;
  for (double p : probs) out.probabilities.push_back(static_cast<float>(p));
  out.best_class = pipeline_->classes()[r.recognition.best];
  out.confidence = static_cast<float>(probs[r.recognition.best]);
  const std::vector<double> qp = pipeline_->recognizer().queryProbabilities(r.recognition, queries);
  out.query_classes = queries;
  size_t best = 0;
  for (size_t i = 0; i < qp.size(); ++i) {
    out.query_probabilities.push_back(static_cast<float>(qp[i]));
    if (qp[i] > qp[best]) best = i;
  }
  out.query_best_class = queries[best];
  out.query_confidence = static_cast<float>(qp[best]);
}

void NearRecognizerNode::publishClusters(const near::FrameReport& f, const StoredFrame& frame) {
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker clear;
  clear.action = visualization_msgs::Marker::DELETEALL;
  markers.markers.push_back(clear);
  const auto& clusters = f.segmentation.clusters;
  for (size_t i = 0; i < clusters.size(); ++i) {
    const auto& cl = clusters[i];
    visualization_msgs::Marker m;
    m.header.frame_id = frame.frame_id;
    m.header.stamp = frame.stamp;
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
    const bool picked = static_cast<int>(i) == f.chosen;
    m.color.r = picked ? 0.1f : 0.9f;
    m.color.g = picked ? 0.9f : 0.6f;
    m.color.b = 0.1f;
    m.color.a = 0.5f;
    markers.markers.push_back(m);
  }
  clusters_pub_.publish(markers);
}

}  // namespace sos
