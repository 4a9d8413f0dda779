// Named parameters from one source: a node's private namespace (ros_params.h) or a YAML file
// read by a ROS-free tool (yaml_params.h). The libraries read their parameter structs through
// this interface, so a node and its tool take the same names, defaults and ranges.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sos {

// A parameter with a wrong type or out of its range; the message names it.
class ParamError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ParamReader {
 public:
  virtual ~ParamReader() = default;
  // False when `name` (slash-separated, e.g. "segmentation/max_height") is absent; throws
  // ParamError when it is present with another type.
  virtual bool get(const std::string& name, double* value) const = 0;
  virtual bool get(const std::string& name, int* value) const = 0;
  virtual bool get(const std::string& name, std::string* value) const = 0;
  virtual bool get(const std::string& name, bool* value) const = 0;
  virtual bool get(const std::string& name, std::vector<double>* value) const = 0;
  // Every leaf name the source holds (to refuse unknown ones).
  virtual std::vector<std::string> names() const = 0;
  // Where the values come from, for messages ("~" for a node, the file for a tool).
  virtual std::string where() const = 0;
};

namespace params {

inline std::string describe(const ParamReader& r, const std::string& name) {
  return "parameter " + r.where() + name;
}

// Reads `name` into `*value` when present (else leaves the default) and checks lo <= v <= hi.
template <typename T>
void number(const ParamReader& r, const std::string& name, T* value, double lo, double hi,
            const char* unit = "") {
  double v = static_cast<double>(*value);
  if (std::is_integral<T>::value) {
    int i = static_cast<int>(*value);
    if (r.get(name, &i)) v = i;
  } else {
    r.get(name, &v);
  }
  if (!(std::isfinite(v) && v >= lo && v <= hi)) {
    std::ostringstream os;
    os << describe(r, name) << " = " << v << " is outside its range " << lo << " - " << hi
       << (*unit ? " " : "") << unit;
    throw ParamError(os.str());
  }
  *value = static_cast<T>(v);
}

// The names `r` holds that are not in `known`.
inline std::vector<std::string> unknown(const ParamReader& r, const std::vector<std::string>& known) {
  std::vector<std::string> out;
  for (const auto& n : r.names()) {
    bool found = false;
    for (const auto& k : known) found = found || n == k;
    if (!found) out.push_back(n);
  }
  return out;
}

}  // namespace params
}  // namespace sos
