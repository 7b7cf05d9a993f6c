"""Process trees, memory and listening ports from /proc (Linux), for fault tests and the soak benchmark.

Why not the process group: ``roslaunch`` starts every node with ``setsid``, so a node is in its
own session and ``killpg`` of the roslaunch group leaves it running. A crash has to be injected
into the node itself, and a leak check has to follow the parent links. No psutil: this is all
the benchmarks and tests need, read straight from /proc.
"""

from __future__ import annotations

import os
import signal
from pathlib import Path


def _stat(pid: int) -> tuple[str, int]:
    """(command name, parent pid) of ``pid``."""
    raw = Path(f"/proc/{pid}/stat").read_text()
    name = raw[raw.index("(") + 1 : raw.rindex(")")]
    ppid = int(raw[raw.rindex(")") + 2 :].split()[1])
    return name, ppid


def all_pids() -> list[int]:
    return [int(p) for p in os.listdir("/proc") if p.isdigit()]


def children_map() -> dict[int, list[int]]:
    out: dict[int, list[int]] = {}
    for pid in all_pids():
        try:
            _, ppid = _stat(pid)
        except (OSError, ValueError):
            continue
        out.setdefault(ppid, []).append(pid)
    return out


def descendants(pid: int) -> list[int]:
    """Every living descendant of ``pid`` (not ``pid`` itself), parents before children."""
    kids, out, todo = children_map(), [], [pid]
    while todo:
        for c in kids.get(todo.pop(0), []):
            out.append(c)
            todo.append(c)
    return out


def cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace").strip()
    except OSError:
        return ""


def is_zombie(pid: int) -> bool:
    try:
        raw = Path(f"/proc/{pid}/stat").read_text()
        return raw[raw.rindex(")") + 2] == "Z"
    except OSError:
        return True


def rss_kb(pid: int) -> int:
    """Resident set size of ``pid`` in KiB (0 when it is gone)."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def find(pattern: str, under: int | None = None) -> list[int]:
    """Pids whose command line contains ``pattern`` (descendants of ``under`` only, when given)."""
    pids = descendants(under) if under is not None else all_pids()
    return [p for p in pids if pattern in cmdline(p) and not is_zombie(p)]


def kill_tree(pid: int, sig: int = signal.SIGKILL) -> list[int]:
    """Send ``sig`` to ``pid`` and all its descendants (children first, so none is re-parented alive)."""
    victims = descendants(pid)[::-1] + [pid]
    for p in victims:
        try:
            os.kill(p, sig)
        except ProcessLookupError:
            pass
    return victims


def _socket_inodes(pid: int) -> set[str]:
    out: set[str] = set()
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if target.startswith("socket:["):
                out.add(target[8:-1])
    except OSError:
        pass
    return out


def listening_ports(pids: list[int] | None = None) -> set[int]:
    """TCP ports in LISTEN state (IPv4 and IPv6); only those owned by ``pids`` when given."""
    inodes: set[str] | None = None
    if pids is not None:
        inodes = set()
        for p in pids:
            inodes |= _socket_inodes(p)
    ports: set[int] = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            f = line.split()
            if len(f) > 9 and f[3] == "0A" and (inodes is None or f[9] in inodes):
                ports.add(int(f[1].rsplit(":", 1)[1], 16))
    return ports
