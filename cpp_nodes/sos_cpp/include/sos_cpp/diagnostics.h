// A node's health (sos_cpp/health.h: input rates, model, tf age, last error, the level rules) on
// /diagnostics as one diagnostic_msgs/DiagnosticStatus named "<node>: inputs" (hardware_id the
// host), every period_s of wall time and at once when a new cause of refusal or a problem
// appears. Debian has no diagnostic_updater; this is the part of it sos needs (sos_py's
// ros/diagnostics.py is the Python twin).
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>

#include <mutex>
#include <string>

#include "sos_cpp/health.h"

namespace sos {

class Diagnostics {
 public:
  explicit Diagnostics(ros::NodeHandle nh, double period_s = 2.0, HealthRules rules = HealthRules());

  void ok(const std::string& topic);
  void expect(const std::string& topic, double min_hz = 0.0);
  void model(const std::string& name, const std::string& path);
  // A successful lookup: its age on the node's clock (a static transform: 0).
  void tf(const std::string& target, const std::string& source, const geometry_msgs::TransformStamped& t);
  void tfFailed(const std::string& target, const std::string& source, const std::string& error);
  void error(const std::string& message);
  // One refused message: logged once per cause (ROS_WARN), counted, and a status at once.
  void refuse(const std::string& topic, const std::string& cause, const std::string& message);
  void setProblem(const std::string& problem);
  void publish();

 private:
  std::mutex mutex_;
  NodeHealth health_;
  ros::Publisher pub_;
  ros::WallTimer timer_;
};

}  // namespace sos
