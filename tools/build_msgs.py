#!/usr/bin/env python3
"""Generate the Python code of the repository's ROS message packages (``msgs/*``) with genpy.

Why not catkin: Debian 12 users and CI run from a plain checkout, so ``make`` calls this script,
which does what catkin's genpy step does (``.msg``/``.srv`` → ``<pkg>/msg/_X.py``) and nothing
else. Output goes to ``build/ros_py/`` (the editable install of ``make setup`` maps the message
packages there: see setup.py). A stamp file holding the hash of every input makes a second run a no-op.

Usage: ``/usr/bin/python3 tools/build_msgs.py [--out build/ros_py] [--force]``
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MSGS = ROOT / "msgs"
# Where installed ROS message packages keep their .msg files (Noetic first, then Debian).
SYSTEM_SHARES = [Path("/opt/ros/noetic/share"), Path("/usr/share")]


def _packages() -> list[Path]:
    return sorted(p for p in MSGS.iterdir() if (p / "package.xml").is_file())


GENACTION = Path("/usr/lib/actionlib_msgs/genaction.py")


def _expand_actions(pkgs: list[Path], tmp: Path) -> dict[str, Path]:
    """Run actionlib's genaction on every ``.action`` (7 .msg files each) into ``tmp/<pkg>``."""
    import subprocess

    out: dict[str, Path] = {}
    for pkg in pkgs:
        actions = sorted((pkg / "action").glob("*.action")) if (pkg / "action").is_dir() else []
        if not actions:
            continue
        dest = tmp / pkg.name
        dest.mkdir(parents=True, exist_ok=True)
        for a in actions:
            subprocess.run(
                ["/usr/bin/python3", str(GENACTION), str(a), "-o", str(dest)], check=True, stdout=subprocess.DEVNULL
            )
        out[pkg.name] = dest
    return out


def _search_path(own: list[Path], action_dirs: dict[str, Path]) -> dict[str, list[str]]:
    """genmsg search path: our packages plus every installed package that has msg files."""
    sp: dict[str, list[str]] = {}
    for share in SYSTEM_SHARES:
        if not share.is_dir():
            continue
        for d in share.iterdir():
            if (d / "msg").is_dir() and d.name not in sp:
                sp[d.name] = [str(d / "msg")]
    for pkg in own:
        sp[pkg.name] = [str(pkg / "msg")] + ([str(pkg / "srv")] if (pkg / "srv").is_dir() else [])
        if pkg.name in action_dirs:
            sp[pkg.name].append(str(action_dirs[pkg.name]))
    return sp


def _input_hash(pkgs: list[Path]) -> str:
    h = hashlib.sha256()
    for pkg in pkgs:
        for f in sorted(pkg.rglob("*")):
            if f.suffix in (".msg", ".srv", ".action") or f.name == "package.xml":
                h.update(str(f.relative_to(MSGS)).encode())
                h.update(f.read_bytes())
    h.update(Path(__file__).read_bytes())
    return h.hexdigest()


def build(out: Path, force: bool = False) -> bool:
    """Generate all packages into ``out``. Returns True if anything was (re)generated."""
    import genpy.generator
    import genpy.genpy_main

    pkgs = _packages()
    stamp = out / ".stamp"
    digest = _input_hash(pkgs)
    if not force and stamp.is_file() and stamp.read_text() == digest:
        return False
    if out.exists():
        shutil.rmtree(out)
    action_dirs = _expand_actions(pkgs, out / "_actions")
    search = _search_path(pkgs, action_dirs)
    for pkg in pkgs:
        for kind, gen, ext in (
            ("msg", genpy.generator.MsgGenerator(), ".msg"),
            ("srv", genpy.generator.SrvGenerator(), ".srv"),
        ):
            files = sorted(str(f) for f in (pkg / kind).glob(f"*{ext}")) if (pkg / kind).is_dir() else []
            if kind == "msg" and pkg.name in action_dirs:
                files += sorted(str(f) for f in action_dirs[pkg.name].glob("*.msg"))
            if not files:
                continue
            dest = out / pkg.name / kind
            dest.mkdir(parents=True, exist_ok=True)
            rc = gen.generate_messages(pkg.name, files, str(dest), search)
            if rc:
                raise SystemExit(f"genpy failed for {pkg.name}/{kind} (code {rc})")
            genpy.genpy_main.write_modules(str(dest))
        if (out / pkg.name).is_dir():
            (out / pkg.name / "__init__.py").write_text("")
    out.mkdir(parents=True, exist_ok=True)
    stamp.write_text(digest)
    return True


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "build" / "ros_py")
    ap.add_argument("--force", action="store_true")
    args = ap.parse_args(argv)
    try:
        changed = build(args.out, args.force)
    except ImportError as e:
        print(
            f"build_msgs: {e}. Install Debian's python3-genpy (make setup) and run with /usr/bin/python3.",
            file=sys.stderr,
        )
        return 1
    print(f"build_msgs: {'generated' if changed else 'up to date'}: {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
