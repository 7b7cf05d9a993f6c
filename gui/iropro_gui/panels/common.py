"""Small viser building blocks shared by the panels: rebuildable sections, messages, row editor.

Why rebuildable sections: lists (actions, steps, conditions, plan) change length, and viser has no
list widget; a section removes its folder and adds a fresh one at the same ``order``, under a
lock because controller events arrive from job and callback threads. All handles live on
``server.gui``, so every browser tab shows the same state.
"""

from __future__ import annotations

import html
import threading
from typing import Any, Callable, Optional, Sequence

from ..controller import PREDICATE_LABELS
from ..wording import plain

NONE = "—"
#: One lock for every rebuild: viser refuses a container entered by two threads at once.
BUILD_LOCK = threading.RLock()


def msg_html(text: str) -> str:
    """A message in place: red when it reads like a refusal, else grey-blue."""
    if not text:
        return "<div></div>"
    text = plain(text)
    bad = any(
        w in text.lower()
        for w in (
            "can't",
            "cannot",
            "not ",
            "already",
            "complete",
            "error",
            "failed",
            "couldn't",
            "no ",
            "first",
            "needs",
        )
    )
    color = "#a30000" if bad else "#23527c"
    body = html.escape(text).replace("\n", "<br>")
    return f"<div style='font-size:0.85em;color:{color};padding:2px 0'>{body}</div>"


class Section:
    """A folder inside ``parent`` that is rebuilt from scratch by ``build()`` on refresh."""

    def __init__(
        self, gui: Any, parent: Any, label: str, order: float, build: Callable[[], None], expand: bool = True
    ) -> None:
        self.gui, self.parent, self.label, self.order, self.build = gui, parent, label, order, build
        self.expand = expand
        self._folder: Any = None
        self.refresh()

    def refresh(self) -> None:
        with BUILD_LOCK:
            if self._folder is not None:
                self._folder.remove()
            with self.parent:
                self._folder = self.gui.add_folder(self.label, order=self.order, expand_by_default=self.expand)
                with self._folder:
                    self.build()


def options(values: Sequence[str]) -> tuple[str, ...]:
    """Dropdown options (viser needs at least one)."""
    return tuple(values) if values else (NONE,)


def set_options(dd: Any, values: Sequence[str], keep: bool = True) -> None:
    opts = options(values)
    old = dd.value
    dd.options = opts
    dd.value = old if keep and old in opts else opts[0]


def confirm(gui: Any, title: str, question: str, on_yes: Callable[[], None], yes: str = "Yes") -> None:
    """A modal with ``question`` and Cancel / ``yes``; ``on_yes`` runs on the click thread."""
    with gui.add_modal(title) as modal:
        gui.add_markdown(question)
        gui.add_button("Cancel").on_click(lambda _: modal.close())

        def go(_: Any) -> None:
            modal.close()
            on_yes()

        gui.add_button(yes, color="red").on_click(go)


class RowEditor:
    """iRoPro's add-row widget: Element 1 · not · Predicate · Element 2 · Add.

    ``add(e1, negated, predicate, e2)`` is the controller call; ``elements()`` gives the choices;
    ``default()``, when given, the row to start from (e.g. an object and a free position, never
    "obj1 is on obj1"): used whenever both elements would be the same.
    """

    def __init__(
        self,
        gui: Any,
        label: str,
        elements: Callable[[], Sequence[str]],
        add: Callable[[str, bool, str, str], object],
        allow_not: bool = True,
        default: Optional[Callable[[], tuple[str, str]]] = None,
    ) -> None:
        self.elements, self.default = elements, default
        names = list(PREDICATE_LABELS.values())
        self._pred_by_label = {v: k for k, v in PREDICATE_LABELS.items()}
        self.e1 = gui.add_dropdown(f"{label}: element 1", options(elements()))
        self.neg = gui.add_checkbox("not", False, visible=allow_not)
        self.pred = gui.add_dropdown("predicate", tuple(names), initial_value=PREDICATE_LABELS["on"])
        self.e2 = gui.add_dropdown("element 2", options(elements()))
        self.button = gui.add_button(f"Add {label.lower()}")
        self.pred.on_update(lambda _: self._arity())
        self.button.on_click(lambda _: add(*self.row()))
        self._arity()
        self._start_row()

    def predicate(self) -> str:
        return self._pred_by_label.get(self.pred.value, self.pred.value)

    def row(self) -> tuple[str, bool, str, str]:
        e1 = "" if self.e1.value == NONE else self.e1.value
        e2 = "" if self.e2.value == NONE or self.e2.disabled else self.e2.value
        return e1, bool(self.neg.value), self.predicate(), e2

    def _arity(self) -> None:
        self.e2.disabled = self.predicate() not in ("on", "stackable")

    def refresh(self) -> None:
        els = list(self.elements())
        set_options(self.e1, els)
        set_options(self.e2, els)
        self._start_row()

    def _start_row(self) -> None:
        if self.default is None or self.e1.value != self.e2.value:
            return
        e1, e2 = self.default()
        if e1 in self.e1.options and e2 in self.e2.options:
            self.e1.value, self.e2.value = e1, e2


def literal_rows(gui: Any, lits: Sequence[Any], on_delete: Optional[Callable[[int], object]], empty: str) -> None:
    """One delete button per literal, labelled with its English sentence."""
    if not lits:
        gui.add_markdown(f"*{empty}*")
        return
    for i, lit in enumerate(lits):
        text = lit.english() if hasattr(lit, "english") else str(lit)
        if on_delete is None:
            gui.add_markdown(f"- {text}")
        else:
            gui.add_button(f"✕  {text}", hint="Delete this condition", color="gray").on_click(
                lambda _, i=i: on_delete(i)
            )
