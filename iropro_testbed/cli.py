"""``iropro``: command-line entry of iropro-baxter.

    iropro run SCENARIO.yaml [...] [--repeat N] [--seed S] [--json] [--realtime]
    iropro check SCENARIO.yaml [...]        validate scenario files only
    iropro replay ACTION [--library L] [--domain D] [--ns /replay] [--rate R] [--print]
                                            play an action's demonstration bag back under a namespace

Exit status of ``run``: 0 iff every expectation of every run held. A scenario that cannot be
loaded, or a bad option, is one line on stderr naming the file, the field and the fix, and exit
status 2 (never a traceback).
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import sys
from pathlib import Path
from types import FrameType


def disturbed_cell(r: dict, limit: int = 200) -> str:
    """What a run disturbed (``c2 moved 17 mm during step 2 (stack-claw c2 posM c1)``; ...), ``-`` if
    nothing (see iropro_testbed/scenario/disturbed.py)."""
    text = "; ".join(d["text"] for d in r.get("disturbed", []))
    return (text if len(text) <= limit else text[: limit - 3] + "...").replace("|", "/") or "-"


def _table(results: list[dict]) -> str:
    rows = [
        "| scenario | seed | result | plan length | planning (s) | exec sim (s) | exec wall (s) | disturbed | "
        "failed checks |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        failed = [f"{c['what']}: {c['detail']}" for c in r.get("checks", []) if not c["ok"]]
        if r.get("error"):
            failed.insert(0, r["error"])
        rows.append(
            "| {} | {} | {} | {} | {} | {:.1f} | {:.1f} | {} | {} |".format(
                r["scenario"],
                r["seed"],
                "PASS" if r["ok"] else "FAIL",
                ",".join(str(n) for n in r.get("plan_lengths", [])) or "-",
                ",".join(f"{t:.2f}" for t in r.get("planning_s", [])) or "-",
                r.get("execution_sim_s", 0.0),
                r.get("execution_wall_s", 0.0),
                disturbed_cell(r),
                "; ".join(failed)[:300].replace("|", "/") or "-",
            )
        )
    details = [
        f"- {r['scenario']} seed {r['seed']}: "
        + "\n  ".join(
            ([r["error"]] if r.get("error") else [])
            + [f"{c['what']}: {c['detail']}" for c in r.get("checks", []) if not c["ok"]]
        )
        + f"\n  logs: {r.get('workdir', '?')}"
        for r in results
        if not r["ok"]
    ]
    if details:  # the table cell is cut short; here is every failed check in full
        rows += ["", "Failed checks in full:"] + details
    return "\n".join(rows)


def _terminated(signum: int, frame: FrameType | None) -> None:
    """SIGTERM (a CI cancel, ``kill``) unwinds like Ctrl-C, so each run's roscore, simulator and
    nodes are stopped by the runner's ``finally`` instead of being left behind."""
    raise KeyboardInterrupt(f"signal {signum}")


#: Most runs one ``iropro run`` starts per scenario.
MAX_REPEAT = 1000


def _refuse(message: str) -> int:
    """Print one line (a newline in a user's value must not start a second one); exit status 2."""
    print("iropro: " + message.replace("\n", "\\n").replace("\r", "\\r"), file=sys.stderr)
    return 2


def default_library() -> Path:
    """The GUI's and ``iropro.launch``'s library: ``$ROS_HOME/iropro/library.db``, else ``~/.ros/...``."""
    return Path(os.environ.get("ROS_HOME") or Path.home() / ".ros") / "iropro" / "library.db"


def replay_command(bag: Path, ns: str) -> str:
    """The equivalent ``rosbag play`` command (each recorded topic remapped under ``ns``)."""
    from iropro_baxter.robot.demo_bag import bag_info

    prefix = "/" + ns.strip("/")
    return " ".join(["rosbag play", str(bag)] + [f"{t}:={prefix}{t}" for t in sorted(bag_info(bag))])


