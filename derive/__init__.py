"""Talon's symbolic pipeline, stage by stage:

input/      robot files -> typed Robot
mechanics/  Robot -> chain of joints -> kinematics and dynamics (sympy) -> the model's specs
control/    the control laws (sympy), their registry and specs
codegen/    specs -> Programs (one CSE) -> C, Python and CasADi through the backends
pipeline.py the stages in order for one robot; cli.py the `derive` command
"""
from .. import __version__  # noqa: F401  (the one version, in talon_robotics/__init__.py)


def command() -> None:
    """The `derive` command (console script and ``python -m talon_robotics.derive``).
    Importing sympy and derive runs Python's cyclic garbage collector about 180 times (0.06 s,
    a tenth of the imports) over objects that live as long as the process: the imports run
    with it paused, and gc.freeze() keeps what they made out of its later passes.  Then
    cli.command()."""
    import gc
    gc.disable()
    from .cli import command as derive
    gc.freeze()
    gc.enable()
    derive()
