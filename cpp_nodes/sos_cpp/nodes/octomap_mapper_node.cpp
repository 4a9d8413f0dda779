#include "octomap_mapper_node.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Transform.h>
#include <visualization_msgs/MarkerArray.h>

#include "sos_cpp/tf_wait.h"

namespace sos_cpp {

namespace {

template <typename T>
T param(const ros::NodeHandle& nh, const std::string& name, const T& fallback) {
  T v;
  nh.param<T>(name, v, fallback);
  return v;
}

bool hasXyz(const sensor_msgs::PointCloud2& c, std::string* why) {
  int found = 0;
  for (const auto& f : c.fields) {
    if (f.name != "x" && f.name != "y" && f.name != "z") continue;
    if (f.datatype != sensor_msgs::PointField::FLOAT32) {
      *why = "field '" + f.name + "' is not FLOAT32";
      return false;
    }
    ++found;
  }
  if (found != 3) {
    *why = "cloud lacks x, y, z fields";
    return false;
  }
  return true;
}

}  // namespace

OctomapMapperNode::OctomapMapperNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_) {
  readParameters();
  map_.reset(new map::OctoMap(params_));
  map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("occupied_cells", 1, true);
  cloud_sub_ = nh_.subscribe("cloud_in", 2, &OctomapMapperNode::cloudCallback, this);
  reset_srv_ = pnh_.advertiseService("reset", &OctomapMapperNode::reset, this);
  save_srv_ = pnh_.advertiseService("save", &OctomapMapperNode::save, this);
  ROS_INFO("octomap_mapper: %.3f m voxels, max range %.1f m, map frame '%s'", params_.resolution,
           params_.max_range, frame_id_.c_str());
}

void OctomapMapperNode::readParameters() {
  frame_id_ = param<std::string>(pnh_, "frame_id", "map");
  params_.resolution = param(pnh_, "resolution", params_.resolution);
  params_.max_range = param(pnh_, "sensor_model/max_range", params_.max_range);
  params_.prob_hit = param(pnh_, "sensor_model/hit", params_.prob_hit);
  params_.prob_miss = param(pnh_, "sensor_model/miss", params_.prob_miss);
  params_.clamp_min = param(pnh_, "sensor_model/min", params_.clamp_min);
  params_.clamp_max = param(pnh_, "sensor_model/max", params_.clamp_max);
  params_.floor_max_z = param(pnh_, "floor/max_z", params_.floor_max_z);
  params_.obstacle_min_z = param(pnh_, "projection/obstacle_min_z", params_.obstacle_min_z);
  params_.obstacle_max_z = param(pnh_, "projection/obstacle_max_z", params_.obstacle_max_z);
  params_.free_max_z = param(pnh_, "projection/free_max_z", params_.free_max_z);
  tf_timeout_ = param(pnh_, "tf_timeout", tf_timeout_);
  publish_period_ = param(pnh_, "publish_period", publish_period_);
  point_stride_ = param(pnh_, "point_stride", point_stride_);
  std::vector<double> b = param(pnh_, "projection/bounds", std::vector<double>());
  if (!b.empty() && b.size() != 4)
    throw std::runtime_error("parameter ~projection/bounds must be [min_x, min_y, max_x, max_y]");
  for (size_t k = 0; k < b.size(); ++k) bounds_[k] = b[k];
  if (point_stride_ < 1) throw std::runtime_error("parameter ~point_stride must be >= 1");
  if (tf_timeout_ < 0) throw std::runtime_error("parameter ~tf_timeout must be >= 0 s");
  const std::string err = map::validate(params_);
  if (!err.empty()) throw std::runtime_error("invalid parameters: " + err);
}

