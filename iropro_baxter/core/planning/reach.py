"""Reach-aware planning, the geometric half: which bindings of an action the arm can execute.

Why: the planner binds any position or object of the right type, and iRoPro's default four
positions are not all in reach of both arms (the claw does not reach posA, the suction does not
reach posC near the table). Half of the plans a one-arm action can produce then failed at their
first step. Task-and-motion planners (PDDLStream) check a symbolic binding's geometric
feasibility before it is used; we do the same, cheaply, before the search: for each action and
each candidate binding of each parameter its keyframes are relative to, every keyframe of the
taught program (with its approach and retreat point, :data:`APPROACH` along the tool axis or
above) must have an IK solution at the *perceived* landmark pose. :mod:`.reach_task` turns the
answers into a static fact per action and parameter in the generated task; the action as the
user taught it is not changed.

The check is a port: ``reach(arm, pose, seed) -> joints | None`` (on the product's paths the robot
IO's ``solve_ik``; a fake in unit tests), and optionally ``collides(arm, joints) -> obstacle | None``
(a collision checker of the robot against the table and itself: movable objects must not count,
they may be gone when the step runs). A contact with the landmark the keyframe is relative to, or
with the held object, is allowed (a grasp touches its object).

Positions are the important case: they are static, so a position's answer holds for the whole
plan (and is cached for the session). Objects move during a plan; an object parameter is checked
at the object's perceived pose; when the domain's actions use both arms, one out of reach there is
ruled out only if it would also be out of reach standing on every position (another step may first bring it into reach; an object
moved out of reach is not caught here: the executor then fails that step before moving). To cover the second case
for positions when the domain's actions use both arms, a parameter the object is taken *from* (a
positive precondition ``on ?obj ?from``) is checked too: the pick keyframes must be reachable
with the object standing on each candidate position. Results are cached per (action program, parameter, landmark, landmark pose to the mm,
held object's type and height), so replanning is cheap.

Pure: no ROS, no simulator. The executor's choice among equivalent grips (an object's symmetry
turns, :func:`~iropro_baxter.core.poses.grip_candidates`) depends on the arm's joints at run time;
here a keyframe is reachable when *some* allowed grip has an IK solution at the keyframe and at
its approach and retreat points.
"""

from __future__ import annotations

import hashlib
import threading
from dataclasses import dataclass
from itertools import product
from typing import Callable, Iterable, Mapping, Optional

from ..actions.program import BASE, GripperStep, PoseKeyframe, Program, ProgramError
from ..actions.schema import ActionSchema
from ..domain import Domain
from ..geometry import Pose
from ..moves import approach_candidates, retreat_paths
from ..poses import carry_anchor, grip_candidates, grip_turns, pivot_of, target_pose
from ..world import Landmark, PredicateSig, State, TypeHierarchy

#: m: the approach/retreat distance of a grasp point (the program executor's ``APPROACH_HEIGHT``).
APPROACH = 0.10
#: Answers kept at most; a long session of perceived objects (each pose to the mm) starts afresh.
MAX_CACHE = 20_000

Joints = Mapping[str, float]
#: The IK port: joint angles that put ``arm``'s gripper at ``pose`` starting from ``seed``, or None.
ReachFn = Callable[[str, Pose, Optional[Joints]], Optional[Joints]]
#: A collision checker: the name of what ``arm`` at ``joints`` collides with, or None.
CollidesFn = Callable[[str, Joints], Optional[str]]

#: Why a parameter is checked, for the plain-language diagnosis (see :func:`role_of`).
PUT, TAKE, PICK, USE = "put", "take", "pick", "use"


@dataclass(frozen=True)
class ReachFacts:
    """The answer for one action parameter: which objects of the problem it may be bound to.

    ``reachable`` lists every candidate that passed or could not be checked (no perceived pose:
    nothing is ruled out without evidence); ``unreachable`` has (name, why) pairs.
    """

    action: str
    parameter: str
    type: str
    arm: str
    role: str
    reachable: tuple[str, ...]
    unreachable: tuple[tuple[str, str], ...] = ()


@dataclass(frozen=True)
class ReachPredicate(PredicateSig):
    """The signature of a reach fact, with what the diagnosis needs to word it: which action's
    parameter it restricts, the action's arm, the parameter's role (:func:`.reach.role_of`) and
    the candidates ruled out."""

    action: str = ""
    parameter: str = ""
    arm: str = ""
    role: str = USE
    unreachable: tuple[str, ...] = ()


def is_reach(sig: object) -> bool:
    """True for the signature of a reach fact (added by :func:`.reach_task.with_reach`)."""
    return isinstance(sig, ReachPredicate)


