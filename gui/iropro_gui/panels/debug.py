"""Debug tab ("Review Baxter's actions"): the actions with their conditions, the planner's
diagnosis of a failed solve with one-click fixes, and the step-by-step plan simulation.

iRoPro's debug menu was static hints; here the planner explains *why* and each fix is a button
(a job: apply the fix, then solve again, so the user sees at once whether it helped).
"""

from __future__ import annotations

import html
from typing import Any

from iropro_baxter.core.actions.edits import effect_literals
from iropro_baxter.core.planning.simulate import describe_state

from ..controller import Controller, Topic
from ..wording import plain, unique_fixes
from .common import Section, msg_html


class DebugPanel:
    def __init__(self, app: Any, ctl: Controller, problems: Any) -> None:
        self.app, self.ctl, self.ed, self.problems = app, ctl, ctl.problems_ed, problems
        gui = self.gui = app.server.gui
        self.tab = app.tabs.add_tab("Debug")
        with self.tab:
            self.msg = gui.add_html("", order=0)
            self.undo = gui.add_button(
                "Undo last fix", order=0.5, color="gray", hint="Put the action or the problem back as it was"
            )
        self.undo.on_click(
            lambda _: self.app.jobs.submit("Undoing the fix and solving again", lambda job: self._undo())
        )
        self.diag = Section(gui, self.tab, "Why there is no plan", 1, self._build_diag)
        self.sim = Section(gui, self.tab, "Plan simulation (step by step)", 2, self._build_sim)
        self.actions = Section(gui, self.tab, "Baxter's existing actions", 3, self._build_actions, expand=False)
        ctl.on_change(self.on_topic)

    def _build_diag(self) -> None:
        d = self.ed.diagnosis()
        if d is None:
            res = self.ed.result
            self.gui.add_markdown(
                "*Solve a problem: if Baxter finds no plan, the reasons appear here.*"
                if res is None or res.ok
                else f"*{plain(res.message)}*"
            )
            return
        self.gui.add_markdown(f"**{plain(d.summary)}**")
        self.gui.add_markdown("\n".join(f"- {plain(f.text)}" for f in d.findings))
        # each fix once, its whole text in words (a button label is cut off), then its button
        for k, (i, j, text) in enumerate(unique_fixes(d.findings), 1):
            self.gui.add_markdown(f"**Fix {k}:** {plain(text)}")
            b = self.gui.add_button(f"Apply fix {k}", color="blue", hint=plain(text))
            b.on_click(
                lambda _, i=i, j=j: self.app.jobs.submit(
                    "Applying the fix and solving again", lambda job: self._fix(i, j)
                )
            )

    def _fix(self, finding: int, fix: int) -> bool:
        return self.ed.apply_fix(finding, fix, solving=True) and self.ed.solve(self.problems.mode_value())

    def _undo(self) -> bool:
        if not self.ed.undo_fix():
            return False
        self.ed.solve(self.problems.mode_value())  # no plan again is the expected outcome, not a failed undo
        return True

    def _build_sim(self) -> None:
        sim = self.ed.simulation
        text = self.ed.sim_text()
        self.gui.add_html(f"<pre style='font-size:0.8em;white-space:pre-wrap'>{html.escape(plain(text))}</pre>")
        if sim is not None and sim.steps:
            g = self.gui.add_button_group(f"Step {self.ed.sim_index + 1} of {len(sim.steps)}", ("◀ previous", "next ▶"))
            g.on_click(lambda e: self.ed.sim_move(-1 if e.target.value.startswith("◀") else 1))

    def _build_actions(self) -> None:
        acts = self.ctl.actions()
        if not acts:
            self.gui.add_markdown("*Baxter hasn't learned any actions yet*")
        for a in acts:
            s = a.schema
            pre = "".join(f"<li>{html.escape(plain(l.english()))}</li>" for l in sorted(s.preconditions))
            eff = "".join(f"<li>{html.escape(plain(l.english()))}</li>" for l in sorted(effect_literals(s)))
            self.gui.add_html(
                f"<div style='font-size:0.85em'><b>{html.escape(s.signature())}</b><br>"
                f"Preconditions:<ul>{pre}</ul>Effects:<ul>{eff}</ul></div>"
            )
        d = self.ed.draft
        if d is not None:
            self.gui.add_markdown(
                "**Hint 1:** my action effects must achieve the goal states:\n"
                + "\n".join(f"- {g.english()}" for g in self.ed.goals())
            )
            self.gui.add_markdown(
                "**Hint 2:** the right actions must be possible in the initial states:\n"
                + "\n".join(f"- {l}" for l in describe_state(d.problem().init))
            )

    def on_topic(self, topic: Topic) -> None:
        if topic in (Topic.PLAN, Topic.DEBUG):
            self.diag.refresh()
            self.sim.refresh()
        if topic in (Topic.ACTIONS, Topic.PROBLEM, Topic.DEBUG, Topic.DOMAINS):
            self.actions.refresh()
        if topic == Topic.MESSAGES:
            self.msg.content = msg_html(self.ctl.message("debug"))
