// The level rules of sos::NodeHealth (sos_cpp/health.h), case for case those of sos_py's
// test_common_health.py: a node's facts, then the level and words of its reason.
#include <gtest/gtest.h>

#include <functional>
#include <string>

#include "sos_cpp/health.h"

namespace {

using sos::NodeHealth;

struct Case {
  const char* name;
  std::function<void(NodeHealth&, double&)> facts;
  NodeHealth::Level level;
  const char* words;
};

NodeHealth make(double* t) {
  sos::HealthRules r;
  r.recent_s = 10.0;
  r.rate_window_s = 10.0;
  r.stale_s = 5.0;
  r.tf_max_age_s = 1.0;
  return NodeHealth("node", r, [t] { return *t; });
}

void feed(NodeHealth& h, double& t, const std::string& topic, double hz, double until) {
  while (t + 1.0 / hz <= until + 1e-9) {
    t += 1.0 / hz;
    h.ok(topic);
  }
}

class LevelRules : public ::testing::TestWithParam<Case> {};

TEST_P(LevelRules, LevelAndReason) {
  double t = 0.0;
  NodeHealth h = make(&t);
  GetParam().facts(h, t);
  const auto d = h.decide();
  EXPECT_EQ(d.first, GetParam().level) << d.second;
  EXPECT_NE(d.second.find(GetParam().words), std::string::npos) << d.second;
}

INSTANTIATE_TEST_SUITE_P(
    Rules, LevelRules,
    ::testing::Values(
        Case{"steady", [](NodeHealth& h, double& t) { feed(h, t, "image", 10, 12); }, NodeHealth::OK,
             "120 message(s) accepted"},
        Case{"never_came", [](NodeHealth& h, double& t) { h.expect("image"); t = 6.0; }, NodeHealth::WARN,
             "no image yet"},
        Case{"stopped",
             [](NodeHealth& h, double& t) { h.expect("image"); feed(h, t, "image", 10, 3); t = 9.0; },
             NodeHealth::WARN, "no image for 6 s"},
        Case{"within_stale", [](NodeHealth& h, double& t) { h.expect("image"); t = 4.0; }, NodeHealth::OK, ""},
        Case{"too_slow", [](NodeHealth& h, double& t) { h.expect("image", 5.0); feed(h, t, "image", 2, 12); },
             NodeHealth::WARN, "image at 2.00 Hz"},
        Case{"slow_window_not_full",
             [](NodeHealth& h, double& t) { h.expect("image", 5.0); feed(h, t, "image", 2, 8); }, NodeHealth::OK, ""},
        Case{"fast_enough",
             [](NodeHealth& h, double& t) { h.expect("image", 5.0); feed(h, t, "image", 10, 12); },
             NodeHealth::OK, ""},
        Case{"tf_old", [](NodeHealth& h, double&) { h.tfSeen("odom", "base", 2.5); }, NodeHealth::WARN,
             "tf odom -> base 2.50 s old"},
        Case{"tf_fresh", [](NodeHealth& h, double&) { h.tfSeen("odom", "base", 0.2); }, NodeHealth::OK, ""},
        Case{"tf_failed", [](NodeHealth& h, double&) { h.tfFailed("odom", "base", "no frame base"); },
             NodeHealth::WARN, "no tf odom -> base: no frame base"},
        Case{"tf_failed_long_ago",
             [](NodeHealth& h, double& t) { h.tfFailed("odom", "base", "x"); t = 11.0; h.tfSeen("odom", "base", 0.1); },
             NodeHealth::OK, ""},
        Case{"error", [](NodeHealth& h, double&) { h.error("plan failed"); }, NodeHealth::WARN, "plan failed"},
        Case{"error_long_ago", [](NodeHealth& h, double& t) { h.error("plan failed"); t = 10.5; }, NodeHealth::OK,
             ""},
        Case{"problem_wins",
             [](NodeHealth& h, double&) { h.tfSeen("odom", "base", 9.0); h.setProblem("no model"); },
             NodeHealth::ERROR, "no model"},
        Case{"refusal_first",
             [](NodeHealth& h, double&) { h.refuse("cloud", "empty", "the cloud is empty"); h.tfSeen("o", "b", 9.0); },
             NodeHealth::WARN, "refusing cloud: the cloud is empty"}),
    [](const ::testing::TestParamInfo<Case>& i) { return std::string(i.param.name); });

TEST(NodeHealth, RefusalsAreCountedAndSaidOnce) {
  double t = 0.0;
  NodeHealth h = make(&t);
  EXPECT_TRUE(h.refuse("cloud", "empty", "the cloud is empty"));
  EXPECT_FALSE(h.refuse("cloud", "empty", "the cloud is empty"));
  h.modelLoaded("near model, 5 classes", "/models/near");
  h.tfSeen("odom", "camera", 0.04);
  t = 3.0;
  bool count = false, model = false, tf = false, last = false;
  for (const auto& kv : h.values()) {
    count |= kv.first == "refused cloud: empty" && kv.second == "2";
    model |= kv.first == "model path" && kv.second == "/models/near";
    tf |= kv.first == "tf odom -> camera age (s)" && kv.second == "0.040";
    last |= kv.first == "last error age (s)" && kv.second == "3.0";
  }
  EXPECT_TRUE(count && model && tf && last);
}

TEST(NodeHealth, RateIsCountOverTheWindow) {
  double t = 0.0;
  NodeHealth h = make(&t);
  feed(h, t, "cloud", 10, 5);
  EXPECT_NEAR(h.rate("cloud"), 10.0, 1e-9);
  t = 10.0;
  EXPECT_NEAR(h.rate("cloud"), 5.0, 1e-9);
  t = 15.2;
  EXPECT_EQ(h.rate("cloud"), 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
