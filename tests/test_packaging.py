"""Packaging: `pip install .` gives importable packages and messages, no top-level gui/launch;
`catkin_make` builds the repository inside a catkin workspace."""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent


def _clean_env(cwd: Path) -> dict[str, str]:
    """The environment of a user who has not sourced env.sh (no checkout on PYTHONPATH)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "ROS_PACKAGE_PATH", "VIRTUAL_ENV")}
    env["PWD"] = str(cwd)  # catkin_make reads the working directory from PWD
    return env


def test_pip_install_into_fresh_venv(tmp_path: Path) -> None:
    venv = tmp_path / "venv"
    subprocess.run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", str(venv)], check=True)
    pip = subprocess.run(
        [str(venv / "bin/pip"), "install", "-q", "--no-deps", "--disable-pip-version-check", str(ROOT)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env=_clean_env(tmp_path),
    )
    assert pip.returncode == 0, pip.stderr[-3000:]
    code = (
        "import baxter_core_msgs.msg as m, iropro_baxter.core.baxter, iropro_gui, iropro_baxter.robot.limb, "
        "importlib.util as u; print(m.JointCommand._md5sum); "
        "print([n for n in ('gui', 'launch', 'tests') if u.find_spec(n)])"
    )
    out = subprocess.run(
        [str(venv / "bin/python"), "-c", code], capture_output=True, text=True, cwd=tmp_path, env=_clean_env(tmp_path)
    )
    assert out.returncode == 0, out.stderr[-3000:]
    md5, toplevel = out.stdout.split("\n")[:2]
    assert md5.endswith("19bfec8434dd568ab3c633d187c36f2e")
    assert toplevel == "[]"


def test_catkin_make_workspace(tmp_path: Path) -> None:
    if shutil.which("catkin_make") is None:
        pytest.skip("catkin not installed")
    src = tmp_path / "ws" / "src"
    src.mkdir(parents=True)
    (src / "iropro_baxter").symlink_to(ROOT)
    for pkg in (ROOT / "msgs").iterdir():
        if (pkg / "package.xml").exists():
            (src / pkg.name).symlink_to(pkg)
    # Python and C++ messages only: a Python-only user needs no Lisp, EusLisp or JavaScript code,
    # and generating those for every message tripled this test's time
    env = {**_clean_env(tmp_path / "ws"), "ROS_LANG_DISABLE": "genlisp:geneus:gennodejs"}
    out = subprocess.run(
        ["catkin_make", "-DPYTHON_EXECUTABLE=/usr/bin/python3", "-DCATKIN_ENABLE_TESTING=OFF"],
        cwd=tmp_path / "ws",
        capture_output=True,
        text=True,
        timeout=900,
        env=env,
    )
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    md5 = subprocess.run(
        ["bash", "-c", "source devel/setup.bash && rosmsg md5 baxter_core_msgs/JointCommand"],
        cwd=tmp_path / "ws",
        capture_output=True,
        text=True,
        env=_clean_env(tmp_path / "ws"),
    )
    assert md5.stdout.strip() == "19bfec8434dd568ab3c633d187c36f2e"


def test_checkout_is_an_editable_install_with_console_scripts() -> None:
    """`make setup` installs the checkout with `pip install -e .`: the `iropro` command is the
    entry point pip wrote (not a hand-written shell script) and no hand-written .pth file remains."""
    venv = ROOT / ".venv"
    site = next((venv / "lib").glob("python3*/site-packages"))
    assert not (site / "iropro_baxter_dev.pth").exists()
    assert list(site.glob("__editable__*iropro_baxter*")), "the checkout is not pip-installed in editable mode"
    script = (venv / "bin" / "iropro").read_text()
    assert "iropro_testbed.cli" in script and script.startswith("#!")
    out = subprocess.run(
        [str(venv / "bin" / "iropro"), "check", str(ROOT / "scenarios" / "study1_move_base.yaml")],
        capture_output=True,
        text=True,
        cwd="/",
        env=_clean_env(Path("/")),
        timeout=120,
    )
    assert out.returncode == 0, out.stderr[-2000:]
    assert "ok (" in out.stdout