def role_of(schema: ActionSchema, param: str) -> str:
    """What the action does with ``param``: :data:`PUT` something on it, :data:`TAKE` something
    off it, :data:`PICK` it up, or (otherwise) :data:`USE` it."""
    var = "?" + param
    if any(a.predicate == "on" and a.args[1:] == (var,) for a in schema.add_effects):
        return PUT
    if any(a.predicate == "on" and a.args[:1] == (var,) for a in schema.add_effects):
        return PICK
    if any(a.predicate == "on" and a.args[1:] == (var,) for a in schema.del_effects):
        return TAKE
    return USE


def program_key(program: Program) -> str:
    """A fingerprint of a program: a re-taught action with the same name is checked again."""
    return hashlib.sha1(repr((program.arm, program.steps)).encode()).hexdigest()[:16]


def _lm_key(lm: Landmark) -> tuple[object, ...]:
    """A landmark's pose to the mm (and its orientation to 1e-3) and its size: the cache key."""
    return (
        lm.type,
        tuple(round(c, 3) for c in lm.position),
        tuple(round(c, 3) for c in lm.orientation),
        tuple(round(c, 3) for c in lm.dims),
    )


def _shown(p: Iterable[float]) -> str:
    return "(" + ", ".join(f"{c:.3f}" for c in p) + ")"


