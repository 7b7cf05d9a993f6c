"""Name validation (issue 17, item 6): properties and the trailing-newline regression.

A name reaches PDDL text and file paths, so an accepted name must be exactly one PDDL token made
of the allowed characters. ``$`` in the old pattern also matched before a final newline, so
``house\\n`` passed and sat beside ``house`` (a PDDL export then held two ``(:action move``).
"""

from __future__ import annotations

import re
from pathlib import Path

import badkit as K
import pytest
from hypothesis import given
from hypothesis import strategies as st

from iropro_baxter.core.actions import edits as E
from iropro_baxter.core.library import Library
from iropro_baxter.core.names import RESERVED, NameError_, check_name, check_type_name, is_valid_name

ALLOWED = set("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-")
near_names = st.builds(
    lambda base, tail: base + tail,
    st.from_regex(r"\A[A-Za-z][A-Za-z0-9_-]{0,50}\Z"),
    st.sampled_from(["", "\n", "\r\n", " ", "\t", "\x00", ")", "(", "/", ".", "é", "\u2028"]),
)
values = st.one_of(
    near_names,
    st.text(max_size=60),
    st.sampled_from(sorted(RESERVED)),
    st.integers(),
    st.none(),
    st.lists(st.text(max_size=3), max_size=2),
    st.binary(max_size=5),
)


@given(values)
def test_an_accepted_name_is_one_pddl_token_of_allowed_characters(value: object) -> None:
    try:
        name = check_name(value, "name")
    except NameError_ as e:
        assert str(e).startswith("name: ") and "\n" not in str(e) and len(str(e)) < 300
        assert not is_valid_name(value)
        return
    assert name is value and isinstance(name, str) and is_valid_name(name)
    assert 1 <= len(name) <= 48 and set(name) <= ALLOWED and name[0].isalpha()
    assert name.lower() not in RESERVED
    assert re.findall(r"\(|\)|[^\s()]+", f"(:action {name})") == ["(", ":action", name, ")"]


@given(
    st.from_regex(r"\A[A-Za-z][A-Za-z0-9_-]{0,47}\Z"),
    st.sampled_from(["\n", "\r\n", " ", "\t", "\x00", ")", "(", "/", ".", "é", "\u2028", "\x0b"]),
)
def test_a_valid_name_with_anything_appended_is_refused(base: str, tail: str) -> None:
    if base.lower() in RESERVED:
        base += "1"
    assert is_valid_name(base) and not is_valid_name(base + tail) and not is_valid_name(tail + base)


@given(values)
def test_type_names_follow_the_same_rule_except_object(value: object) -> None:
    try:
        out = check_type_name(value, "type")
    except NameError_:
        assert value != "object" and not is_valid_name(value)
        return
    assert out == "object" or is_valid_name(out)


@pytest.mark.parametrize("tail,shown", [("\n", "'\\n'"), ("\r\n", "'\\r'"), (" ", "' '"), ("\t", "'\\t'")])
def test_a_trailing_newline_or_space_is_refused(tail: str, shown: str) -> None:
    K.raises_saying(
        NameError_, lambda: check_name("house" + tail, "domain name"), "domain name", shown, "use only letters"
    )


def test_house_newline_cannot_sit_beside_house(tmp_path: Path) -> None:
    """The PDDL export of a domain has each action once; a renamed twin with '\\n' is refused."""
    with K.fill(Library(tmp_path / "lib.db")) as lib:
        before = K.snapshot(lib)
        K.raises_saying(ValueError, lambda: lib.create_domain("house\n"), "domain name", "'\\n'")
        lib.copy_action("house", "move-base")
        K.raises_saying(
            ValueError,
            lambda: lib.edit_action("house", "move-base-copy", lambda a: E.rename_action(a, "move-base\n", [])),
            "action name",
            "'\\n'",
            "use only letters",
        )
        assert lib.domains() == ["house"]
        assert len(re.findall(r"\(:action move-base\s", lib.export_pddl("house"))) == 1
        assert K.snapshot(lib) != before  # the copy was stored; the refused rename left it as it was
        assert [a.name for a in lib.actions("house")] == ["move-base", "move-base-copy"]
