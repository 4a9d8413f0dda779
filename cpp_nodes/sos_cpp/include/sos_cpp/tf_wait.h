#pragma once
// How long a node waits for tf at a message's stamp (the Python nodes: sos_py/common/tfwait.py).

#include <algorithm>
#include <string>

#include <geometry_msgs/TransformStamped.h>
#include <ros/time.h>
#include <tf2_ros/buffer.h>

namespace sos {

// tf2 counts a lookup's timeout from the node's clock, which under /use_sim_time can lag the
// message by a whole simulator step: the timeout then ends at the next tick, before the
// transform at the stamp has arrived. Wait until the clock passes the stamp by timeout_s.
inline ros::Duration tfWait(const ros::Time& stamp, double timeout_s) {
  return ros::Duration(timeout_s + std::max(0.0, (stamp - ros::Time::now()).toSec()));
}

// `source` in `target` at `stamp`, waiting as tfWait says, but never more than
// timeout_s + kTfWallCapS of wall time: in a strict lockstep the simulated clock stands still
// until every node has answered the tick, and a transform that is not there would block the
// node for ever. Throws tf2::TransformException as lookupTransform does.
constexpr double kTfWallCapS = 2.0;

inline geometry_msgs::TransformStamped lookupAt(const tf2_ros::Buffer& tf, const std::string& target,
                                                const std::string& source, const ros::Time& stamp,
                                                double timeout_s) {
  const ros::Time until = std::max(ros::Time::now(), stamp) + ros::Duration(timeout_s);
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(timeout_s + kTfWallCapS);
  while (!tf.canTransform(target, source, stamp) && ros::Time::now() < until &&
         ros::WallTime::now() < give_up && ros::ok()) {
    ros::WallDuration(0.002).sleep();
  }
  return tf.lookupTransform(target, source, stamp);
}

}  // namespace sos
