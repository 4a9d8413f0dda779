// Parameters from a YAML file for the ROS-free tools: the same file a launch file loads into a
// node's private namespace (config/*.yaml). Read with OpenCV's YAML parser (no other YAML
// library in the dependency list): maps, numbers, strings and flow lists of numbers.
#pragma once

#include "sos_cpp/params.h"

#include <map>
#include <string>
#include <vector>

namespace sos {

class YamlParams : public ParamReader {
 public:
  // Throws ParamError naming the file when it is missing or not YAML.
  explicit YamlParams(const std::string& path);

  bool get(const std::string& name, double* value) const override;
  bool get(const std::string& name, int* value) const override;
  bool get(const std::string& name, std::string* value) const override;
  bool get(const std::string& name, bool* value) const override;  // true/false
  bool get(const std::string& name, std::vector<double>* value) const override;
  std::vector<std::string> names() const override;
  std::string where() const override { return path_ + ": "; }

 private:
  struct Value {
    enum Kind { Int, Real, String, List } kind = String;
    double number = 0.0;
    std::string text;
    std::vector<double> list;
  };
  const Value* find(const std::string& name) const;

  std::string path_;
  std::map<std::string, Value> values_;  // leaf name ("a/b") -> value
};

// `<share of package>/config/<file>`, found as roslaunch's $(find package) finds it (rospack on
// ROS_PACKAGE_PATH: the source space of a devel build, share/ of an install). Throws ParamError
// saying how to fix it when the package is not on the path.
std::string packageConfig(const std::string& package, const std::string& file);

}  // namespace sos
