#!/usr/bin/env python3
"""Self-filter and occlusion-rule benchmark: is a detection with an arm left in place right?

For seeded random tabletop scenes (the perception benchmark's, Kinect noise on) it puts one arm
(the claw or the suction arm, both where IK reaches) gripper-down 10 or 15 cm above each object,
straight or 3 cm off, renders the emulated Kinect, removes the arm's points
(:mod:`iropro_baxter.core.perception.self_filter`) and perceives. The answer is compared with the
detection of the same scene with both arms at neutral: same objects (type, centre within 3 cm)
and the same atoms. Each pose is also judged by the occlusion rule
(:mod:`iropro_baxter.core.perception.occlusion`): its largest hidden fraction and whether an arm
touches a landmark. The table gives, per candidate ``max_hidden``, how many poses the rule would
leave in place and how many of those detections were wrong; MAX_HIDDEN is chosen from it.

Usage: ``python benchmarks/bench_self_filter.py [--scenes 8] [--first 10]`` (~10 min for 8 scenes).
"""

from __future__ import annotations

import argparse
import itertools
import sys
import tempfile
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from baxter_sim.camera import KinectCamera, NoiseModel, optical_pose  # noqa: E402
from baxter_sim.ik import IKSolver  # noqa: E402
from baxter_sim.kinect_scenes import make_world, random_scene  # noqa: E402
from iropro_baxter.core import baxter as rm  # noqa: E402
from iropro_baxter.core.geometry import quat_to_matrix, top_down  # noqa: E402
from iropro_baxter.core.perception import Perceiver  # noqa: E402
from iropro_baxter.core.perception import segment as sg  # noqa: E402
from iropro_baxter.core.perception.occlusion import occlusions  # noqa: E402
from iropro_baxter.core.perception.robot_body import RobotBody  # noqa: E402
from iropro_baxter.core.world import Perceived  # noqa: E402

IDENT = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


def same_world(a: Perceived, b: Perceived) -> bool:
    """Same objects (type, centre within 3 cm) and the same atoms under that matching."""
    oa = {n: lm for n, lm in a.landmarks.items() if lm.type != "position"}
    ob = {n: lm for n, lm in b.landmarks.items() if lm.type != "position"}
    if len(oa) != len(ob):
        return False
    names: dict[str, str] = {}
    for n, lm in oa.items():
        d, m = min((float(np.linalg.norm(np.subtract(lm.position, k.position))), kn) for kn, k in ob.items())
        if d > 0.03 or ob[m].type != lm.type:
            return False
        names[n] = m
    ren = {(t.predicate, tuple(names.get(x, x) for x in t.args)) for t in a.state.atoms}
    return ren == {(t.predicate, t.args) for t in b.state.atoms}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scenes", type=int, default=8)
    ap.add_argument("--first", type=int, default=10, help="seed of the first random scene")
    args = ap.parse_args()
    body = RobotBody.from_urdf(rm.build_urdf())
    ik = IKSolver(rm.write_urdf(Path(tempfile.mkdtemp()) / "baxter.urdf"))
    cam = KinectCamera(noise=NoiseModel(enabled=True, seed=1))
    eye = optical_pose()

    def perceive(w, joints: dict[str, float] | None) -> Perceived:  # type: ignore[no-untyped-def]
        f = cam.render(w)
        xyz, rgb = f.xyz.reshape(-1, 3), f.rgb.reshape(-1, 3)
        ok = np.isfinite(xyz).all(axis=1)
        pts, col = sg.transform(xyz[ok], quat_to_matrix(eye[1]), np.asarray(eye[0])), rgb[ok]
        robot = body.shapes(joints) if joints is not None else []
        return Perceiver().detect_points(pts, col, IDENT, robot=robot)

    rows: list[tuple[bool, float, bool]] = []
    for seed in range(args.first, args.first + args.scenes):
        w = make_world(random_scene(seed))
        try:
            ref = perceive(w, None)
            tops = [(n, np.asarray(o.position) + [0, 0, o.dims[2] / 2]) for n, o in w.objects().items()]
            for (_, top), up, dx, side in itertools.product(tops, (0.10, 0.15), (0.0, 0.03, -0.03), rm.SIDES):
                r = ik.solve(side, (top[0] + dx, top[1], top[2] + up), top_down(0.0))
                if not r.valid:
                    continue
                q = dict(r.joints)
                w.reset_arm_positions(side, q)
                got = perceive(w, q)
                lms = list(ref.landmarks.values()) + [lm for lm in got.landmarks.values() if lm.type != "position"]
                occ = occlusions(eye[0], body.shapes(q), lms, max_hidden=0.0)
                worst = max([0.0] + [float(o.reason.split()[1].rstrip("%")) / 100 for o in occ if "hides" in o.reason])
                rows.append((same_world(got, ref), worst, any("within" in o.reason for o in occ)))
                w.reset_arm_positions(side, dict(zip(rm.arm_joint_names(side), rm.for_side(side, rm.NEUTRAL))))
        finally:
            w.pb.disconnect()
        print(f"scene {seed}: {len(rows)} poses so far", file=sys.stderr)
    wrong = [r for r in rows if not r[0]]
    print(f"{len(rows)} poses, {len(wrong)} detections differ from the parked one")
    print("| max_hidden | poses left in place | wrong among them |\n|---|---|---|")
    for thr in (0.0, 0.1, 0.25, 0.5, 0.8):
        keep = [r for r in rows if not r[2] and r[1] <= thr]
        print(f"| {thr:.2f} | {len(keep)} | {sum(not r[0] for r in keep)} |")
    seen = sorted(r[1] for r in wrong if not r[2])
    print(f"wrong without contact: smallest largest-hidden fraction {seen[0] if seen else 'none'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
