#!/usr/bin/env bash
# The wheel round trip (issue 15): Talon as a user installs it, away from the source tree.
#
#   1. build the sdist and the wheel (`python -m build`: the wheel is built from the sdist);
#   2. install the wheel with its test extra into a fresh virtual environment outside the tree;
#   3. in an empty folder: `derive` (the embedded default), `simulate case-a --duration 2`,
#      `pip check`, then the test suite against the installed package;
#   4. install PyPI's `talon`, `derive` and `runtime` into the same environment and check that
#      they and Talon import side by side, that no console script clashes, and that our
#      `derive` still writes the same bytes and `simulate` still runs.
#
# A file missing from the wheel's package data (a template, a robot file, the closed-loop C,
# py.typed) fails step 3. To see that, drop one on purpose (nothing in the tree is touched):
#   TALON_ROUNDTRIP_DROP=talon_robotics/derive/templates/python/source.jinja .ci/wheel_roundtrip.sh
#
# Runs alone from any folder (needs Python >= 3.10, gcc and the package index). PYTHON picks
# the interpreter; TALON_ROUNDTRIP_KEEP=1 keeps the work folder.
set -euo pipefail

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
python="${PYTHON:-python3}"
work="$(mktemp -d "${TMPDIR:-/tmp}/talon-roundtrip.XXXXXX")"
case "$work/" in "$repo"/*) echo "wheel_roundtrip: the work folder $work is inside the source tree" >&2; exit 1 ;; esac
if [[ "${TALON_ROUNDTRIP_KEEP:-}" == 1 ]]; then echo "work folder: $work"; else trap 'rm -rf "$work"' EXIT; fi

step() { printf '\n== [%4ds] %s\n' "$SECONDS" "$*"; }
fail() { echo "wheel_roundtrip: $*" >&2; exit 1; }

step "build the sdist and the wheel from $repo"
"$python" -m pip install -q build
"$python" -m build --outdir "$work/dist" "$repo"
wheel="$(ls "$work"/dist/talon_robotics-*.whl)"
ls "$work"/dist/talon_robotics-*.tar.gz >/dev/null
if [[ -n "${TALON_ROUNDTRIP_DROP:-}" ]]; then
    step "experiment: remove $TALON_ROUNDTRIP_DROP from the wheel"
    "$python" "$repo/.ci/drop_from_wheel.py" "$wheel" "$TALON_ROUNDTRIP_DROP"
fi

step "a fresh virtual environment outside the source tree"
venv="$work/venv"
"$python" -m venv "$venv"
export PATH="$venv/bin:$PATH" VIRTUAL_ENV="$venv" PYTHONDONTWRITEBYTECODE=1
unset PYTHONPATH TALON_GENERATED
export TALON_CACHE="$work/cache"            # no compiled loop or derived plant from elsewhere
hash -r
python -m pip install -q "$wheel[test]"
[[ "$(command -v derive)" == "$venv/bin/derive" && "$(command -v simulate)" == "$venv/bin/simulate" ]] \
    || fail "the console scripts are not the environment's"

run="$work/run"
mkdir "$run"
cd "$run"
step "in the empty folder $run: the installed package and its version"
python -c 'import talon_robotics, sys; print(talon_robotics.__version__, talon_robotics.__file__)'
python - "$venv" "$repo" <<'EOF'
import sys
from pathlib import Path
import talon_robotics, talon_robotics.derive, talon_robotics.runtime
venv, repo = map(Path, sys.argv[1:])
for module in (talon_robotics, talon_robotics.derive, talon_robotics.runtime):
    where = Path(module.__file__).resolve()
    if venv.resolve() not in where.parents or repo.resolve() in where.parents:
        sys.exit(f"{module.__name__} comes from {where}, not from {venv}")
EOF
version="$(python -c 'import talon_robotics; print(talon_robotics.__version__)')"
[[ "$(derive --version)" == "derive $version" ]] || fail "derive --version: $(derive --version)"
[[ "$(simulate --version)" == "simulate $version" ]] || fail "simulate --version: $(simulate --version)"

step "derive (the embedded default)"
derive
ls generated/paper_arm/paper_arm_model.py generated/paper_arm_table1/paper_arm_table1_control.c >/dev/null

step "simulate case-a --duration 2"
simulate case-a --duration 2
[[ -s out/case-a/metrics.json && -s out/case-a/report.md ]] || fail "simulate case-a wrote no metrics or report"

step "pip check"
python -m pip check

step "the test suite against the installed package (from $run)"
# TALON_TEST_INSTALLED makes tests/test_packaging.py assert that every talon_robotics module
# comes from this environment; no cache is written into the source tree.
TALON_TEST_INSTALLED="$venv" python -m pytest "$repo/tests" -q -p no:cacheprovider

step "PyPI's talon, derive and runtime in the same environment"
# runtime 0.1.4 imports greenlet, else Python 2's thread/dummy_thread: on Python 3 it imports
# only with greenlet installed, Talon or not.
python -m pip install -q talon derive runtime greenlet
python -m pip check
python "$repo/.ci/coexistence.py"
mkdir "$work/again"
cd "$work/again"
derive -q
diff -r "$run/generated" generated || fail "derive wrote other bytes next to the PyPI packages"
simulate case-a --duration 0.5 >/dev/null
[[ -s out/case-a/metrics.json ]] || fail "simulate next to the PyPI packages wrote no metrics"

step "wheel round trip passed in ${SECONDS} s"
