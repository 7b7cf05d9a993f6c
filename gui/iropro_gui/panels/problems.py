"""Problems tab: the list (+ new problem, open, delete) and the editor with 1. Initial State
(detect world objects, editable types, facts), 2. Goal State (the same row editor, Solve) and
3. Generated Plan (numbered steps, Execute with confirm-each-step or autonomous, progress and
the execution pause questions: run / retry / replan / skip / abort).
"""

from __future__ import annotations

import html
from typing import Any

from ..controller import Controller, Topic
from .common import RowEditor, Section, confirm, literal_rows, msg_html

MODES = {"FF (fast)": "ff", "Optimal (shortest plan)": "optimal", "Auto": "auto"}
EXEC_MODES = ("Confirm each step", "Autonomous")
EMPTY = "No problems have been created for Baxter to solve."


class ProblemsPanel:
    def __init__(self, app: Any, ctl: Controller) -> None:
        self.app, self.ctl, self.ed = app, ctl, ctl.problems_ed
        gui = self.gui = app.server.gui
        jobs = app.jobs
        self.tab = app.tabs.add_tab("Problems")
        with self.tab:
            self.msg = gui.add_html("", order=0)
            self.new = gui.add_button("+ new problem", order=2)
            self.editor = gui.add_folder("Problem editor", order=3)
        self.new.on_click(lambda _: self.ed.new())
        self.list = Section(gui, self.tab, "Baxter's problems", 1, self._build_list)
        with self.editor:
            self.header = gui.add_markdown("")
            self.undo = gui.add_button("Undo last edit")
            self.prob_msg = gui.add_html("")
            tabs = gui.add_tab_group()
            self.t_init, self.t_goal, self.t_plan = (
                tabs.add_tab("1. Initial State"),
                tabs.add_tab("2. Goal State"),
                tabs.add_tab("3. Generated Plan"),
            )
        self.undo.on_click(lambda _: self.ed.undo())
        with self.t_init:
            self.detect = gui.add_button("Detect world objects", order=0)
            self.init_msg = gui.add_html("", order=3)
            with gui.add_folder("Add initial state", order=4):
                self.init_row = RowEditor(
                    gui, "Initial state", self._objects, self.ed.add_fact, allow_not=False, default=self.ed.default_pair
                )
        self.detect.on_click(lambda _: jobs.submit("Detecting world objects", lambda job: self.ed.detect()))
        self.facts = Section(gui, self.t_init, "Initial States", 2, self._build_facts)
        self.objects = Section(gui, self.t_init, "Detected World Objects", 1, self._build_objects)
        with self.t_goal:
            self.goal_msg = gui.add_html("", order=1)
            with gui.add_folder("Add goal", order=2):
                self.goal_row = RowEditor(gui, "Goal", self._objects, self.ed.add_goal, default=self.ed.default_pair)
            self.from_scene = gui.add_button(  # the 3D view window's arrangement (gui/iropro_gui/arrange.py)
                "Set the goal from the scene",
                order=2.5,
                hint="Drag the objects in the 3D view to where they should end up",
            )
            self.mode = gui.add_dropdown("Planner", tuple(MODES), order=3)
            self.solve = gui.add_button("Solve problem", order=4, color="green")
        self.solve.on_click(lambda _: jobs.submit("Solving", lambda job: self._solve()))
        self.from_scene.on_click(lambda _: app.scene_panel.arranger.start())
        self.goals = Section(gui, self.t_goal, "Goal States", 0, self._build_goals)
        with self.t_plan:
            self.plan_msg = gui.add_html("", order=0)
            self.preview = gui.add_button(  # the 3D view window's plan preview (gui/iropro_gui/preview.py)
                "Preview in 3D", order=1.5, hint="Play the plan on ghosts in the 3D view before Execute"
            )
            self.exec_mode = gui.add_dropdown("Execution", EXEC_MODES, order=2)
            self.execute = gui.add_button(
                "Execute",
                order=3,
                color="green",
                hint="If the actions have been generated correctly, Baxter executes the plan",
            )
            self.exec_msg = gui.add_html("", order=4)
        self.pause = Section(gui, self.t_plan, "Waiting for you", 5, self._build_pause)
        self.plan = Section(gui, self.t_plan, "Plan", 1, self._build_plan)
        self.preview.on_click(lambda _: app.scene_panel.preview.start_job())
        self.execute.on_click(
            lambda _: jobs.submit(
                "Executing the plan",
                lambda job: self.ed.execute(job, self.exec_mode.value == EXEC_MODES[0], MODES[self.mode.value]),
            )
        )
        ctl.on_change(self.on_topic)
        self.refresh()

    def mode_value(self) -> str:
        return MODES[self.mode.value]

    def _solve(self) -> None:
        """iRoPro: with no goal yet, the row being edited is used as the goal."""
        if self.ed.draft is not None and not self.ed.draft.goals and self.goal_row.row()[0]:
            self.ed.add_goal(*self.goal_row.row())
        self.ed.solve(MODES[self.mode.value])

    def _objects(self) -> list[str]:
        return sorted(self.ed.draft.objects) if self.ed.draft else []

    # ------------------------------------------------------------ builders
    def _build_list(self) -> None:
        rows = self.ed.problem_rows()
        if not rows:
            self.gui.add_markdown(f"*{EMPTY}*")
        for n, goals in rows:
            self.gui.add_markdown(f"**{n}**: goal {html.escape(goals)}")
            g = self.gui.add_button_group(n, ("open", "delete"))
            g.on_click(
                lambda e, n=n: (
                    self.ed.open(n)
                    if e.target.value == "open"
                    else confirm(
                        self.gui, "Delete problem", f"Delete problem '{n}'?", lambda: self.ed.delete(n), yes="Delete"
                    )
                )
            )

    def _build_objects(self) -> None:
        d = self.ed.draft
        if d is None or not d.objects:
            self.gui.add_markdown("*No objects detected: press 'Detect world objects'*")
            return
        types = self.ctl.actions_ed.types()
        for o, t in sorted(d.objects.items()):
            dd = self.gui.add_dropdown(o, tuple(types), initial_value=t)
            dd.on_update(lambda e, o=o, t=t: e.target.value != t and self.ed.set_object_type(o, e.target.value))

    def _build_facts(self) -> None:
        """Where things are first; the many "can be stacked on" facts folded away below them."""
        facts = list(enumerate(self.ed.facts()))
        main = [(i, a) for i, a in facts if a.predicate != "stackable"]
        stack = [(i, a) for i, a in facts if a.predicate == "stackable"]
        literal_rows(
            self.gui, [_Fact(a) for _, a in main], lambda k: self.ed.remove_fact(main[k][0]), "No initial states"
        )
        if stack:
            with self.gui.add_folder(f"What can be stacked on what ({len(stack)})", expand_by_default=False):
                literal_rows(self.gui, [_Fact(a) for _, a in stack], lambda k: self.ed.remove_fact(stack[k][0]), "")

    def _build_goals(self) -> None:
        literal_rows(self.gui, self.ed.goals(), self.ed.remove_goal, "No goal yet: add one below, then Solve")

    def _build_plan(self) -> None:
        lines = self.ed.plan_lines()
        if not lines:
            self.gui.add_markdown(f"*{self.ed.no_plan_text()}*")
            return
        words = self.ed.plan_sentences()
        self.gui.add_markdown(
            "\n".join(
                f"{i}. {html.escape(w)} (`{l.split(': ', 1)[1]}`)" for i, (w, l) in enumerate(zip(words, lines), 1)
            )
        )

    def _build_pause(self) -> None:
        p = self.ed.pause
        if not p.choices:
            self.gui.add_markdown("*Nothing to decide*")
            return
        self.gui.add_markdown(p.question)
        g = self.gui.add_button_group("Choose", p.choices)
        g.on_click(lambda e: self.ed.answer(e.target.value))

    # ------------------------------------------------------------ events
    def refresh(self) -> None:
        d = self.ed.draft
        self.header.content = (
            f"**Problem: {d.name}** ({len(d.objects)} objects, {len(d.goals)} goals; saved when it has a goal)"
            if d
            else "*No problem open: + new problem or open one*"
        )
        for s in (self.objects, self.facts, self.goals):
            s.refresh()
        self.init_row.refresh()
        self.goal_row.refresh()

    def on_topic(self, topic: Topic) -> None:
        if topic in (Topic.PROBLEMS, Topic.DOMAINS):
            self.list.refresh()
        if topic in (Topic.PROBLEM, Topic.DOMAINS, Topic.PROBLEMS):
            self.refresh()
        if topic == Topic.PLAN:
            self.plan.refresh()
        if topic == Topic.EXECUTION:
            self.pause.refresh()
            self.execute.disabled = self.ed.exec_state == "running"
        if topic == Topic.MESSAGES:
            m = self.ctl.message
            self.msg.content = msg_html(m("problems"))
            self.prob_msg.content = msg_html(m("problem"))
            self.init_msg.content = msg_html(m("initial"))
            self.goal_msg.content = msg_html(m("goals"))
            self.plan_msg.content = msg_html(m("plan"))
            self.exec_msg.content = msg_html(m("execution"))


class _Fact:
    """An initial-state atom shown as a sentence."""

    def __init__(self, atom: Any) -> None:
        from iropro_baxter.core.world import Literal

        self._lit = Literal(atom)

    def english(self) -> str:
        return self._lit.english()