class ReachChecker:
    """Answers "can ``program`` be executed with this landmark bound to this parameter?", cached.

    ``reach`` is the IK port; ``collides`` an optional collision checker; ``approach`` the
    approach/retreat distance the program executor uses. Thread-safe (the GUI plans in jobs).
    """

    def __init__(self, reach: ReachFn, collides: Optional[CollidesFn] = None, approach: float = APPROACH) -> None:
        self.reach, self.collides, self.approach = reach, collides, approach
        self._cache: dict[tuple[object, ...], tuple[bool, str]] = {}
        self._lock = threading.Lock()
        self.ik_calls = 0  # how many times ``reach`` was asked (tests and logs)

    def clear(self) -> None:
        """Forget every answer (e.g. after the robot or the table changed)."""
        with self._lock:
            self._cache.clear()

    # ------------------------------------------------------------------ one pose

    def _solve(self, arm: str, pose: Pose, seed: Optional[Joints]) -> Optional[Joints]:
        self.ik_calls += 1
        return self.reach(arm, pose, seed)

    def _blocked(self, arm: str, joints: Joints, allowed: set[str]) -> Optional[str]:
        if self.collides is None:
            return None
        hit = self.collides(arm, joints)
        return None if hit is None or hit in allowed else hit

    def keyframe(self, program: Program, index: int, frames: Mapping[str, Landmark]) -> tuple[bool, str]:
        """(reachable, why not) for pose keyframe ``index`` with its landmarks bound to ``frames``:
        the keyframe, as the executor solves it (the demonstrated joints as seed, then the IO's own, over
        the grips the gripped object's symmetry allows), and for a grasp point its approach and
        retreat points, seeded with the keyframe's solution."""
        steps, arm = program.steps, program.arm
        s = steps[index]
        assert isinstance(s, PoseKeyframe)
        try:
            pose = target_pose(steps, index, frames)
        except ProgramError as e:
            return False, str(e)
        nxt = steps[index + 1] if index + 1 < len(steps) else None
        grasp = isinstance(nxt, GripperStep) and s.reference != BASE and self.approach > 0
        closes = bool(isinstance(nxt, GripperStep) and nxt.close)
        allowed = {lm.name for lm in frames.values()}
        why = f"no IK solution at {_shown(pose[0])}"
        for c in grip_candidates(pose, grip_turns(steps, index, frames), pivot_of(s.reference, frames)):
            sol = self._solve(arm, c, s.seed or None)  # a failed seed falls back to the IO's own (RobotIO.solve_ik)
            if sol is None:
                continue
            hit = self._blocked(arm, sol, allowed)
            if hit is not None:
                why = f"the arm would hit {hit} at {_shown(c[0])}"
                continue
            if not grasp:
                return True, ""
            # as the executor: a nearer (or, for a side grasp, diagonal) approach or retreat point
            # serves when the one ``approach`` away is not reachable or not free
            ups = approach_candidates(c, self.approach, closes)
            aways = [path[-1] for path in retreat_paths(c, self.approach, holding=closes)]
            ok = True
            for what, points in (("approach", ups), ("retreat", aways)):
                if what == "retreat" and max(abs(a - b) for a, b in zip(aways[0][0], ups[0][0])) < 1e-3:
                    break  # a vertical tool leaves the way it came: already solved
                found, failure = False, ""
                for p in points:
                    psol = self._solve(arm, p, sol)
                    hit = None if psol is None else self._blocked(arm, psol, allowed)
                    if psol is not None and hit is None:
                        found = True
                        break
                    failure = failure or (
                        f"no IK solution for the {what} point {_shown(p[0])}"
                        if psol is None
                        else f"the arm would hit {hit} at the {what} point {_shown(p[0])}"
                    )
                if not found:
                    ok, why = False, failure
                    break
            if ok:
                return True, ""
        return False, why

    def _cached(self, key: tuple[object, ...], compute: Callable[[], tuple[bool, str]]) -> tuple[bool, str]:
        with self._lock:
            hit = self._cache.get(key)
        if hit is not None:
            return hit
        out = compute()
        with self._lock:
            if len(self._cache) >= MAX_CACHE:
                self._cache.clear()
            self._cache[key] = out
        return out

    # ------------------------------------------------------------------ one binding

    def binding(
        self,
        action: str,
        program: Program,
        param: str,
        landmark: Landmark,
        contexts: Mapping[str, list[Landmark]],
        indices: Optional[list[int]] = None,
        tag: str = "",
    ) -> tuple[bool, str]:
        """(reachable, why not) of every keyframe relative to ``param`` (or those in ``indices``)
        with ``landmark`` bound to it. ``contexts`` gives, for a held object's reference, the
        stand-ins of each type and height it may be bound to: a place pose must be reachable with
        every one (execution adds the bound held object's height)."""
        steps = program.steps
        mine = (
            indices
            if indices is not None
            else [i for i, s in enumerate(steps) if isinstance(s, PoseKeyframe) and s.reference == param]
        )
        anchors = sorted({a for i in mine if (a := carry_anchor(steps, i)) is not None})
        choices = [contexts.get(a) or [] for a in anchors]
        if any(not c for c in choices):  # a held object with no perceived candidate: cannot be checked
            return True, ""
        for combo in product(*choices):
            frames = {param: landmark, **{a: lm for a, lm in zip(anchors, combo)}}
            key = (
                program_key(program),
                action.lower(),
                param,
                tag,
                landmark.name,
                _lm_key(landmark),
                tuple((a, lm.type, round(lm.dims[2], 3)) for a, lm in zip(anchors, combo)),
            )

            def compute(frames: dict[str, Landmark] = frames) -> tuple[bool, str]:
                for i in mine:
                    ok, why = self.keyframe(program, i, frames)
                    if not ok:
                        return False, f"keyframe {i + 1}: {why}"
                return True, ""

            ok, why = self._cached(key, compute)
            if not ok:
                return False, why
        return True, ""

    # ------------------------------------------------------------------ a whole domain

    def facts(
        self, domain: Domain, state: State, programs: Mapping[str, Program], landmarks: Mapping[str, Landmark]
    ) -> list[ReachFacts]:
        """The reach facts of every action of ``domain`` that has a program, over the objects of
        ``state`` (candidates without a perceived landmark of the same type stay allowed).

        The positions an object is taken *from* are checked only when the domain's actions use
        both arms: with one arm, an object gets onto a position only by a place that arm reaches
        (an object there from the start is checked where it is), so the check would only cost
        IK calls."""
        progs = {k.lower(): v for k, v in programs.items()}
        used = [(schema, progs[schema.name.lower()]) for schema in domain.actions if schema.name.lower() in progs]
        two_arms = len({program.arm for _, program in used}) > 1
        out: list[ReachFacts] = []
        for schema, program in used:
            out += self._action_facts(schema, program, domain.types, state, landmarks, two_arms)
        return out

    def _action_facts(
        self,
        schema: ActionSchema,
        program: Program,
        types: TypeHierarchy,
        state: State,
        landmarks: Mapping[str, Landmark],
        supports: bool = True,
    ) -> list[ReachFacts]:
        params = {p.name: p for p in schema.parameters}
        refs = [r for r in program.references() if r in params]
        seen = _Seen(state, landmarks, types)
        contexts = {r: seen.stand_ins(params[r].type) for r in params}
        for r in program.references():  # a landmark the program names directly, not a parameter
            if r not in params and r in landmarks:
                contexts[r] = [landmarks[r]]
        results: dict[str, dict[str, tuple[bool, str]]] = {}
        spots = [lm for lm in landmarks.values() if _is_position(lm, types)]
        for r in refs:
            results[r] = {}
            for c, lm in seen.candidates(params[r].type).items():
                ok, why = self.binding(schema.name, program, r, lm, contexts)
                if not ok and supports and not _is_position(lm, types):
                    ok = self._reachable_somewhere(schema.name, program, r, lm, spots, contexts)
                results[r][c] = (ok, why)
        for obj, support in _supports(schema, refs) if supports else []:
            results.setdefault(support, {})
            picks = [
                i
                for i, s in enumerate(program.steps)
                if isinstance(s, PoseKeyframe) and s.reference == obj and carry_anchor(program.steps, i) is None
            ]
            for c, lm in seen.candidates(params[support].type).items():
                if not _is_position(lm, types) or not picks:
                    continue
                for stand_in in contexts[obj]:
                    ok, why = self.binding(
                        schema.name, program, obj, _standing_on(stand_in, lm), contexts, picks, tag=f"on:{support}"
                    )
                    if not ok:
                        results[support][c] = (False, f"picking it up from there: {why}")
                        break
        out = []
        for p, res in results.items():
            if not any(not ok for ok, _ in res.values()):
                continue
            bad = tuple(sorted((c, why) for c, (ok, why) in res.items() if not ok))
            names = {c for c, _ in bad}
            allowed = tuple(o for o in state.of_type(params[p].type, types) if o not in names)
            role = role_of(schema, p) if p in refs else TAKE
            out.append(ReachFacts(schema.name, p, params[p].type, program.arm, role, allowed, bad))
        return out

    def _reachable_somewhere(
        self,
        action: str,
        program: Program,
        param: str,
        lm: Landmark,
        spots: list[Landmark],
        contexts: Mapping[str, list[Landmark]],
    ) -> bool:
        """With actions on both arms an object moves during a plan (the other arm may first put it
        elsewhere: study task 8 stacks a ROOF on a CUBE the suction first brings into the claw's
        reach), so an object out of reach where it stands is ruled out only if it would also be out
        of reach standing on every position. (With one arm, an object its arm cannot reach stays
        where it is.) The stand-in is named by type and position, so the
        answer is cached for every object of that type and size."""
        for spot in spots:
            stand_in = _standing_on(lm, spot)
            stand_in = Landmark(f"{lm.type}@{spot.name}", lm.type, stand_in.position, stand_in.orientation, lm.dims)
            if self.binding(action, program, param, stand_in, contexts, tag="moved")[0]:
                return True
        return False