bool OctomapMapperNode::processCloud(const sensor_msgs::PointCloud2& cloud, std::string* message) {
  if (!hasXyz(cloud, message)) return false;
  geometry_msgs::TransformStamped tf;
  try {
    tf = tf_buffer_.lookupTransform(frame_id_, cloud.header.frame_id, cloud.header.stamp,
                                    sos::tfWait(cloud.header.stamp, tf_timeout_));
  } catch (const tf2::TransformException& e) {
    char within[32];
    std::snprintf(within, sizeof within, "%.2f", tf_timeout_);
    *message = "no transform from cloud frame '" + cloud.header.frame_id + "' to '" + frame_id_ +
               "' within " + within + " s: " + e.what();
    return false;
  }
  const auto& q = tf.transform.rotation;
  const auto& t = tf.transform.translation;
  const tf2::Transform T(tf2::Quaternion(q.x, q.y, q.z, q.w), tf2::Vector3(t.x, t.y, t.z));
  const size_t n = static_cast<size_t>(cloud.width) * cloud.height;
  std::vector<map::Point3> pts;
  pts.reserve(n / point_stride_ + 1);
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  size_t nan = 0;
  for (size_t k = 0; k < n; ++k, ++x, ++y, ++z) {
    if (k % point_stride_) continue;
    if (!std::isfinite(*x) || !std::isfinite(*y) || !std::isfinite(*z)) {
      ++nan;  // Kinect marks missing depth with NaN: not an error
      continue;
    }
    const tf2::Vector3 w = T * tf2::Vector3(*x, *y, *z);
    pts.push_back({static_cast<float>(w.x()), static_cast<float>(w.y()), static_cast<float>(w.z())});
  }
  if (pts.empty()) {
    *message = "cloud has no finite points (" + std::to_string(nan) + " of the " +
               std::to_string(n / point_stride_ + (n % point_stride_ ? 1 : 0)) + " points read are NaN/inf)";
    return false;
  }
  const ros::WallTime t0 = ros::WallTime::now();
  const map::InsertStats st =
      map_->insert(pts, {static_cast<float>(t.x), static_cast<float>(t.y), static_cast<float>(t.z)});
  ++clouds_;
  ROS_DEBUG("octomap_mapper: cloud %zu: %zu points (%zu floor, %zu beyond range) in %.1f ms", clouds_,
            st.points_in, st.points_floor, st.points_clipped, (ros::WallTime::now() - t0).toSec() * 1e3);
  return true;
}

void OctomapMapperNode::cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg) {
  std::string why;
  if (!processCloud(*msg, &why)) {
    // Throttled per kind of problem, so that one bad input does not hide another.
    const std::string kind = why.substr(0, why.find(' ', why.find(' ') + 1));
    const ros::WallTime now = ros::WallTime::now();
    auto it = last_warning_.find(kind);
    if (it == last_warning_.end() || (now - it->second).toSec() > 5.0) {
      ROS_WARN("octomap_mapper: cloud skipped: %s", why.c_str());
      last_warning_[kind] = now;
    }
    return;
  }
  if ((ros::Time::now() - last_publish_).toSec() >= publish_period_ || last_publish_.isZero() ||
      ros::Time::now() < last_publish_)
    publish(msg->header.stamp);
}

void OctomapMapperNode::publish(const ros::Time& stamp) {
  last_publish_ = ros::Time::now();
  const map::Grid2D g = map_->project(bounds_[0], bounds_[1], bounds_[2], bounds_[3]);
  nav_msgs::OccupancyGrid grid;
  grid.header.frame_id = frame_id_;
  grid.header.stamp = stamp;
  grid.info.map_load_time = stamp;
  grid.info.resolution = static_cast<float>(g.resolution);
  grid.info.width = g.width;
  grid.info.height = g.height;
  grid.info.origin.position.x = g.origin_x;
  grid.info.origin.position.y = g.origin_y;
  grid.info.origin.orientation.w = 1.0;
  grid.data.assign(g.data.begin(), g.data.end());
  map_pub_.publish(grid);

  if (marker_pub_.getNumSubscribers() == 0) return;
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker m;
  m.header = grid.header;
  m.ns = "occupied_cells";
  m.type = visualization_msgs::Marker::CUBE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = params_.resolution;
  m.color.r = 0.2f, m.color.g = 0.4f, m.color.b = 1.0f, m.color.a = 0.8f;
  for (const auto& v : map_->occupiedVoxels(-1e9, 1e9)) {
    geometry_msgs::Point p;
    p.x = v.x, p.y = v.y, p.z = v.z;
    m.points.push_back(p);
  }
  arr.markers.push_back(m);
  marker_pub_.publish(arr);
}

bool OctomapMapperNode::reset(std_srvs::Empty::Request&, std_srvs::Empty::Response&) {
  map_->reset();
  publish(ros::Time::now());
  ROS_INFO("octomap_mapper: map reset");
  return true;
}

bool OctomapMapperNode::save(sos_msgs::SaveMap::Request& req, sos_msgs::SaveMap::Response& res) {
  if (req.path.empty()) {
    res.success = false;
    res.message = "empty path";
  } else {
    res.success = map_->save(req.path, &res.message);
  }
  if (!res.success) ROS_WARN("octomap_mapper: save failed: %s", res.message.c_str());
  return true;  // the failure is in the response, not a broken call
}

}  // namespace sos_cpp
