"""Talon's symbolic pipeline: robot file -> kinematics and dynamics (sympy) -> function specs ->
C, Python and CasADi code in generated/<robot>/."""

__version__ = "0.1.0"
