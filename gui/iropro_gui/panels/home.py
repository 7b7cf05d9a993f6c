"""Home tab: iRoPro's welcome screen and the "user" (domain) chooser: create, select, delete."""

from __future__ import annotations

from typing import Any

from ..controller import Controller, Topic
from .common import confirm, msg_html, options, set_options

WELCOME = """### Welcome to Baxter's Programming Interface!
1. **Teach actions** + conditions (Actions tab)
2. **Solve problems**: initial state + goal state (Problems tab)

Baxter can automatically find solutions to your goal!"""


class HomePanel:
    def __init__(self, app: Any, ctl: Controller) -> None:
        self.app, self.ctl = app, ctl
        gui = app.server.gui
        self.tab = app.tabs.add_tab("Home")
        with self.tab:
            gui.add_markdown(WELCOME)
            self.current = gui.add_markdown("")
            self.users = gui.add_dropdown("User", options(ctl.domains()), initial_value=None)
            self.next = gui.add_button("NEXT", hint="Work as the selected user")
            self.new_name = gui.add_text("New user name", "")
            self.create = gui.add_button("+ Create")
            self.delete = gui.add_button("- Delete", color="red")
            self.msg = gui.add_html("")
        self.next.on_click(lambda _: self.work_as(self.users.value))
        self.create.on_click(lambda _: ctl.create_domain(self.new_name.value))
        self.delete.on_click(lambda _: self.ask_delete())
        ctl.on_change(self.on_topic)
        self.refresh()

    def work_as(self, name: str) -> None:
        """NEXT: switch to the user and say what to do now (a silent NEXT looked broken)."""
        if self.ctl.select_domain(name):
            self.ctl.say("domains", f"Working as '{name}': teach actions in the Actions tab, or solve in Problems.")

    def ask_delete(self) -> None:
        name = self.users.value
        if name in self.ctl.domains():
            confirm(
                self.app.server.gui,
                "Delete user",
                self.ctl.delete_question(name),
                lambda: self.ctl.delete_domain(name),
                yes="Delete",
            )

    def refresh(self) -> None:
        set_options(self.users, self.ctl.domains())
        if self.ctl.domain:
            self.users.value = self.ctl.domain
        self.current.content = (
            f"**Current user: {self.ctl.domain}**"
            if self.ctl.domain
            else "*No user yet: type a name and press + Create*"
        )

    def on_topic(self, topic: Topic) -> None:
        if topic == Topic.DOMAINS:
            self.refresh()
            self.new_name.value = ""
        elif topic == Topic.MESSAGES:
            self.msg.content = msg_html(self.ctl.message("domains"))
