"""Detect-bounds driver for tests/ros/test_detect_bounds.py, run as its own process on a private master.

Why its own simulator: these checks need on-demand rendering only (``kinect_rate:=0``, where a
wrongly stamped render is never followed by a periodic one) and an empty table, unlike the
session's simulator. It drives raw ROS interfaces (services, topics), prints one
``RESULT {json}`` line, and judges nothing itself: the test does.

    python detectkit.py WORKDIR
"""

from __future__ import annotations

import json
import math
import os
import sys
import threading
import time
from pathlib import Path
from typing import Any

HERE = Path(__file__).resolve().parent
sys.path[:0] = [str(HERE)]

from iropro_testbed.rosproc import Proc, wait_until  # noqa: E402

LEFT = ["left_s0", "left_s1", "left_e0", "left_e1", "left_w0", "left_w1", "left_w2"]
NEUTRAL = [0.0, -0.55, 0.0, 0.75, 0.0, 1.26, 0.0]


def _has_service(name: str) -> bool:
    import rosservice

    try:
        return name in rosservice.get_service_list()
    except Exception:
        return False


def _detect(timeout: float, allow_cached: bool = False) -> dict[str, Any]:
    import rospy
    from iropro_msgs.srv import DetectWorld

    t_req = rospy.Time.now().to_sec()
    t0 = time.monotonic()
    r = rospy.ServiceProxy("/iropro/detect", DetectWorld)(timeout=timeout, allow_cached=allow_cached)
    objects = [t for t in r.state.object_types if t != "position"]
    atoms = sorted(f"{a.predicate} {' '.join(a.args)}" for a in r.state.atoms)
    return {
        "success": r.success,
        "message": r.message,
        "latency": time.monotonic() - t0,
        "requested": t_req,
        "stamp": r.state.header.stamp.to_sec(),
        "objects": objects,
        "atoms": atoms,
    }


def _future_cloud(stamp_ahead: float) -> Any:
    """A bare table with one cube-sized block on it, in ``base``, stamped ``stamp_ahead`` s ahead."""
    import numpy as np
    import rospy
    from sensor_msgs.msg import PointCloud2, PointField

    from iropro_baxter.core.perception import make_cloud

    rng = np.random.default_rng(0)
    table = np.c_[rng.uniform([0.45, -0.5], [0.95, 0.5], (40000, 2)), np.full(40000, -0.2)]
    cube = np.c_[rng.uniform([0.66, -0.03], [0.72, 0.03], (3000, 2)), np.full(3000, -0.15)]
    c = make_cloud(np.vstack([table, cube]).astype(np.float32), np.full((43000, 3), 200), "base")
    msg = PointCloud2(
        height=c.height,
        width=c.width,
        is_bigendian=False,
        point_step=c.point_step,
        row_step=c.row_step,
        data=c.data,
        is_dense=True,
        fields=[PointField(name=f.name, offset=f.offset, datatype=f.datatype, count=1) for f in c.fields],
    )
    msg.header.frame_id = "base"
    msg.header.stamp = rospy.Time.from_sec(rospy.Time.now().to_sec() + stamp_ahead)
    return msg


def _move_arm(stop: threading.Event) -> None:
    """Swing the left arm's s0 and e1 back and forth (position mode, 100 Hz) until ``stop``."""
    import rospy
    from baxter_core_msgs.msg import JointCommand
    from std_msgs.msg import Bool

    enable = rospy.Publisher("/robot/set_super_enable", Bool, queue_size=1)
    cmd = rospy.Publisher("/robot/limb/left/joint_command", JointCommand, queue_size=1, tcp_nodelay=True)
    t0 = time.monotonic()
    while not stop.is_set():
        enable.publish(Bool(True))
        phase = math.sin((time.monotonic() - t0) * 2.0)
        target = list(NEUTRAL)
        target[0], target[3] = 0.6 * phase, 0.75 + 0.5 * phase
        cmd.publish(JointCommand(mode=JointCommand.POSITION_MODE, names=LEFT, command=target))
        time.sleep(0.01)


def run(work: Path) -> dict[str, Any]:
    import rospy
    from sensor_msgs.msg import JointState, PointCloud2
    from simfixtures import launch_sim
    from std_srvs.srv import Trigger

    rospy.init_node("detect_driver", disable_signals=True)
    scene = work / "empty_table.yaml"
    scene.write_text("objects: []\nseed: 0\n")
    sim = launch_sim(dict(os.environ), work / "sim.log", scene=str(scene), kinect_rate="0")
    per = Proc(["roslaunch", "iropro_baxter", "perception.launch"], dict(os.environ), work / "perception.log")
    out: dict[str, Any] = {}
    try:
        wait_until(lambda: _has_service("/iropro/detect") and _has_service("/camera/render"), 60.0, "/iropro/detect")
        out["empty"] = _detect(10.0)

        results: list[dict[str, Any]] = []
        threads = [threading.Thread(target=lambda: results.append(_detect(3.0))) for _ in range(6)]
        for th in threads:
            th.start()
        for th in threads:
            th.join()
        out["concurrent"] = results

        out["bad_timeouts"] = {
            k: _detect(v, allow_cached=True) for k, v in {"nan": math.nan, "negative": -1.0, "huge": 1e9}.items()
        }

        pub = rospy.Publisher("/camera/depth_registered/points", PointCloud2, queue_size=1)
        wait_until(lambda: pub.get_num_connections() > 0, 10.0, "perception's cloud subscriber")
        pub.publish(_future_cloud(3600.0))
        rospy.sleep(1.0)
        out["future"] = {
            "cached": _detect(5.0, allow_cached=True),
            "fresh": _detect(5.0),
            "now": rospy.Time.now().to_sec(),
        }
        pub.unregister()

        stop = threading.Event()
        mover = threading.Thread(target=_move_arm, args=(stop,), daemon=True)
        mover.start()
        moving: list[float] = []
        sub = rospy.Subscriber(
            "/robot/joint_states",
            JointState,
            lambda m: moving.append(max(abs(v) for v in m.velocity[:7]) if m.velocity else 0.0),
        )
        try:
            wait_until(lambda: bool(moving) and max(moving[-20:]) > 0.2, 30.0, "the left arm to move")
            render = rospy.ServiceProxy("/camera/render", Trigger)
            early = []
            for _ in range(150):  # every render asked for must be stamped at or after the request
                t_req = rospy.Time.now().to_sec()
                msg = render().message
                stamp = float(msg.rsplit(" ", 1)[-1])
                if stamp < t_req:
                    early.append(t_req - stamp)
            out["renders"] = {"n": 150, "early": early}
            out["moving_detects"] = [_detect(5.0) for _ in range(20)]
            out["arm_speed"] = max(moving[-200:])
        finally:
            stop.set()
            sub.unregister()
        return out
    finally:
        out["perception_log"] = per.output()[-6000:]
        per.stop()
        sim.stop()


if __name__ == "__main__":
    print("RESULT " + json.dumps(run(Path(sys.argv[1]))), flush=True)
