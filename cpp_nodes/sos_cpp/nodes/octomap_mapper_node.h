// Thin roscpp adapter around sos_cpp::map::Mapper (the insertion path octomap_mapper_tool's serve
// mode runs for the lockstep missions): converts clouds and tf, publishes the projected grid and
// occupied-voxel markers, serves reset and save.
#pragma once

#include <memory>
#include <string>

#include <nav_msgs/OccupancyGrid.h>
#include <ros/ros.h>
#include <sensor_msgs/PointCloud2.h>
#include <sos_msgs/SaveMap.h>
#include <std_srvs/Empty.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "sos_cpp/diagnostics.h"
#include "sos_cpp/map/mapper.h"

namespace sos_cpp {

class OctomapMapperNode {
 public:
  // Throws std::runtime_error naming the parameter when the parameters are invalid.
  OctomapMapperNode(ros::NodeHandle nh, ros::NodeHandle pnh);

  // Exposed for tests: returns false with a message when the cloud could not be used;
  // `inserted` says whether the insertion gate let it into the map.
  bool processCloud(const sensor_msgs::PointCloud2& cloud, std::string* message, bool* inserted);

 private:
  void readParameters();
  void cloudCallback(const sensor_msgs::PointCloud2ConstPtr& msg);
  void publish(const ros::Time& stamp);
  bool reset(std_srvs::Empty::Request&, std_srvs::Empty::Response&);
  bool save(sos_msgs::SaveMap::Request& req, sos_msgs::SaveMap::Response& res);

  ros::NodeHandle nh_, pnh_;
  map::MapperParams params_;
  std::string frame_id_, base_frame_;
  double tf_timeout_ = 0.3;
  double publish_period_ = 1.0;
  bool publish_every_cloud_ = false;
  std::unique_ptr<map::Mapper> map_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  sos::Diagnostics diag_;
  ros::Subscriber cloud_sub_;
  ros::Publisher map_pub_, marker_pub_;
  ros::ServiceServer reset_srv_, save_srv_;
  ros::Time last_publish_;
  nav_msgs::OccupancyGrid grid_;  // the last projection published (republished when unchanged)
  ros::WallTime last_tf_warning_;
};

}  // namespace sos_cpp
