"""Closed-loop simulation of the generated models and controllers (the `simulate` command).

Consumes generated/<robot>/ (Python, C and CasADi); never imports sympy or derive.
See docs/runtime.md for the modelling choices and runtime/cli.py for the command.
"""
from .. import __version__  # noqa: F401  (the one version, in talon_robotics/__init__.py)