def _replay(args: argparse.Namespace) -> int:
    """``iropro replay``: find the action's recording in the library, then play it (or print it)."""
    from iropro_baxter.core.errors import IroproError
    from iropro_baxter.core.library import Library

    path = args.library or default_library()
    if not path.is_file():
        return _refuse(f"--library: no library at {path}; give the file the GUI or iropro run used")
    try:
        with Library(path) as lib:
            domains = [args.domain] if args.domain else lib.domains()
            found = [d for d in domains if args.action.lower() in (a.name.lower() for a in lib.actions(d))]
            if not found:
                return _refuse(f"no action {args.action!r} in {path} (domains {domains}); see `iropro replay --help`")
            if len(found) > 1:
                return _refuse(f"{args.action!r} is in the domains {found}; choose one with --domain")
            bags = lib.recordings(found[0], args.action)
    except IroproError as e:
        return _refuse(str(e))
    if not bags:
        return _refuse(
            f"{found[0]}/{args.action} has no recording (taught before recordings existed, or a copy); "
            "demonstrate it again to record one"
        )
    if not -len(bags) <= args.recording < len(bags):
        return _refuse(f"--recording {args.recording}: {found[0]}/{args.action} has {len(bags)} (0 to {len(bags) - 1})")
    bag = bags[args.recording]
    if not bag.is_file():
        return _refuse(f"the recording {bag} is missing; was the library moved without its .bags folder?")
    if args.print:
        print(bag)
        print(replay_command(bag, args.ns))
        return 0
    if not args.ns.strip("/"):
        print("iropro: --ns /: publishing on the robot's own topic names", file=sys.stderr)
    import rospy

    from iropro_baxter.robot.demo_bag import replay

    rospy.init_node("iropro_replay", anonymous=True)
    try:
        sent = replay(bag, ns=args.ns, rate=args.rate)
    except IroproError as e:
        return _refuse(str(e))
    prefix = "/" + args.ns.strip("/") if args.ns.strip("/") else ""
    print(f"replayed {bag}:")
    for topic, n in sorted(sent.items()):
        print(f"  {prefix}{topic}: {n} messages")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="iropro", description="iropro-baxter command line")
    sub = ap.add_subparsers(dest="cmd", required=True)
    run = sub.add_parser("run", help="run scenarios end to end in the simulator")
    run.add_argument("scenarios", nargs="+", type=Path)
    run.add_argument("--repeat", type=int, default=1, help="runs per scenario (seeds S, S+1, ...)")
    run.add_argument("--seed", type=int, default=None, help="first seed (default: the scenario's)")
    run.add_argument("--json", action="store_true", help="print results as JSON instead of a table")
    run.add_argument("--realtime", action="store_true", help="wall-clock simulation (watch it in the GUI)")
    chk = sub.add_parser("check", help="validate scenario files")
    chk.add_argument("scenarios", nargs="+", type=Path)
    rp = sub.add_parser("replay", help="play the rosbag of an action's demonstration back under a namespace")
    rp.add_argument("action", help="the taught action's name")
    rp.add_argument("--library", type=Path, default=None, help="library file (default $ROS_HOME/iropro/library.db)")
    rp.add_argument("--domain", default=None, help="the action's domain (needed when two domains have the name)")
    rp.add_argument("--ns", default="/replay", help="namespace of the replayed topics (default /replay)")
    rp.add_argument("--rate", type=float, default=1.0, help="speed factor (2: twice as fast)")
    rp.add_argument("--recording", type=int, default=-1, help="which recording, 0 = the first (default: the last)")
    rp.add_argument("--print", action="store_true", help="only print the bag's path and a rosbag play command")
    args = ap.parse_args(argv)
    if args.cmd == "replay":
        if not args.rate > 0:
            return _refuse(f"--rate must be more than 0, got {args.rate}")
        return _replay(args)

    from iropro_testbed.scenario.format import MAX_SEED, ScenarioError, load_scenario

    loaded = []
    for p in args.scenarios:
        try:
            loaded.append((p, load_scenario(p)))
        except ScenarioError as e:
            return _refuse(str(e))
        except Exception as e:  # noqa: BLE001 - a bug in the checks must still not be a traceback
            from iropro_baxter.core.errors import internal_error_text

            return _refuse(f"{p}: {internal_error_text(e)}; please report it with the file")
    if args.cmd == "check":
        for p, s in loaded:
            print(f"{p}: ok ({len(s.operations)} operations, {s.demonstrations} demonstrations)")
        return 0
    if args.repeat < 1:
        return _refuse("--repeat must be at least 1")
    if args.repeat > MAX_REPEAT:
        return _refuse(f"--repeat must be at most {MAX_REPEAT}, got {args.repeat}")
    if args.seed is not None and args.seed < 0:
        return _refuse(f"--seed must be 0 or more, got {args.seed}")
    last = max((s.seed if args.seed is None else args.seed) for _, s in loaded) + args.repeat - 1
    if last > MAX_SEED:
        return _refuse(f"--seed/--repeat: the last run's seed would be {last}; seeds go up to {MAX_SEED}")
    import tempfile

    from iropro_testbed.scenario.runner import machine_env, run_scenario
    from iropro_testbed.scenario.stack import RunStack

    signal.signal(signal.SIGTERM, _terminated)
    results = []
    # one master, simulator and perception node for every run of this invocation (reset per run)
    with RunStack(Path(tempfile.mkdtemp(prefix="iropro_stack_")), args.realtime, machine_env) as stack:
        for p, s in loaded:
            for k in range(args.repeat):
                seed = (s.seed if args.seed is None else args.seed) + k
                print(f"iropro: running {s.name} (seed {seed}) ...", file=sys.stderr, flush=True)
                r = run_scenario(p, seed=seed, realtime=args.realtime, stack=stack)
                print(
                    f"iropro: {s.name} seed {seed}: {'PASS' if r['ok'] else 'FAIL'} in {r['wall_s']:.0f} s"
                    f" (logs: {r['workdir']})",
                    file=sys.stderr,
                    flush=True,
                )
                results.append(r)
    print(json.dumps(results, indent=1) if args.json else _table(results))
    return 0 if all(r["ok"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
