#include "sos_cpp/diagnostics.h"

#include <diagnostic_msgs/DiagnosticArray.h>

#include <string>

namespace sos {

namespace {
std::string nodeName() {
  std::string n = ros::this_node::getName();
  return !n.empty() && n[0] == '/' ? n.substr(1) : n;
}
}  // namespace

Diagnostics::Diagnostics(ros::NodeHandle nh, double period_s, HealthRules rules)
    : health_(nodeName(), rules) {
  pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);
  timer_ = nh.createWallTimer(ros::WallDuration(period_s), [this](const ros::WallTimerEvent&) { publish(); });
}

void Diagnostics::ok(const std::string& topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  health_.ok(topic);
}

void Diagnostics::expect(const std::string& topic, double min_hz) {
  std::lock_guard<std::mutex> lock(mutex_);
  health_.expect(topic, min_hz);
}

void Diagnostics::model(const std::string& name, const std::string& path) {
  std::lock_guard<std::mutex> lock(mutex_);
  health_.modelLoaded(name, path);
}

void Diagnostics::tf(const std::string& target, const std::string& source,
                     const geometry_msgs::TransformStamped& t) {
  const double age = t.header.stamp.isZero() ? 0.0 : (ros::Time::now() - t.header.stamp).toSec();
  std::lock_guard<std::mutex> lock(mutex_);
  health_.tfSeen(target, source, age);
}

void Diagnostics::tfFailed(const std::string& target, const std::string& source, const std::string& e) {
  std::lock_guard<std::mutex> lock(mutex_);
  health_.tfFailed(target, source, e);
}

void Diagnostics::error(const std::string& message) {
  std::lock_guard<std::mutex> lock(mutex_);
  health_.error(message);
}

void Diagnostics::refuse(const std::string& topic, const std::string& cause, const std::string& message) {
  bool first;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    first = health_.refuse(topic, cause, message);
  }
  if (first) {
    ROS_WARN("%s: %s: %s (refused; said once per cause, counted in diagnostics)", health_.node().c_str(),
             topic.c_str(), message.c_str());
    publish();
  }
}

void Diagnostics::setProblem(const std::string& problem) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    health_.setProblem(problem);
  }
  publish();
}

void Diagnostics::publish() {
  diagnostic_msgs::DiagnosticStatus st;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto decided = health_.decide();
    st.level = decided.first;
    st.message = decided.second;
    st.hardware_id = health_.host();
    for (const auto& kv : health_.values()) {
      diagnostic_msgs::KeyValue k;
      k.key = kv.first;
      k.value = kv.second;
      st.values.push_back(k);
    }
  }
  st.name = health_.node() + ": inputs";
  diagnostic_msgs::DiagnosticArray arr;
  arr.header.stamp = ros::Time::now();
  arr.status.push_back(st);
  pub_.publish(arr);
}

}  // namespace sos
