"""Whether a BFASMC-NN parameter set's RBF layer can be evaluated in a precision.

The generated layer (derive/control/bfasmc_nn.py, ``diagonal_gaussians``) builds the 20
Gaussians of a step from two geometric runs, each started by one exponential.  Inside the
grid the upper run starts at the top centre, up to the whole half-span away from the input,
so its start is as small as exp(-(common + kappa half^2)) while the run's largest node is
exp(-common) (common = |x - m 1|^2 / (2 b^2), kappa = d / (2 b^2), d the number of inputs).
When the start underflows (below the precision's smallest normal number, e^-87.3 in float,
e^-708 in double), every node of the run after it is lost as well.  The layer is therefore
exact to its rounding bound only while

    R = kappa (half + h)^2 <= LIMIT[precision]      (half = (centre_max - centre_min)/2,
                                                      h = the spacing of the centres)

LIMIT leaves 20 of the exponent range: a node lost under it is below e^-20 = 2e-9 of a unit
Gaussian, so the estimate W^T Phi moves by less than 20 w_max 2e-9 (4e-7 N m at the
defaults), under the float rounding of the estimate itself (docs/controllers.md, "BFASMC-NN's
RBF layer").  The paper's layout (b = 2, centres on [-1, 1], d = 4) has R = 0.61; a width of
the centres' spacing (b = 0.1) has R = 244, which float cannot evaluate (tests/test_rbf_layout.py
shows the estimate collapse)."""
from __future__ import annotations

import numpy as np

#: Largest R per precision of the controller's generated code (see the docstring).
LIMIT = {"float": 87.3 - 20.0, "double": 708.4 - 20.0}
#: The parameters the check reads (an error names the one that was set last).
FIELDS = ("rbf_width", "centre_min", "centre_max", "x_scale")


def has_layer(params: dict) -> bool:
    return all(name in params for name in FIELDS)


def _layout(params: dict) -> tuple[float, float, float]:
    """centre_min, centre_max and rbf_width (scalars) of a parameter set."""
    return tuple(float(np.asarray(params[name]).reshape(-1)[0]) for name in ("centre_min", "centre_max", "rbf_width"))


def dynamic_range(params: dict, nodes: int) -> float:
    """R = kappa (half + h)^2 of a parameter set with `nodes` centres."""
    low, high, b = _layout(params)
    inputs = np.asarray(params["x_scale"]).size
    kappa = inputs / (2.0 * b * b)
    span = high - low
    return kappa * (span / 2.0 + span / (nodes - 1)) ** 2


def problem(params: dict, nodes: int, precision: str) -> str | None:
    """None when the layer is exact in `precision`, else why not (one line, for an error)."""
    low, high, b = _layout(params)
    if not b > 0:
        return f"rbf_width must be > 0, got {b:g}"
    if not high > low:
        return f"centre_max ({high:g}) must exceed centre_min ({low:g})"
    if np.any(np.asarray(params["x_scale"]) <= 0):
        return "x_scale must be > 0 for every input"
    r = dynamic_range(params, nodes)
    if r > LIMIT[precision]:
        return (f"the RBF Gaussians (width {b:g}) are too narrow for their centres' span "
                f"[{low:g}, {high:g}] in {precision}: kappa (half + h)^2 = {r:.3g} > {LIMIT[precision]:.3g}, "
                "and the layer's recurrence would lose nodes (docs/controllers.md, \"BFASMC-NN's RBF "
                "layer\"); widen rbf_width or narrow the centres' span")
    return None
