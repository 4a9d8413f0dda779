#include "octomap_mapper_node.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include <geometry_msgs/TransformStamped.h>
#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2/LinearMath/Transform.h>
#include <visualization_msgs/MarkerArray.h>

#include <tf2_eigen/tf2_eigen.h>

#include "sos_cpp/ros_params.h"
#include "sos_cpp/tf_wait.h"

namespace sos_cpp {

namespace {

const std::vector<std::string> kNodeNames = {"frame_id", "base_frame", "tf_timeout", "publish_period",
                                             "publish_every_cloud"};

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
  if (c.data.size() < static_cast<size_t>(c.row_step) * c.height) {
    *why = "cloud is truncated (data shorter than row_step x height)";
    return false;
  }
  return true;
}

}  // namespace

OctomapMapperNode::OctomapMapperNode(ros::NodeHandle nh, ros::NodeHandle pnh)
    : nh_(nh), pnh_(pnh), tf_listener_(tf_buffer_), diag_(nh) {
  readParameters();
  map_.reset(new map::Mapper(params_));
  diag_.expect("cloud_in");
  map_pub_ = nh_.advertise<nav_msgs::OccupancyGrid>("map", 1, true);
  marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("occupied_cells", 1, true);
  cloud_sub_ = nh_.subscribe("cloud_in", 2, &OctomapMapperNode::cloudCallback, this);
  reset_srv_ = pnh_.advertiseService("reset", &OctomapMapperNode::reset, this);
  save_srv_ = pnh_.advertiseService("save", &OctomapMapperNode::save, this);
  ROS_INFO("octomap_mapper: %.3f m voxels, max range %.1f m, map frame '%s', a cloud every %.2f m "
           "or %.2f rad of '%s'", params_.map.resolution, params_.map.max_range, frame_id_.c_str(),
           params_.min_translation, params_.min_rotation, base_frame_.c_str());
}

void OctomapMapperNode::readParameters() {
  const sos::RosParams r(pnh_);
  frame_id_ = "map";
  base_frame_ = "base_footprint";
  r.get("frame_id", &frame_id_);
  r.get("base_frame", &base_frame_);
  if (frame_id_.empty()) throw sos::ParamError("parameter ~frame_id is empty");
  sos::params::number(r, "tf_timeout", &tf_timeout_, 0.0, 10.0, "s");
  sos::params::number(r, "publish_period", &publish_period_, 0.0, 60.0, "s");
  r.get("publish_every_cloud", &publish_every_cloud_);
  params_ = map::readMapperParams(r);
  std::vector<std::string> known = kNodeNames;
  for (const auto& n : map::mapperParamNames()) known.push_back(n);
  const auto extra = sos::params::unknown(r, known);
  if (!extra.empty()) {
    throw sos::ParamError("unknown parameter ~" + extra.front() +
                          " (config/octomap_mapper.yaml lists the parameters)");
  }
}

