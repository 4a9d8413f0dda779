#pragma once
// How long a node waits for tf at a message's stamp (the Python nodes: sos_py/common/tfwait.py).

#include <algorithm>

#include <ros/time.h>

namespace sos {

// tf2 counts a lookup's timeout from the node's clock, which under /use_sim_time can lag the
// message by a whole simulator step: the timeout then ends at the next tick, before the
// transform at the stamp has arrived. Wait until the clock passes the stamp by timeout_s.
inline ros::Duration tfWait(const ros::Time& stamp, double timeout_s) {
  return ros::Duration(timeout_s + std::max(0.0, (stamp - ros::Time::now()).toSec()));
}

}  // namespace sos
