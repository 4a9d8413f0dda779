// What a node knows of its own health, for diagnostics: ROS-free, the C++ twin of sos_py's
// common/health.py (NodeHealth) with the same facts and the same level rules (decide):
//   ERROR  a standing problem (no model ...);
//   WARN   a message refused, an error or a failed tf lookup within recent_s; a tf older than
//          tf_max_age_s when last looked up; an expected input silent for stale_s (or never seen
//          stale_s after the start); an expected input slower than its min_hz once a whole
//          rate_window_s has passed;
//   OK     otherwise.
// sos_cpp/diagnostics.h publishes it on /diagnostics.
#pragma once

#include <deque>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace sos {

struct HealthRules {
  double recent_s = 10.0;       // a refusal, error or failed tf lookup this recent: WARN
  double rate_window_s = 10.0;  // input rates are counts over this window
  double stale_s = 10.0;        // an expected input silent this long: WARN
  double tf_max_age_s = 1.0;    // a transform older than this when looked up: WARN
};

class NodeHealth {
 public:
  enum Level : unsigned char { OK = 0, WARN = 1, ERROR = 2 };  // diagnostic_msgs levels
  using Clock = std::function<double()>;                      // seconds, monotonic

  NodeHealth(std::string node, HealthRules rules = HealthRules(), Clock clock = Clock());

  // ---- facts
  void ok(const std::string& topic);
  void expect(const std::string& topic, double min_hz = 0.0);
  void modelLoaded(const std::string& name, const std::string& path);
  void tfSeen(const std::string& target, const std::string& source, double age_s);
  void tfFailed(const std::string& target, const std::string& source, const std::string& error);
  void error(const std::string& message);
  // One refused message; true when it is the first of its cause (log it then).
  bool refuse(const std::string& topic, const std::string& cause, const std::string& message);
  void setProblem(const std::string& problem) { problem_ = problem; }

  // ---- status
  double rate(const std::string& topic);
  std::pair<Level, std::string> decide();
  std::vector<std::pair<std::string, std::string>> values();
  const std::string& node() const { return node_; }
  std::string host() const { return host_; }

  double started = 0.0;  // wall time (s): tells a restarted node apart
  long pid = 0;

 private:
  struct Cause {
    long count = 0;
    std::string message;
    double last = 0.0;
  };
  struct Seen {
    double at = 0.0;
    double age_s = -1.0;  // < 0: failed
    std::string error;
  };
  void trim(std::deque<double>& q, double now) const;

  std::string node_, host_;
  HealthRules rules_;
  Clock clock_;
  double born_;
  std::map<std::pair<std::string, std::string>, Cause> causes_;
  std::map<std::string, long> accepted_;
  std::map<std::string, std::deque<double>> times_;
  std::map<std::string, double> last_ok_, expected_;
  std::map<std::pair<std::string, std::string>, Seen> tfs_;
  std::string model_name_, model_path_, problem_, last_error_;
  double last_error_at_ = 0.0;
};

}  // namespace sos
