"""Talon's symbolic pipeline, stage by stage:

input/      robot files -> typed Robot
mechanics/  Robot -> chain of joints -> kinematics and dynamics (sympy) -> the model's specs
control/    the control laws (sympy), their registry and specs
codegen/    specs -> Programs (one CSE) -> C, Python and CasADi through the backends
pipeline.py the stages in order for one robot; cli.py the `derive` command
"""
from .. import __version__  # noqa: F401  (the one version, in talon_robotics/__init__.py)
