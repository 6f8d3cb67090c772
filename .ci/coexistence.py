"""Talon next to PyPI's `talon`, `derive` and `runtime` in one environment (issue 15): run by
wheel_roundtrip.sh once the four are installed.  Checks that

* no two of the distributions install the same file, and no console script of theirs is
  named like one of ours (`derive`, `simulate`);
* in both import orders, each top-level name is the module of its own distribution and
  still works: talon extracts a reply from a quoted mail, derive builds its OpenTelemetry
  resources, runtime's Local stores a value, talon_robotics loads the embedded robot.
"""
import subprocess
import sys
from importlib import metadata

OURS = "talon-robotics"
THEIRS = ("talon", "derive", "runtime")

USE_OURS = """
import talon_robotics, talon_robotics.derive, talon_robotics.runtime
from talon_robotics.derive.input.robot import DEFAULT_ROBOT, load_robot
from talon_robotics.runtime import models
assert load_robot(DEFAULT_ROBOT).name == "paper_arm"
assert models.robot_data(models.embedded("paper_arm").robot_file).dof == 2
"""
USE_THEIRS = """
import talon, derive, runtime
from talon import quotations
mail = "Thanks, see you then.\\n\\nOn Mon, Jan 5, 2026 at 9:00 AM, Ann <ann@example.com> wrote:\\n> Lunch at noon?"
assert quotations.extract_from_plain(mail) == "Thanks, see you then.", quotations.extract_from_plain(mail)
assert derive.get_global_resources() is not None
local = runtime.Local()
local.value = 42
assert local.value == 42
"""
WHERE = """
import sys
from pathlib import Path
from importlib import metadata
expected = {"talon_robotics": "talon-robotics", "talon": "talon", "derive": "derive", "runtime": "runtime"}
for name, dist in expected.items():
    where = Path(sys.modules[name].__file__).resolve()
    files = {Path(f.locate()).resolve() for f in metadata.distribution(dist).files}
    assert where in files, f"{name} is {where}, not a file of the distribution {dist}"
print("ok")
"""


def installed_files(dist: str) -> set[str]:
    return {str(f) for f in metadata.distribution(dist).files if not str(f).startswith("../")}


def check_no_shared_files() -> None:
    ours = {f for f in installed_files(OURS) if ".dist-info/" not in f}
    for dist in THEIRS:
        shared = ours & installed_files(dist)
        assert not shared, f"{OURS} and {dist} both install {sorted(shared)[:5]}"


def check_console_scripts() -> None:
    scripts = {}
    for dist in metadata.distributions():
        for entry in dist.entry_points.select(group="console_scripts"):
            scripts.setdefault(entry.name, []).append(dist.metadata["Name"])
    for name in ("derive", "simulate"):
        assert scripts.get(name) == [OURS], f"console script {name!r} comes from {scripts.get(name)}"
    theirs = sorted(name for name, dists in scripts.items() if set(dists) & set(THEIRS))
    print(f"console scripts of {', '.join(THEIRS)}: {theirs or 'none'}")


def check_import_order(first: str, second: str) -> None:
    subprocess.run([sys.executable, "-c", first + second + WHERE], check=True)


if __name__ == "__main__":
    for dist in (OURS, *THEIRS):
        print(f"{dist} {metadata.version(dist)}")
    check_no_shared_files()
    check_console_scripts()
    check_import_order(USE_OURS, USE_THEIRS)
    check_import_order(USE_THEIRS, USE_OURS)
    print("talon-robotics, talon, derive and runtime import and work side by side, in either order")
