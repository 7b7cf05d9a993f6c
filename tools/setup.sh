#!/usr/bin/env bash
# Idempotent set-up for a Debian 12 machine: apt packages, .venv, pip requirements, messages.
# A second run only checks (each step has a cheap "already done" test) and prints "ok".
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
VENV="$ROOT/.venv"
STAMPS="$ROOT/.stamps"
mkdir -p "$STAMPS"
say() { echo "setup: $*"; }

# 1. apt packages (one list: ci/apt-packages.txt)
mapfile -t PKGS < <(grep -v '^\s*#' ci/apt-packages.txt | awk 'NF{print $1}')
MISSING=()
for p in "${PKGS[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || MISSING+=("$p")
done
if [ ${#MISSING[@]} -gt 0 ]; then
  say "installing ${#MISSING[@]} apt packages: ${MISSING[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${MISSING[@]}"
fi

# 2. venv on Debian's /usr/bin/python3 (the only interpreter Debian's rospy serves)
if [ -f /opt/ros/noetic/setup.bash ]; then set +u; . /opt/ros/noetic/setup.bash; set -u; fi
if [ ! -x "$VENV/bin/python" ]; then
  say "creating .venv (system site packages: Debian rospy/genpy stay visible)"
  /usr/bin/python3 -m venv --system-site-packages "$VENV"
fi

# 3. pinned pip requirements, re-run only when requirements.txt changes
REQ_HASH="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [ "$(cat "$STAMPS/pip" 2>/dev/null)" != "$REQ_HASH" ]; then
  say "pip install -r requirements.txt"
  "$VENV/bin/python" -m pip install -q --disable-pip-version-check -r requirements.txt
  echo "$REQ_HASH" > "$STAMPS/pip"
fi

# 4. message packages (genpy; no-op when inputs are unchanged)
/usr/bin/python3 tools/build_msgs.py --out "$ROOT/build/ros_py" | sed 's/^/setup: /'

# 5. the checkout as an editable install (console scripts `iropro`, `baxter-sim`; generated messages included),
#    redone only when what it depends on changes
rm -f "$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/iropro_baxter_dev.pth"
EDIT_HASH="$(cat setup.py pyproject.toml package.xml requirements.txt | sha256sum | cut -d' ' -f1)-$(ls build/ros_py | tr '\n' ,)"
# and when the install points at another checkout (a venv shared with a git worktree whose
# setup installed it from there): the package must come from this one
points_here() { (cd / && "$VENV/bin/python" -c "import sys, iropro_baxter; sys.exit(not iropro_baxter.__file__.startswith('$ROOT/'))" 2>/dev/null); }
if [ "$(cat "$STAMPS/editable" 2>/dev/null)" != "$EDIT_HASH" ] || [ ! -x "$VENV/bin/iropro" ] || ! points_here; then
  say "pip install -e . (editable: the checkout is what runs)"
  if ! "$VENV/bin/python" -m pip install -q --disable-pip-version-check --no-deps --no-build-isolation -e . \
      > "$STAMPS/editable.log" 2>&1; then
    cat "$STAMPS/editable.log" >&2; echo "setup: pip install -e . failed" >&2; exit 1
  fi
  echo "$EDIT_HASH" > "$STAMPS/editable"
fi
"$VENV/bin/python" -c "import rospy, pybullet, viser, ompl, baxter_core_msgs.msg, iropro_baxter, iropro_gui, iropro_testbed, baxter_sim" \
  || { echo "setup: import check failed" >&2; exit 1; }
say "ok"
