"""Which parts of the robot an arm is touching: the data of ``/robot/limb/<side>/collision_avoidance_state``.

Why: a real Baxter runs a collision-avoidance field around its arms and body and reports, per
arm, what the field is acting against (``baxter_core_msgs/CollisionAvoidanceState``: ``other_arm``
and the names in ``collision_object``). Rethink's ``tuck_arms.py`` relies on it: once the arms
are tucked against the body it sees the contact and disables the robot so the arms rest there.

The simulator has no avoidance field (its arms do not even collide with the robot's own body),
so this module only *reports*: an arm link within :data:`MARGIN` of the torso, the head or a link
of the other arm counts as a contact. Which links are checked:

* against the body (``torso``: the merged pedestal/torso link, ``head``): the arm from the lower
  elbow outward; the shoulder and upper elbow sit on the torso's arm mount and always touch it;
* against the other arm: the arm from the upper elbow outward, against the same of the other arm.

Names reported (*unconfirmed*, no public source lists the real robot's): ``torso``, ``head`` and
``left_arm`` / ``right_arm``. Cost: axis-aligned boxes first, exact distances only for the pairs
whose boxes come within the margin (about 0.1 ms for both arms at rest, see the README).
"""

from __future__ import annotations

from typing import Any

from iropro_baxter.core.baxter import SIDES

#: m: a link this close to a part of the robot counts as touching it (the field's reach is larger
#: on a real robot; a small margin keeps ordinary poses such as neutral and untucked free).
MARGIN = 0.01
BODY = {"torso": "base", "head": "head"}  # reported name -> pybullet link (fixed links merged in)
#: link suffixes (after '<side>_') nearest the torso that never count against the body
NEAR_MOUNT = ("upper_shoulder", "lower_shoulder", "upper_elbow")
#: ... and those that never count against the other arm
SHOULDER = ("upper_shoulder", "lower_shoulder")


def _arm_links(link_index: dict[str, int], side: str, skip: tuple[str, ...]) -> list[int]:
    """pybullet indices of ``side``'s arm and gripper links, less those ending in ``skip``."""
    out = []
    for name, i in link_index.items():
        mine = name.startswith(f"{side}_") or name.startswith(f"{side[0]}_gripper_")
        if mine and i >= 0 and not any(name == f"{side}_{s}" for s in skip):
            out.append(i)
    return sorted(out)


class CollisionZones:
    """Per arm: whether it touches the other arm and which robot parts it touches (one world)."""

    def __init__(self, pb: Any, robot: int, link_index: dict[str, int], margin: float = MARGIN) -> None:
        self.pb, self.robot, self.margin = pb, robot, float(margin)
        self._body = {name: link_index[link] for name, link in BODY.items()}
        self._outer = {s: _arm_links(link_index, s, NEAR_MOUNT) for s in SIDES}
        self._arm = {s: _arm_links(link_index, s, SHOULDER) for s in SIDES}

    def _boxes(self, links: list[int]) -> dict[int, tuple[Any, Any]]:
        return {i: self.pb.getAABB(self.robot, i) for i in links}

    def _near(self, a: tuple[Any, Any], b: tuple[Any, Any]) -> bool:
        m = self.margin
        return all(a[0][k] - m <= b[1][k] and b[0][k] - m <= a[1][k] for k in range(3))

    def _touch(self, i: int, j: int) -> bool:
        return bool(self.pb.getClosestPoints(self.robot, self.robot, self.margin, linkIndexA=i, linkIndexB=j))

    def state(self) -> dict[str, tuple[bool, list[str]]]:
        """``{side: (other_arm, collision_object)}`` for both arms, from the current poses."""
        boxes = self._boxes(sorted({i for s in self._arm for i in self._arm[s]} | set(self._body.values())))
        out: dict[str, tuple[bool, list[str]]] = {}
        arm_contact = self._arms_touch(boxes)
        for side in SIDES:
            other = "right" if side == "left" else "left"
            names = [
                part
                for part, link in self._body.items()
                if any(self._near(boxes[i], boxes[link]) and self._touch(i, link) for i in self._outer[side])
            ]
            if arm_contact:
                names.append(f"{other}_arm")
            out[side] = (arm_contact, sorted(names))
        return out

    def _arms_touch(self, boxes: dict[int, tuple[Any, Any]]) -> bool:
        for i in self._arm["left"]:
            for j in self._arm["right"]:
                if self._near(boxes[i], boxes[j]) and self._touch(i, j):
                    return True
        return False