bool OctomapMapperNode::processCloud(const sensor_msgs::PointCloud2& cloud, std::string* message,
                                     bool* inserted) {
  *inserted = false;
  if (!hasXyz(cloud, message)) return false;
  Eigen::Isometry3d sensor, base;
  const std::string* looking = &cloud.header.frame_id;
  try {
    const ros::Time& at = cloud.header.stamp;
    const auto ts = sos::lookupAt(tf_buffer_, frame_id_, cloud.header.frame_id, at, tf_timeout_);
    diag_.tf(frame_id_, cloud.header.frame_id, ts);
    sensor = tf2::transformToEigen(ts);
    looking = &base_frame_;
    if (!base_frame_.empty()) {
      const auto tb = sos::lookupAt(tf_buffer_, frame_id_, base_frame_, at, tf_timeout_);
      diag_.tf(frame_id_, base_frame_, tb);
      base = tf2::transformToEigen(tb);
    }
  } catch (const tf2::TransformException& e) {
    diag_.tfFailed(frame_id_, *looking, e.what());
    char within[32];
    std::snprintf(within, sizeof within, "%.2f", tf_timeout_);
    *message = std::string(looking == &base_frame_ ? "no transform from base frame '"
                                                   : "no transform from cloud frame '") +
               *looking + "' to '" + frame_id_ + "' within " + within + " s: " + e.what();
    return false;
  }
  const Eigen::Isometry3d* base_pose = base_frame_.empty() ? nullptr : &base;
  if (!map_->wants(base_pose ? base : sensor)) return true;  // the base has not moved enough
  const size_t n = static_cast<size_t>(cloud.width) * cloud.height;
  std::vector<map::Point3> pts(n);
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  size_t finite = 0;
  for (size_t k = 0; k < n; ++k, ++x, ++y, ++z) {
    pts[k] = {*x, *y, *z};
    finite += std::isfinite(*x) && std::isfinite(*y) && std::isfinite(*z);
  }
  const ros::WallTime t0 = ros::WallTime::now();
  const map::MapperInsert r = map_->insert(pts, cloud.width, cloud.height, sensor, base_pose);
  *inserted = r.inserted;
  ROS_DEBUG("octomap_mapper: cloud %zu: %zu points (%zu floor, %zu beyond range) in %.1f ms",
            map_->clouds(), r.stats.points_in, r.stats.points_floor, r.stats.points_clipped,
            (ros::WallTime::now() - t0).toSec() * 1e3);
  if (finite == 0) {
    // No depth at all (a wall nearer than the camera's range): inserted as the lockstep tool
    // inserts it, the robot's footprint free, so a robot that starts facing a wall has a map
    // to turn in.
    *message = "cloud has no finite points (all " + std::to_string(n) +
               " are NaN/inf): only the robot's footprint mapped";
    return false;
  }
  return true;
}

void OctomapMapperNode::cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg) {
  std::string why;
  bool inserted = false;
  const bool processed = processCloud(*msg, &why, &inserted);
  const bool no_tf = !processed && why.rfind("no transform", 0) == 0;
  if (processed) {
    diag_.ok("cloud_in");
  } else if (no_tf) {
    // Throttled: the mount's tf is often missing for the first clouds (diagnostics has it too).
    const ros::WallTime now = ros::WallTime::now();
    if (last_tf_warning_.isZero() || (now - last_tf_warning_).toSec() > 5.0) {
      ROS_WARN("octomap_mapper: cloud skipped: %s", why.c_str());
      last_tf_warning_ = now;
    }
  } else {
    // Said once per kind of problem (then counted), so that one bad input does not hide another.
    diag_.refuse("cloud_in", why.substr(0, why.find(' ', why.find(' ') + 1)),
                 (inserted ? "" : "cloud skipped: ") + why);
  }
  if (publish_every_cloud_) {
    // One map per cloud, stamped with it, for a strict lockstep: a cloud the gate kept out (or
    // a bad one) leaves the map as it was, so the last projection goes out again. A cloud without
    // its tf gets no map: the lockstep waits, and the simulator sends the first tick again until
    // the mount's static tf is there (the first cloud was lost otherwise).
    if (no_tf) return;
    if (inserted || grid_.data.empty()) {
      publish(msg->header.stamp);
    } else {
      grid_.header.stamp = msg->header.stamp;
      map_pub_.publish(grid_);
    }
    return;
  }
  if (!inserted) return;
  if (publish_period_ <= 0 || last_publish_.isZero() || ros::Time::now() < last_publish_ ||
      (ros::Time::now() - last_publish_).toSec() >= publish_period_)
    publish(msg->header.stamp);
}

void OctomapMapperNode::publish(const ros::Time& stamp) {
  last_publish_ = ros::Time::now();
  const map::Grid2D g = map_->grid();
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
  grid_ = grid;

  if (marker_pub_.getNumSubscribers() == 0) return;
  visualization_msgs::MarkerArray arr;
  visualization_msgs::Marker m;
  m.header = grid.header;
  m.ns = "occupied_cells";
  m.type = visualization_msgs::Marker::CUBE_LIST;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = params_.map.resolution;
  m.color.r = 0.2f, m.color.g = 0.4f, m.color.b = 1.0f, m.color.a = 0.8f;
  for (const auto& v : map_->octomap().occupiedVoxels(-1e9, 1e9)) {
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
    res.success = map_->octomap().save(req.path, &res.message);
  }
  if (!res.success) ROS_WARN("octomap_mapper: save failed: %s", res.message.c_str());
  return true;  // the failure is in the response, not a broken call
}

}  // namespace sos_cpp
