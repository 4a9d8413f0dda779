#!/bin/sh
# env-loader of the <machine> that runs sos's heavy nodes (search.launch heavy_address:=...):
# roslaunch logs in over ssh and runs `remote_env.sh roslaunch -c ...` there. This sets up ROS
# and the sos workspace on that machine, then runs its arguments.
#   ~/.sos_remote_env   optional, sourced first: ROS_IP (or ROS_HOSTNAME) of that machine as the
#                       robot reaches it, SOS_SETUP, SOS_CATALOGUE ...
#   SOS_SETUP           the setup.sh to source; default: the workspace this script is in (an
#                       install space's setup.sh, else the workspace's devel/setup.sh)
# ROS_MASTER_URI comes from roslaunch (the robot's master); ROS_IP must be an address the robot
# can reach, else the nodes advertise a name it cannot resolve.
[ -r "$HOME/.sos_remote_env" ] && . "$HOME/.sos_remote_env"
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)     # install: <prefix>/share/sos_bringup/env; source: <ws>/src/sos_bringup/env
if [ -z "$SOS_SETUP" ]; then
  for f in "$root/setup.sh" "$root/devel/setup.sh"; do
    if [ -r "$f" ]; then SOS_SETUP=$f; break; fi
  done
fi
if [ -z "$SOS_SETUP" ] || [ ! -r "$SOS_SETUP" ]; then
  echo "remote_env.sh: no setup.sh of the sos workspace (looked in $root; set SOS_SETUP in ~/.sos_remote_env)" >&2
  exit 1
fi
. "$SOS_SETUP"
if [ -z "$ROS_IP" ] && [ -z "$ROS_HOSTNAME" ]; then
  ROS_IP=$(hostname -I 2>/dev/null | awk '{print $1}')
  [ -n "$ROS_IP" ] && export ROS_IP
fi
exec "$@"
