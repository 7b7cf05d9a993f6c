"""Set the goal from the scene: drag object proxies in the 3-D view onto positions or onto each
other; the goal facts they say are put into the open problem's goal list for editing.

Why proxies on the table plane: the real objects stay drawn where they are seen (the robot has
not moved them); a translucent proxy per object sits on a handle that only slides over the table
(viser transform controls with the vertical axis and the rotations off). On release it snaps
onto the nearest position or stack top (:func:`iropro_baxter.core.arrange.drop`, refusing what
the problem's ``stackable`` facts forbid), and the goal is read off the arrangement with the
tabletop's ``on`` rules (:func:`~iropro_baxter.core.arrange.goal_atoms`). "Use as goal" adds
those facts through the problem editor (one undoable edit each) and drops goals they contradict.

Controls: the "Goal from the scene" tab of the 3D view window (Arrange the goal, Use as goal,
Reset, Cancel) and the Problems tab's "Set the goal from the scene" button.
"""

from __future__ import annotations

import threading
from typing import Any, Optional

from iropro_baxter.core.arrange import drop, goal_atoms
from iropro_baxter.core.scene_model import SceneObject
from iropro_baxter.core.tabletop import TABLE
from iropro_baxter.core.world import Atom, Literal

from .controller import Controller, Topic
from .shapes import draw

ROOT = "/world/arrange"
PROXY_OPACITY = 0.7


