"""The QEMU machinery lives in the runtime (it measures the cycle budget of `simulate`):
runtime/embedded/qemu.py.  The tests and benchmarks import it from here as before."""
from talon_robotics.runtime.embedded.qemu import (  # noqa: F401
    COMMON,
    CONTRACTIONS,
    CPU_FLAGS,
    available,
    build,
    executed_between,
    instructions_between,
    run,
    symbol_address,
)
