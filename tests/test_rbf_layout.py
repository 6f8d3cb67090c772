"""BFASMC-NN's RBF layer and the layouts it can evaluate (runtime/rbf_layout.py): the float
build of the generated C, against one exponential per centre in double, is exact to float
rounding up to the float limit of kappa (half + h)^2, and beyond it loses nodes, which is
why `simulate` refuses such a layout (tests/test_studies.py checks the message)."""
import shutil
import subprocess

import numpy as np
import pytest
from support.harness import ROOT
from talon_robotics.runtime import rbf_layout

FOLDER = ROOT / "generated" / "paper_arm"
NODES, INPUTS = 20, 4
X_SCALE = np.array([0.5, 0.5, 1.0, 1.0])      # the paper arm's defaults (docs/controllers.md)

# One step from reset with the first weight column all ones and the second zero: the
# estimate Gamma_hat_0 is then the sum of the 20 basis values.  Reads "b x0 x1 x2 x3" lines
# (x the normalised inputs [e; e'] ./ x_scale), prints Gamma_hat_0.
HARNESS = r"""
#include <stdio.h>
#include "paper_arm_control.h"
int main(void)
{
    double b, x[4];
    while (scanf("%lf %lf %lf %lf %lf", &b, &x[0], &x[1], &x[2], &x[3]) == 5) {
        paper_arm_bfasmc_nn_params p;
        paper_arm_bfasmc_nn_state s;
        paper_arm_real zero[2] = {0, 0}, q[2], dq[2], tau[2];
        int j;
        paper_arm_bfasmc_nn_init(&p);
        p.rbf_width = (paper_arm_real)b;
        paper_arm_bfasmc_nn_reset(&p, zero, zero, &s);
        for (j = 0; j < 20; ++j) {
            s.W[j][0] = 1;
            s.W[j][1] = 0;
        }
        q[0] = (paper_arm_real)(x[0]*p.x_scale[0]);
        q[1] = (paper_arm_real)(x[1]*p.x_scale[1]);
        dq[0] = (paper_arm_real)(x[2]*p.x_scale[2]);
        dq[1] = (paper_arm_real)(x[3]*p.x_scale[3]);
        paper_arm_bfasmc_nn_step(&p, &s, 0, q, dq, zero, zero, zero, tau);
        printf("%.9g\n", (double)s.gamma_hat[0]);
    }
    return 0;
}
"""


@pytest.fixture(scope="module")
def float_layer(tmp_path_factory):
    if shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    folder = tmp_path_factory.mktemp("rbf_layout")
    (folder / "main.c").write_text(HARNESS)
    exe = folder / "layer"
    subprocess.run(["gcc", "-std=c99", "-O2", "-ffp-contract=off", "-DPAPER_ARM_USE_FLOAT", f"-I{FOLDER}",
                    str(folder / "main.c"), str(FOLDER / "paper_arm_control.c"), str(FOLDER / "paper_arm_model.c"),
                    "-lm", "-o", str(exe)], check=True, capture_output=True)

    def evaluate(b: float, x: np.ndarray) -> np.ndarray:
        lines = "".join(f"{b!r} {' '.join(repr(float(v)) for v in row)}\n" for row in x)
        out = subprocess.run([str(exe)], input=lines, check=True, capture_output=True, text=True).stdout
        return np.array([float(v) for v in out.split()])
    return evaluate


def direct(b: float, x: np.ndarray) -> np.ndarray:
    """The sum over the centres of exp(-|x - c_j 1|^2 / (2 b^2)), one exponential each."""
    centres = np.linspace(-1.0, 1.0, NODES)
    return np.exp(-((x[:, :, None] - centres) ** 2).sum(axis=1) / (2 * b * b)).sum(axis=1)


def inputs(rng) -> np.ndarray:
    """On the diagonal across and beyond the grid, and spread about it."""
    m = np.linspace(-1.5, 1.5, 121)
    diagonal = np.outer(m, np.ones(INPUTS))
    spread = rng.normal(0.0, 0.15, (121, INPUTS))
    spread -= spread.mean(axis=1, keepdims=True)
    return np.vstack([diagonal, diagonal + spread])


def params(b: float) -> dict:
    return {"rbf_width": b, "centre_min": -1.0, "centre_max": 1.0, "x_scale": X_SCALE}


def width_at(limit: float) -> float:
    """The width whose kappa (half + h)^2 is `limit` on the paper arm's grid."""
    return float(np.sqrt(INPUTS * (1.0 + 2.0 / (NODES - 1)) ** 2 / (2.0 * limit)))


def test_the_paper_layout_is_far_inside_both_limits():
    assert rbf_layout.dynamic_range(params(2.0), NODES) == pytest.approx(0.5 * (1 + 2 / 19) ** 2)
    assert rbf_layout.problem(params(2.0), NODES, "float") is None


def test_float_layer_is_exact_up_to_the_float_limit(float_layer):
    """At the narrowest width the float limit allows (and one twice as wide) the float C's
    sum of the basis matches the direct form to float rounding: relative 2e-5 of the sum,
    the running-error scale of a 20-node chain (tests/test_bfasmc_rbf.py), or 1e-7 absolute
    where the sum is tiny.  (On these inputs the first loss appears near kappa (half + h)^2 =
    106, where kappa half^2 reaches 87.3; the limit's margin of 20 is for the common factor
    exp(-|x - m 1|^2 / (2 b^2)) of inputs off the diagonal, which scales the start down too.)"""
    x = inputs(np.random.default_rng(5))
    narrowest = width_at(rbf_layout.LIMIT["float"]) * 1.0001
    assert rbf_layout.problem(params(narrowest), NODES, "float") is None
    for b in (narrowest, 2 * narrowest):
        ours, reference = float_layer(b, x), direct(b, x)
        assert reference.max() > 0.5, "the inputs must reach the Gaussians' peaks"
        error = np.abs(ours - reference)
        assert np.all(error <= 2e-5 * reference + 1e-7), f"b = {b:.4g}: worst {error.max():.3g}"


def test_beyond_the_float_limit_the_float_layer_loses_nodes(float_layer):
    """A width equal to the centres' spacing (b = 0.1, kappa (half + h)^2 = 244): the
    recurrence's start underflows in float and the estimate collapses inside the grid, which
    is what `simulate` refuses; double still evaluates it (limit 688)."""
    b = 0.1
    assert rbf_layout.problem(params(b), NODES, "float") is not None
    assert rbf_layout.problem(params(b), NODES, "double") is None
    x = np.outer([-0.25, 0.25], np.ones(INPUTS))
    ours, reference = float_layer(b, x), direct(b, x)
    assert np.all(ours < 1e-3 * reference), (ours, reference)
