// Parameters from a node's private namespace (loaded there by the launch file from the same
// config/*.yaml a tool reads with yaml_params.h).
#pragma once

#include "sos_cpp/params.h"

#include <ros/ros.h>

#include <string>
#include <vector>

namespace sos {

class RosParams : public ParamReader {
 public:
  explicit RosParams(const ros::NodeHandle& pnh) : pnh_(pnh) {}

  bool get(const std::string& name, double* value) const override { return read(name, value); }
  bool get(const std::string& name, int* value) const override { return read(name, value); }
  bool get(const std::string& name, std::string* value) const override { return read(name, value); }
  bool get(const std::string& name, bool* value) const override { return read(name, value); }
  bool get(const std::string& name, std::vector<double>* value) const override {
    return read(name, value);
  }

  std::vector<std::string> names() const override {
    std::vector<std::string> all, out;
    ros::param::getParamNames(all);
    const std::string ns = pnh_.getNamespace() + "/";
    for (const auto& n : all) {
      if (n.compare(0, ns.size(), ns) == 0) out.push_back(n.substr(ns.size()));
    }
    return out;
  }

  std::string where() const override { return "~"; }

 private:
  template <typename T>
  bool read(const std::string& name, T* value) const {
    if (!pnh_.hasParam(name)) return false;
    if (!pnh_.getParam(name, *value)) throw ParamError("parameter ~" + name + " has the wrong type");
    return true;
  }

  ros::NodeHandle pnh_;
};

}  // namespace sos