class GoalArranger:
    """The arrangement in progress (``now``) and its proxies; see the module docstring."""

    def __init__(self, app: Any, ctl: Controller, tab: Any) -> None:
        self.app, self.ctl = app, ctl
        gui = app.server.gui
        with tab:
            self.text = gui.add_markdown(self._idle_text())
            self.start_button = gui.add_button("Arrange the goal", hint="Drag the objects to where they should end up")
            self.facts = gui.add_markdown("")
            self.use = gui.add_button("Use as goal", color="green", disabled=True)
            self.reset = gui.add_button("Reset", disabled=True)
            self.cancel = gui.add_button("Cancel", disabled=True)
        self.start_button.on_click(lambda _: self.start())
        self.use.on_click(lambda _: self.use_as_goal())
        self.reset.on_click(lambda _: self.start())
        self.cancel.on_click(lambda _: self.stop("Arrangement cancelled: the goal is unchanged."))
        self._lock = threading.RLock()
        self.start_objects: dict[str, SceneObject] = {}
        self.now: dict[str, SceneObject] = {}
        self._controls: dict[str, Any] = {}
        self._nodes: list[Any] = []

    @property
    def active(self) -> bool:
        return bool(self._controls)

    def _idle_text(self) -> str:
        return (
            "*Open a problem and detect its objects (Problems tab), then press 'Arrange the goal' and drag "
            "each object's handle onto a position or onto another object.*"
        )

    # ------------------------------------------------------------ start / stop
    def start(self) -> bool:
        """Proxies of the open problem's objects where they are drawn now."""
        ed = self.ctl.problems_ed
        d = ed.draft
        if d is None or not d.objects:
            self.text.content = "**Nothing to arrange:** open a problem and press 'Detect world objects' first."
            return False
        drawn = {o.name: o for o in self.app.scene.objects}
        missing = sorted(n for n, t in d.objects.items() if t != "position" and n not in drawn)
        objs = {n: o for n, o in drawn.items() if n in d.objects or o.shape == "mark"}
        if missing or not any(o.shape != "mark" for o in objs.values()):
            self.text.content = (
                f"**Cannot arrange:** {', '.join(missing) or 'the objects'} are not in the 3-D view; press "
                "'Detect world objects' (1. Initial State) so that the view shows this problem's objects."
            )
            return False
        with self._lock:
            self._remove_nodes()
            self.start_objects, self.now = dict(objs), dict(objs)
            scene = self.app.server.scene
            (x0, x1), (y0, y1) = self._table_limits()
            for n, o in sorted(objs.items()):
                if o.shape == "mark":
                    continue
                # drei's PivotControls applies translation_limits to the drag's own offset from
                # where the control was created, not to the world position: give the table's
                # edges relative to this proxy (absolute ones made the first x drag jump 40 cm).
                cx, cy = float(o.center[0]), float(o.center[1])
                c = scene.add_transform_controls(
                    f"{ROOT}/{n}",
                    scale=0.1,
                    active_axes=(True, True, False),
                    disable_rotations=True,
                    translation_limits=((x0 - cx, x1 - cx), (y0 - cy, y1 - cy), (-10.0, 10.0)),
                    depth_test=False,
                    position=o.center,
                )
                self._nodes.append(draw(scene, f"{ROOT}/{n}/proxy", o, opacity=PROXY_OPACITY, at_origin=True))
                c.on_update(lambda e, n=n: getattr(e, "phase", "end") == "end" and self.dropped(n))
                self._controls[n] = c
            self.app.scene.set_hidden(set(self._controls))
        self._buttons(True)
        self.text.content = (
            "Drag each object's arrows onto a position or onto another object; it snaps there when you "
            "let go. Then press **Use as goal**."
        )
        self._show_facts()
        self.app.scene_panel.show()
        return True

    def _table_limits(self) -> tuple[tuple[float, float], tuple[float, float]]:
        (cx, cy), (sx, sy) = TABLE.center_xy, TABLE.size
        return (cx - sx / 2, cx + sx / 2), (cy - sy / 2, cy + sy / 2)

    def _on_table(self, xy: Any) -> tuple[float, float]:
        """``xy`` clamped onto the table: the browser's limits are relative to where a handle
        started, and a snap moves it after that, so the server makes sure."""
        (x0, x1), (y0, y1) = self._table_limits()
        return min(max(float(xy[0]), x0), x1), min(max(float(xy[1]), y0), y1)

    def _remove_nodes(self) -> None:
        for h in list(self._nodes) + list(self._controls.values()):
            try:
                h.remove()
            except Exception:
                pass
        self._nodes, self._controls = [], {}

    def stop(self, text: str = "") -> None:
        with self._lock:
            self._remove_nodes()
            self.app.scene.set_hidden(set())
        self._buttons(False)
        self.facts.content = ""
        self.text.content = text or self._idle_text()

    def problem_changed(self) -> None:
        """Another problem opened or a new detection: an arrangement of the old objects ends."""
        d = self.ctl.problems_ed.draft
        if self.active and (d is None or set(self._controls) - set(d.objects)):
            self.stop("The problem changed: arrange again.")

    # ------------------------------------------------------------ dragging
    def _stackable(self, what: str, on: str) -> bool:
        d = self.ctl.problems_ed.draft
        atoms = d.atoms if d is not None else set()
        known = [a for a in atoms if a.predicate == "stackable" and a.args[:1] == (what,)]
        return not known or Atom("stackable", (what, on)) in atoms

    def dropped(self, name: str, xy: Optional[tuple[float, float]] = None) -> str:
        """``name``'s handle was let go (at ``xy``, default: where its handle is): snap, move the
        proxies, show the facts. Returns the sentence shown."""
        with self._lock:
            c = self._controls.get(name)
            if c is None:
                return ""
            where = self._on_table(xy if xy is not None else tuple(c.position)[:2])
            self.now, d = drop(self.now, name, where, self.app.scene.table_top_z, stackable=self._stackable)
            for n, h in self._controls.items():
                h.position = self.now[n].center
        self.text.content = d.message
        self._show_facts()
        return d.message

    def goal(self) -> list[Atom]:
        with self._lock:
            return goal_atoms(self.start_objects, self.now, self.app.scene.table_top_z)

    def _show_facts(self) -> None:
        g = self.goal()
        self.facts.content = (
            "**Goal from this arrangement:**\n" + "\n".join(f"- {Literal(a).english()}" for a in g)
            if g
            else "*No goal yet: move an object onto a position or onto another object.*"
        )
        self.use.disabled = not g

    def use_as_goal(self) -> bool:
        """Add the arrangement's facts to the goal list, drop goals they contradict (another
        support for a moved object), end the arrangement and open the goal list."""
        g = self.goal()
        if not g:
            self.text.content = "**No goal yet:** move an object onto a position or onto another object."
            return False
        ed = self.ctl.problems_ed
        ok = all(ed.add_goal(a.args[0], False, "on", a.args[1]) or Literal(a) in ed.goals() for a in g)
        moved = {a.args[0]: a.args[1] for a in g}
        for lit in list(ed.goals()):
            a = lit.atom
            if lit.positive and a.predicate == "on" and a.args[0] in moved and a.args[1] != moved[a.args[0]]:
                ed.remove_goal(ed.goals().index(lit))
        words = "; ".join(Literal(a).english() for a in g)
        if ok:
            self.ctl.say("goals", f"Goal set from the scene: {words}. Edit it below, then press Solve problem.")
            self.ctl.emit(Topic.PROBLEM)
            self.stop(f"Done: {words}. The goal list (Problems → 2. Goal State) shows it for editing.")
        else:
            self.text.content = f"**Some goals were refused:** {self.ctl.message('goals')}"
        return ok

    def _buttons(self, on: bool) -> None:
        self.use.disabled = not on
        self.reset.disabled = not on
        self.cancel.disabled = not on
