"""Actions tab: the list ``name(TYPE, ...)`` with edit/copy/delete, and the action editor with its
sub-tabs 1. Perception, 2. Demonstration (see :mod:`.demonstration`) and 3. Conditions.

Every callback is one line into the controller, or a job for robot work (detect).
"""

from __future__ import annotations

from typing import Any

from ..controller import Controller, Topic
from .common import RowEditor, Section, confirm, literal_rows, msg_html
from .demonstration import DemonstrationTab

EMPTY = "Baxter hasn't learned any actions yet"


class ActionsPanel:
    def __init__(self, app: Any, ctl: Controller) -> None:
        self.app, self.ctl, self.ed = app, ctl, ctl.actions_ed
        gui = self.gui = app.server.gui
        self.tab = app.tabs.add_tab("Actions")
        with self.tab:
            self.current = gui.add_markdown("", order=0)
            self.msg = gui.add_html("", order=1)
            self.new_button = gui.add_button(
                "+ new action", order=3, hint="Teach a new action by demonstration (2. Demonstration)"
            )
            self.editor = gui.add_folder("Action editor", order=4)
        self.new_button.on_click(lambda _: self.demo.new_action())
        self.list = Section(gui, self.tab, "Baxter's actions", 2, self._build_list)
        with self.editor:
            self.header = gui.add_markdown("")
            self.name = gui.add_text("Name", "")
            self.rename = gui.add_button_group("Edit", ("Rename", "Undo last edit", "Close"))
            self.editor_msg = gui.add_html("")
            self.subtabs = gui.add_tab_group()
            self.t_perc = self.subtabs.add_tab("1. Perception")
            self.t_demo = self.subtabs.add_tab("2. Demonstration")
            self.t_cond = self.subtabs.add_tab("3. Conditions")
        self.rename.on_click(lambda e: self._header_click(e.target.value))
        with self.t_perc:
            self.detect = gui.add_button("Detect elements", order=0)
        self.detect.on_click(lambda _: app.jobs.submit("Detecting objects on the table", lambda job: ctl.detect()))
        self.params = Section(gui, self.t_perc, "Parameters and their types", 2, self._build_params)
        self.detected = Section(gui, self.t_perc, "Detected elements", 1, self._build_detected)
        self.demo = DemonstrationTab(app, ctl, self.t_demo, self)
        with self.t_cond:
            self.cond_msg = gui.add_html("", order=0)
            self.pre_row = self._row_editor("Precondition", 2)
            self.eff_row = self._row_editor("Effect", 4)
        self.eff = Section(gui, self.t_cond, "Effects", 3, lambda: self._build_cond("effect"))
        self.pre = Section(gui, self.t_cond, "Preconditions", 1, lambda: self._build_cond("precondition"))
        ctl.on_change(self.on_topic)
        self.on_topic(Topic.ACTIONS)
        self.refresh_editor()

    def _row_editor(self, label: str, order: float) -> RowEditor:
        where = label.lower()
        with self.gui.add_folder(f"Add {where}", order=order, expand_by_default=True):
            return RowEditor(
                self.gui,
                label,
                self._param_names,
                lambda e1, neg, p, e2: self.ctl.actions_ed.add_condition(where, e1, neg, p, e2),
            )

    def _param_names(self) -> list[str]:
        a = self.ed.action()
        return [p.name for p in a.schema.parameters] if a else []

    # ------------------------------------------------------------ builders
    def _build_list(self) -> None:
        rows = self.ctl.action_rows()
        if not rows:
            self.gui.add_markdown(f"*{EMPTY}*")
        for name, sig in rows:
            g = self.gui.add_button_group(sig, ("edit", "copy", "delete"))
            g.on_click(lambda e, n=name: self._row_click(n, e.target.value))

    def _row_click(self, name: str, what: str) -> None:
        if what == "edit":
            self.ed.open(name)
        elif what == "copy":
            self.ctl.copy_action(name)
        else:
            confirm(
                self.gui,
                "Delete action",
                self.ctl.delete_action_question(name),
                lambda: self.ctl.delete_action(name),
                yes="Delete",
            )

    def _header_click(self, what: str) -> None:
        if what == "Rename":
            self.ed.rename(self.name.value)
        elif what == "Undo last edit":
            self.ed.undo()
        else:
            self.ed.close()

    def _build_detected(self) -> None:
        det = self.ctl.detected
        if det is None:
            self.gui.add_markdown("*No objects detected*")
            return
        self.gui.add_markdown("\n".join(f"- **{n}** ({t.upper()})" for n, t in sorted(det.state.objects.items())))

    def _build_params(self) -> None:
        a = self.ed.action()
        if a is None:
            self.gui.add_markdown("*Open an action (edit) or teach one (+ new action)*")
            return
        types = self.ed.types()
        for p in a.schema.parameters:
            dd = self.gui.add_dropdown(p.name, tuple(types), initial_value=p.type)
            dd.on_update(
                lambda e, n=p.name, cur=p.type: e.target.value != cur and self.ed.change_type(n, e.target.value)
            )

    def _build_cond(self, where: str) -> None:
        literal_rows(
            self.gui,
            self.ed.conditions(where),
            lambda i, w=where: self.ctl.actions_ed.remove_condition(w, i),
            f"No {where}s: add one below",
        )

    # ------------------------------------------------------------ events
    def refresh_editor(self) -> None:
        a = self.ed.action()
        self.header.content = (
            f"**Editing: {a.schema.signature()}** (arm: {a.program.arm}, "
            f"{len(a.program.steps)} steps; changes are saved at once)"
            if a
            else "*No action open: press edit on an action, or + new action*"
        )
        if a is not None:
            self.name.value = a.name
        for part in (self.params, self.pre, self.eff):
            part.refresh()
        self.pre_row.refresh()
        self.eff_row.refresh()

    def on_topic(self, topic: Topic) -> None:
        if topic in (Topic.ACTIONS, Topic.DOMAINS):
            self.current.content = f"Current user: **{self.ctl.domain or '(none)'}**"
            self.list.refresh()
        if topic in (Topic.EDITOR, Topic.DOMAINS):
            self.refresh_editor()
        if topic == Topic.DETECTED:
            self.detected.refresh()
        if topic == Topic.MESSAGES:
            self.msg.content = msg_html(self.ctl.message("actions"))
            self.editor_msg.content = msg_html(self.ctl.message("editor"))
            self.cond_msg.content = msg_html(self.ctl.message("conditions"))
        self.demo.on_topic(topic)