class _Seen:
    """The problem's objects as perceived: candidates of a type, stand-ins of held objects."""

    def __init__(self, state: State, landmarks: Mapping[str, Landmark], types: TypeHierarchy) -> None:
        self.state, self.landmarks, self.types = state, landmarks, types

    def candidates(self, t: str) -> dict[str, Landmark]:
        """Objects of type ``t`` whose landmark was perceived with their type (a landmark of
        another type is from another detection: not evidence about this object)."""
        out = {}
        for o in self.state.of_type(t, self.types):
            lm = self.landmarks.get(o)
            if lm is not None and lm.type == self.state.objects[o]:
                out[o] = lm
        return out

    def stand_ins(self, t: str) -> list[Landmark]:
        """One landmark per (type, height) among the graspable candidates of type ``t``."""
        out: dict[tuple[str, float], Landmark] = {}
        for lm in self.candidates(t).values():
            if not _is_position(lm, self.types):
                out.setdefault((lm.type, round(lm.dims[2], 3)), lm)
        return [out[k] for k in sorted(out)]


def _is_position(lm: Landmark, types: TypeHierarchy) -> bool:
    return lm.type in types.parents and "position" in types.parents and types.is_a(lm.type, "position")


def _supports(schema: ActionSchema, refs: list[str]) -> list[tuple[str, str]]:
    """(object, support) parameter pairs of positive ``on ?obj ?support`` preconditions where the
    object is a keyframe reference (it is picked up there)."""
    names = {p.name for p in schema.parameters}
    out = []
    for lit in sorted(schema.preconditions):
        a = lit.atom
        if lit.positive and a.predicate == "on" and len(a.args) == 2:
            obj, sup = (x.lstrip("?") for x in a.args)
            if obj in refs and sup in names and sup != obj:
                out.append((obj, sup))
    return out


def _standing_on(obj: Landmark, support: Landmark) -> Landmark:
    """``obj`` as it would stand on ``support`` (a position): centred, upright, at yaw 0."""
    x, y, z = support.position
    return Landmark(
        obj.name, obj.type, (x, y, z + support.dims[2] / 2 + obj.dims[2] / 2), (0.0, 0.0, 0.0, 1.0), obj.dims
    )


__all__ = [
    "APPROACH",
    "ReachFn",
    "CollidesFn",
    "ReachFacts",
    "ReachPredicate",
    "is_reach",
    "ReachChecker",
    "role_of",
    "program_key",
    "PUT",
    "TAKE",
    "PICK",
    "USE",
]
