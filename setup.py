"""pip / catkin build of iropro-baxter.

One source of truth for name and version: package.xml. Installed Python packages:
``iropro_baxter`` (core + ROS adapters), ``baxter_sim`` (the emulator), ``iropro_gui`` (in
``gui/iropro_gui``, so no top-level ``gui`` package is installed) and, for a pip install, the
generated message packages of ``msgs/`` (``baxter_core_msgs`` ...), built by tools/build_msgs.py.
"""

import os
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

from setuptools import find_packages, setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
IN_CATKIN = "CATKIN_BINARY_DIR" in os.environ or any("catkin" in a for a in sys.argv)


class BuildWithMessages(build_py):
    """Generate msgs/* with genpy (Debian's /usr/bin/python3 has it) into the build tree."""

    def run(self) -> None:
        super().run()
        out = Path(self.build_lib)
        gen = HERE / "tools" / "build_msgs.py"
        cmd = [sys.executable, str(gen), "--out", str(out / "_ros_msgs")]
        try:
            import genpy  # noqa: F401
        except ImportError:
            cmd[0] = "/usr/bin/python3"
        # pip's isolated build environment points PYTHONPATH at its overlay, which hides Debian's genpy
        env = {k: v for k, v in os.environ.items() if not k.startswith("PYTHON")}
        subprocess.run(cmd, check=True, env=env if cmd[0] == "/usr/bin/python3" else None)
        for pkg in (out / "_ros_msgs").iterdir():
            if pkg.is_dir():
                dest = out / pkg.name
                if dest.exists():
                    continue
                pkg.rename(dest)


pkg_xml = ET.parse(HERE / "package.xml").getroot()
packages = find_packages(
    include=["iropro_baxter", "iropro_baxter.*", "iropro_testbed", "iropro_testbed.*", "baxter_sim", "baxter_sim.*"]
)
packages += find_packages(where="gui", include=["iropro_gui", "iropro_gui.*"])
package_dir = {"iropro_gui": "gui/iropro_gui"}
# Editable installs (`pip install -e .`, what `make setup` does) import the message packages from where
# tools/build_msgs.py generated them; a regular build generates them itself (BuildWithMessages).
GENERATED = HERE / "build" / "ros_py"
EDITABLE = "editable_wheel" in sys.argv or any("editable" in a for a in sys.argv)
if EDITABLE and GENERATED.is_dir():
    for msg_pkg in find_packages(where=str(GENERATED)):
        packages.append(msg_pkg)
        package_dir[msg_pkg] = str((GENERATED / msg_pkg.replace(".", "/")).relative_to(HERE))
kwargs = dict(
    name=pkg_xml.findtext("name"),
    version=pkg_xml.findtext("version"),
    description=" ".join(pkg_xml.findtext("description").split()),
    license=pkg_xml.findtext("license"),
    packages=packages,
    package_dir=package_dir,
    package_data={"baxter_sim": ["scenes/*.yaml"]},
    python_requires=">=3.8",
)
DEV_ONLY = ("pytest", "playwright", "hypothesis", "ruff", "mypy")
if not IN_CATKIN:
    kwargs.update(
        cmdclass={} if EDITABLE else {"build_py": BuildWithMessages},
        install_requires=[
            r.split("#")[0].strip()
            for r in (HERE / "requirements.txt").read_text().splitlines()
            if r.split("#")[0].strip() and not r.startswith(DEV_ONLY)
        ],
        entry_points={"console_scripts": ["baxter-sim=baxter_sim.node:main", "iropro=iropro_testbed.cli:main"]},
    )
setup(**kwargs)
