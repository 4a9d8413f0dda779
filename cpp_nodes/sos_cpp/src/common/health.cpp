#include "sos_cpp/health.h"

#include <unistd.h>

#include <chrono>
#include <cstdio>

namespace sos {

namespace {

double monotonic() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string hostname() {
  char buf[256] = {0};
  return gethostname(buf, sizeof buf - 1) == 0 ? std::string(buf) : std::string("?");
}

}  // namespace

NodeHealth::NodeHealth(std::string node, HealthRules rules, Clock clock)
    : node_(std::move(node)), host_(hostname()), rules_(rules), clock_(clock ? clock : Clock(monotonic)) {
  born_ = clock_();
  started = std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
  pid = static_cast<long>(getpid());
}

void NodeHealth::trim(std::deque<double>& q, double now) const {
  while (!q.empty() && now - q.front() >= rules_.rate_window_s) q.pop_front();
}

void NodeHealth::ok(const std::string& topic) {
  const double now = clock_();
  ++accepted_[topic];
  last_ok_[topic] = now;
  auto& q = times_[topic];
  q.push_back(now);
  trim(q, now);
}

void NodeHealth::expect(const std::string& topic, double min_hz) { expected_[topic] = min_hz; }

void NodeHealth::modelLoaded(const std::string& name, const std::string& path) {
  model_name_ = name;
  model_path_ = path;
}

void NodeHealth::tfSeen(const std::string& target, const std::string& source, double age_s) {
  tfs_[{target, source}] = Seen{clock_(), age_s, ""};
}

void NodeHealth::tfFailed(const std::string& target, const std::string& source, const std::string& e) {
  tfs_[{target, source}] = Seen{clock_(), -1.0, e};
  error("tf " + target + " -> " + source + ": " + e);
}

void NodeHealth::error(const std::string& message) {
  last_error_ = message;
  last_error_at_ = clock_();
}

bool NodeHealth::refuse(const std::string& topic, const std::string& cause, const std::string& message) {
  Cause& c = causes_[{topic, cause}];
  c.count += 1;
  c.message = message;
  c.last = clock_();
  error(topic + ": " + message);
  return c.count == 1;
}

double NodeHealth::rate(const std::string& topic) {
  const double now = clock_();
  auto& q = times_[topic];
  trim(q, now);
  const double span = std::min(rules_.rate_window_s, now - born_);
  return span > 0 ? q.size() / span : 0.0;
}

std::pair<NodeHealth::Level, std::string> NodeHealth::decide() {
  const double now = clock_();
  if (!problem_.empty()) return {ERROR, problem_};
  const Cause* newest = nullptr;
  for (const auto& kv : causes_) {
    if (now - kv.second.last <= rules_.recent_s && (!newest || kv.second.last >= newest->last)) {
      newest = &kv.second;
    }
  }
  if (newest) {
    for (const auto& kv : causes_) {
      if (&kv.second == newest) return {WARN, "refusing " + kv.first.first + ": " + newest->message};
    }
  }
  for (const auto& kv : tfs_) {
    const std::string what = kv.first.first + " -> " + kv.first.second;
    if (!kv.second.error.empty() && now - kv.second.at <= rules_.recent_s) {
      return {WARN, "no tf " + what + ": " + kv.second.error};
    }
    if (kv.second.error.empty() && kv.second.age_s > rules_.tf_max_age_s) {
      return {WARN, "tf " + what + " " + fixed(kv.second.age_s, 2) + " s old"};
    }
  }
  if (!last_error_.empty() && now - last_error_at_ <= rules_.recent_s) return {WARN, last_error_};
  for (const auto& kv : expected_) {
    const auto seen = last_ok_.find(kv.first);
    const double silent = now - (seen == last_ok_.end() ? born_ : seen->second);
    if (silent > rules_.stale_s) {
      return {WARN, (seen == last_ok_.end() ? "no " + kv.first + " yet (" : "no " + kv.first + " for ") +
                        fixed(silent, 0) + (seen == last_ok_.end() ? " s)" : " s")};
    }
    if (kv.second > 0 && now - born_ >= rules_.rate_window_s && rate(kv.first) < kv.second) {
      return {WARN, kv.first + " at " + fixed(rate(kv.first), 2) + " Hz (< " + fixed(kv.second, 2) + " Hz)"};
    }
  }
  long total = 0, refused = 0;
  for (const auto& kv : accepted_) total += kv.second;
  for (const auto& kv : causes_) refused += kv.second.count;
  return {OK, std::to_string(total) + " message(s) accepted" +
                  (refused ? ", " + std::to_string(refused) + " refused earlier" : "")};
}

std::vector<std::pair<std::string, std::string>> NodeHealth::values() {
  std::vector<std::pair<std::string, std::string>> v = {
      {"started", fixed(started, 3)}, {"pid", std::to_string(pid)}, {"host", host_}};
  if (!model_name_.empty()) {
    v.emplace_back("model", model_name_);
    v.emplace_back("model path", model_path_);
  }
  std::map<std::string, bool> topics;
  for (const auto& kv : accepted_) topics[kv.first] = true;
  for (const auto& kv : expected_) topics[kv.first] = true;
  for (const auto& kv : topics) {
    v.emplace_back("rate " + kv.first + " (Hz)", fixed(rate(kv.first), 2));
    const auto a = accepted_.find(kv.first);
    v.emplace_back("accepted " + kv.first, std::to_string(a == accepted_.end() ? 0 : a->second));
  }
  for (const auto& kv : causes_) {
    v.emplace_back("refused " + kv.first.first + ": " + kv.first.second, std::to_string(kv.second.count));
  }
  for (const auto& kv : tfs_) {
    v.emplace_back("tf " + kv.first.first + " -> " + kv.first.second + " age (s)",
                   kv.second.error.empty() ? fixed(kv.second.age_s, 3) : "failed");
  }
  if (!last_error_.empty()) {
    v.emplace_back("last error", last_error_);
    v.emplace_back("last error age (s)", fixed(clock_() - last_error_at_, 1));
  }
  return v;
}

}  // namespace sos
