# Source me from the repository root:  source env.sh
# Makes roslaunch/rosrun/rostopic/rosservice/rosmsg see iropro_baxter, baxter_core_msgs and the
# venv's Python packages. It does not install anything: `make setup` (or make demo/test) does.
_IROPRO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]:-$0}")" && pwd)"
if [ -f /opt/ros/noetic/setup.bash ]; then
  # shellcheck disable=SC1091
  . /opt/ros/noetic/setup.bash
fi
export ROS_PACKAGE_PATH="${_IROPRO_ROOT}:${_IROPRO_ROOT}/msgs${ROS_PACKAGE_PATH:+:${ROS_PACKAGE_PATH}}"
# Python finds the checkout through the editable install in .venv (`make setup`: pip install -e .).
# Node scripts start with `#!/usr/bin/env python3`: the venv's python must come first on PATH.
export PATH="${_IROPRO_ROOT}/.venv/bin:${PATH}"
export ROS_MASTER_URI="${ROS_MASTER_URI:-http://127.0.0.1:11311}"
# Loopback by default; set ROS_IP / ROS_HOSTNAME yourself to reach a real robot (see README).
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ]; then export ROS_HOSTNAME=127.0.0.1; fi
if [ ! -x "${_IROPRO_ROOT}/.venv/bin/python" ]; then
  echo "env.sh: no .venv yet; run 'make setup' first" >&2
fi
unset _IROPRO_ROOT
