// Minimal JSON writing for the command-line tools (no JSON library in the dependency list).
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace sos {
namespace near {
namespace json {

inline std::string str(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (c == '\n') {
      out += "\\n";
    } else {
      out += c;
    }
  }
  return out + "\"";
}

inline std::string num(double v, int precision = 6) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

inline std::string vec(const Eigen::Vector3f& v, int precision = 4) {
  return "[" + num(v.x(), precision) + ", " + num(v.y(), precision) + ", " +
         num(v.z(), precision) + "]";
}

inline std::string list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "]";
}

}  // namespace json
}  // namespace near
}  // namespace sos
