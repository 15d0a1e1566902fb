#!/usr/bin/env bash
# ROS 1 for tampbt's ROS backend (docs/ros.md): Debian 12's ROS packages, the project's
# .venv made to see them, and the message definitions Debian does not ship generated
# with genpy. Idempotent; run after scripts/setup.sh (needs .venv).
#
# Debian's ROS lives in /usr/lib/python3/dist-packages (Debian's python3), while .venv's
# python is another build. Only the ROS modules are linked into .venv/ros/lib and a .pth
# file puts that folder (and the generated messages, .venv/ros/gen) at the END of .venv's
# sys.path: nothing of .venv is shadowed (no numpy or the like comes from Debian).
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(python3-rospy python3-actionlib python3-actionlib-msgs python3-std-srvs
          python3-std-msgs python3-trajectory-msgs python3-geometry-msgs python3-sensor-msgs
          python3-move-base-msgs python3-roslaunch python3-rosmaster rosout
          python3-genpy python3-genmsg
          ros-std-msgs ros-actionlib-msgs ros-geometry-msgs ros-trajectory-msgs
          ros-sensor-msgs ros-move-base-msgs)
need=()
for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || need+=("$p")
done
if [ ${#need[@]} -gt 0 ]; then
    echo "ros_setup: installing ${#need[@]} Debian packages (${need[*]})"
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends \
        "${need[@]}" >/dev/null 2>&1 || {
        $SUDO apt-get update -q >/dev/null
        $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q \
            --no-install-recommends "${need[@]}" >/dev/null; }
fi

[ -x .venv/bin/python ] || { echo "ros_setup: run scripts/setup.sh first (no .venv)" >&2; exit 1; }
DIST=/usr/lib/python3/dist-packages
ROOT="$(pwd)/.venv/ros"
rm -rf "$ROOT/lib"
mkdir -p "$ROOT/lib" "$ROOT/gen"
# the ROS modules and the few pure-Python modules they need that .venv lacks
MODULES=(actionlib actionlib_msgs catkin catkin_pkg em.py genmsg genpy geometry_msgs
         move_base_msgs rosclean roscpp rosgraph rosgraph_msgs roslaunch roslib rosmaster
         rospkg rospy sensor_msgs std_msgs std_srvs trajectory_msgs)
for m in "${MODULES[@]}"; do
    if [ -e "$DIST/$m" ]; then ln -s "$DIST/$m" "$ROOT/lib/$m"; fi
done
for m in yaml netifaces defusedxml dateutil docutils pyparsing distro; do
    # only when .venv has none of its own
    if ! .venv/bin/python -c "import $m" 2>/dev/null; then
        for f in "$DIST/$m" "$DIST/$m.py" "$DIST"/"$m".cpython-*.so; do
            [ -e "$f" ] && ln -s "$f" "$ROOT/lib/$(basename "$f")"
        done
    fi
done
SITE="$(.venv/bin/python -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
printf '%s\n%s\n' "$ROOT/lib" "$ROOT/gen" > "$SITE/tampbt_ros.pth"
.venv/bin/python -m tampbt.robot.ros.msgs "$ROOT/gen"
.venv/bin/python -c "import rospy, actionlib, control_msgs.msg, tampbt_msgs.srv" \
    && echo "ros_setup: rospy, actionlib, control_msgs, tampbt_msgs import in .venv"
