"""Packaging (issue 15): one version, the package data, and which copy of Talon the tests use.

From the source tree (editable install) the package folders are the source folders, so the
package-data check holds trivially there; it bites in the wheel round trip
(.ci/wheel_roundtrip.sh), which runs this suite against the installed wheel with
TALON_TEST_INSTALLED set to the virtual environment.
"""
from __future__ import annotations

import importlib
import os
import pkgutil
import subprocess
import sys
from importlib import metadata, resources
from pathlib import Path

import pytest

try:
    import tomllib
except ModuleNotFoundError:      # Python 3.10
    import tomli as tomllib
from support.harness import ROOT

import talon_robotics

PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SETUPTOOLS = PYPROJECT["tool"]["setuptools"]
NOT_DATA = {".py", ".pyc", ".o", ".so"}
INSTALLED = os.environ.get("TALON_TEST_INSTALLED")


def source_folder(package: str) -> Path:
    """The repository folder that pyproject.toml maps `package` onto (longest prefix wins)."""
    mapped = max((p for p in SETUPTOOLS["package-dir"] if package == p or package.startswith(p + ".")),
                 key=len)
    rest = package[len(mapped):].lstrip(".")
    return ROOT / SETUPTOOLS["package-dir"][mapped] / Path(*rest.split(".") if rest else ())


def data_files(package: str) -> list[Path]:
    """Every non-Python file in a package's source folder, sub-packages left to their own entry
    (hidden files and caches such as .ruff_cache/ and __pycache__/ are not package data)."""
    folder = source_folder(package)
    subpackages = [f for f in map(source_folder, SETUPTOOLS["packages"]) if folder in f.parents]
    found = []
    for path in sorted(folder.rglob("*")):
        relative = path.relative_to(folder)
        in_subpackage = any(sub in path.parents for sub in subpackages)
        tool_cache = "__pycache__" in relative.parts or any(part.startswith(".") for part in relative.parts)
        if path.is_file() and path.suffix not in NOT_DATA and not tool_cache and not in_subpackage:
            found.append(relative)
    return found


def test_the_version_has_one_source():
    import talon_robotics.derive
    import talon_robotics.runtime
    assert SETUPTOOLS["dynamic"]["version"] == {"attr": "talon_robotics.__version__"}
    assert talon_robotics.derive.__version__ is talon_robotics.__version__
    assert talon_robotics.runtime.__version__ is talon_robotics.__version__


@pytest.mark.parametrize("command", sorted(PYPROJECT["project"]["scripts"]))
def test_every_console_script_prints_the_version(command):
    """`COMMAND --version` through the console script's entry point, as pyproject.toml names it."""
    module, function = PYPROJECT["project"]["scripts"][command].split(":")
    code = f"import sys; from {module} import {function} as main; sys.argv = [{command!r}, '--version']; sys.exit(main())"
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    words = done.stdout.split()
    assert words[0] == command and words[-1] == talon_robotics.__version__, done.stdout


@pytest.mark.parametrize("package", SETUPTOOLS["packages"])
def test_every_data_file_is_installed(package):
    """Each non-Python file of a package folder is in the installed package: a template,
    robot file or C file that package-data misses fails here in the wheel round trip."""
    installed = Path(str(resources.files(package)))
    missing = [str(f) for f in data_files(package) if not (installed / f).is_file()]
    assert not missing, f"{package}: not installed (add to [tool.setuptools.package-data]): {missing}"


def test_the_package_is_typed():
    assert (Path(str(resources.files("talon_robotics"))) / "py.typed").is_file()


@pytest.mark.skipif(not INSTALLED, reason="only in the wheel round trip (TALON_TEST_INSTALLED)")
def test_the_tests_use_the_installed_package():
    """Every talon_robotics module comes from the round trip's environment, none from the tree."""
    prefix = Path(INSTALLED).resolve()
    assert metadata.version("talon-robotics") == talon_robotics.__version__
    for info in pkgutil.walk_packages(talon_robotics.__path__, "talon_robotics."):
        if not info.name.endswith("__main__"):
            importlib.import_module(info.name)
    modules = {name: Path(m.__file__).resolve() for name, m in sys.modules.items()
               if name.split(".")[0] == "talon_robotics" and getattr(m, "__file__", None)}
    assert len(modules) > 20
    stray = {name: str(path) for name, path in modules.items() if prefix not in path.parents}
    assert not stray, f"imported from outside {prefix}: {stray}"
