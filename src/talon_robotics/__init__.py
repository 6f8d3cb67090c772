"""Talon: symbolic modelling and code generation for robot arms.

* :mod:`talon_robotics.derive` -- robot file -> sympy -> function specs -> C, Python, CasADi
  (the `derive` command);
* :mod:`talon_robotics.runtime` -- closed-loop studies on the generated code (the `simulate`
  command).
"""

__version__ = "0.1.0"
