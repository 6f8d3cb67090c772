"""Physically consistent link parameters that reproduce the identified base parameters, and
the robot file they make (identified.yaml).

Each link's standard parameters are read off its pseudo-inertia matrix (Wensing, Kim and
Slotine 2017)

    J = [[S, h], [h^T, m]],   S = 0.5 tr(I) I3 - I   (the second moment of the mass about the
                                                      link frame's origin; I the inertia there)

which is positive semidefinite exactly when some mass distribution has these parameters.  Two
SDPs (cvxpy, Clarabel), over the links' J_i >= 0 and the friction coefficients >= 0:

1. the best fit: chi2* = min |R (beta(J, F) - beta_hat)|^2, where beta(J, F) are the base
   parameters' definitions (<name>_base_parameters.json) applied to the links' standard
   parameters with the payload added to the last link, then the friction coefficients, and
   R^T R is the fit's information matrix (the first term is the chi-square of the base
   parameters);
2. the prior decides what the log leaves free: minimise sum_i |T_i (J_i - J_i0) T_i|_F^2 / m_i0^2
   subject to |R (beta(J, F) - beta_hat)|^2 <= chi2* + SLACK, where J_i0 is the robot file's
   link and T_i = diag(1/L_i, 1/L_i, 1/L_i, 1), L_i = sqrt(tr S_i0 / m_i0) its size, so that
   mass, first and second moments all count relative to the link's own scales.

The directions of the standard parameters that no base parameter sees stay at the robot file's
values; the base parameters move by at most sqrt(SLACK) sigma from the best consistent fit (a
simple weighted distance, chosen over the entropic divergence of Lee and Park for its
transparency; two stages instead of one weighted sum because a noise-free log's chi-square
weights are 1e15 times the prior's, beyond any solver's range).  Both are solved with R scaled
to unit norm.
"""
from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np
import yaml

from ... import fields


def cvxpy():
    """cvxpy, imported where an SDP is built: its import takes about 2 s, which `identify
    --version`, `identify plan` and a fit without the `identify` extra do without (without
    it identified.json and the report are still written)."""
    try:
        import cvxpy as cp
    except ImportError:
        raise ConsistencyError("cvxpy is not installed (pip install 'talon-robotics[identify]')") from None
    return cp

#: The chi-square the prior may spend beyond the best consistent fit: 0.01, a tenth of a sigma.
SLACK = 0.01
#: Relative room above the first stage's misfit (0.2 % of its chi-square): where beta_hat is
#: inconsistent the best fit lies on the boundary of the PSD cone, and a ball with no room
#: touches the cone at a point, where the interior-point solver stalls.
MARGIN = 1e-3
#: Clarabel's tolerances, tighter than its defaults (1e-8), tried first.
TOLERANCES = {"tol_gap_abs": 1e-10, "tol_gap_rel": 1e-10, "tol_feas": 1e-10, "tol_ktratio": 1e-8}
KHALIL = ("XX", "XY", "XZ", "YY", "YZ", "ZZ", "MX", "MY", "MZ", "M")


class ConsistencyError(ValueError):
    """identified.yaml cannot be written (a robot file derive reads other than a DH file, no
    solver)."""


def inertia_matrix(value) -> np.ndarray:
    """A robot file's inertia: [Ixx, Iyy, Izz, Ixy, Iyz, Ixz] or a 3x3 list."""
    value = [[fields.number(x, "inertia") for x in row] for row in value] if isinstance(value[0], list) \
        else [fields.number(x, "inertia") for x in value]
    if np.ndim(value) == 2:
        return np.array(value, dtype=float)
    xx, yy, zz, xy, yz, xz = value
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def pseudo_inertia(mass: float, com, inertia_about_com) -> np.ndarray:
    c = np.asarray(com, dtype=float)
    h = mass * c
    inertia = np.asarray(inertia_about_com, dtype=float) + mass * (c @ c * np.eye(3) - np.outer(c, c))
    J = np.zeros((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = h
    J[3, 3] = mass
    return J


def standard_of(J) -> list:
    """Khalil's ten standard parameters as expressions of a pseudo-inertia (numpy or cvxpy)."""
    S = J[:3, :3]
    trace = S[0, 0] + S[1, 1] + S[2, 2]
    inertia = {(0, 0): trace - S[0, 0], (1, 1): trace - S[1, 1], (2, 2): trace - S[2, 2],
               (0, 1): -S[0, 1], (0, 2): -S[0, 2], (1, 2): -S[1, 2]}
    return [inertia[(0, 0)], inertia[(0, 1)], inertia[(0, 2)], inertia[(1, 1)], inertia[(1, 2)], inertia[(2, 2)],
            J[0, 3], J[1, 3], J[2, 3], J[3, 3]]


def prior_links(spec: dict) -> tuple[list, np.ndarray]:
    """The robot file's links as pseudo-inertias, and the payload's (a point mass in the last
    link's frame) as one too."""
    links = [pseudo_inertia(fields.number(j["mass"], "mass"), [fields.number(x, "com") for x in j["com"]],
                            inertia_matrix(j["inertia"])) for j in spec["joints"]]
    payload = spec.get("payload") or {}
    extra = pseudo_inertia(fields.number(payload.get("mass", 0.0), "payload.mass"),
                           [fields.number(x, "payload.com") for x in payload.get("com", [0, 0, 0])], np.zeros((3, 3)))
    return links, extra


def prior_distance(J, prior: np.ndarray):
    """|T (J - J0) T|_F^2 / m0^2 (cvxpy): the deviation from the robot file's link in its own
    scales; a link without mass (or without extent) is measured by |J0|_F instead."""
    cp = cvxpy()
    mass, extent = prior[3, 3], np.trace(prior[:3, :3])
    if mass > 0 and extent > 0:
        length = np.sqrt(extent / mass)
        T = np.diag([1 / length, 1 / length, 1 / length, 1.0])
        return cp.sum_squares(T @ (J - prior) @ T) / mass ** 2
    return cp.sum_squares(J - prior) / max(float(np.sum(prior ** 2)), 1e-300)


def definition_matrix(definitions_json: Path, n: int) -> np.ndarray:
    """(p_inertial, 10 n): each inertial base parameter as a combination of the standard ones,
    columns link by link in Khalil's order."""
    entries = json.loads(Path(definitions_json).read_text())["base_parameters"]
    index = {f"{name}{i + 1}": 10 * i + k for i in range(n) for k, name in enumerate(KHALIL)}
    D = []
    for entry in entries:
        if "definition" in entry:
            row = np.zeros(10 * n)
            for name, coefficient in entry["definition"].items():
                row[index[name]] = coefficient
            D.append(row)
    return np.array(D)


def solve(result: dict, spec: dict, D: np.ndarray) -> dict:
    """The SDP: per link its pseudo-inertia (the payload excluded), and the friction."""
    cp = cvxpy()
    n = len(spec["joints"])
    priors, payload = prior_links(spec)
    beta_hat = np.asarray(result["beta"])
    R = np.linalg.cholesky(result["information"]).T
    norm = np.linalg.norm(R, 2)
    J = [cp.Variable((4, 4), symmetric=True) for _ in range(n)]
    friction = cp.Variable(2 * n, nonneg=True)
    standard = cp.hstack([cp.hstack(standard_of(J[i] + (payload if i == n - 1 else 0))) for i in range(n)])
    misfit = cp.norm(R / norm @ (cp.hstack([D @ standard, friction]) - beta_hat))     # sqrt(chi2) / norm
    physical = [Ji >> 0 for Ji in J]
    best_fit = cp.Problem(cp.Minimize(misfit), physical)
    best = solved(best_fit)
    solution = [np.array(Ji.value) for Ji in J], np.array(friction.value), best_fit.status
    radius = np.sqrt((best * (1 + MARGIN)) ** 2 + SLACK / norm ** 2)
    prior = sum(prior_distance(J[i], priors[i]) for i in range(n))
    nearest = cp.Problem(cp.Minimize(prior), [*physical, misfit <= radius])
    try:
        solved(nearest)
        solution = [np.array(Ji.value) for Ji in J], np.array(friction.value), nearest.status
    except ConsistencyError as error:      # the best fit stands; the prior did not decide the rest
        solution = *solution[:2], f"best fit only (the prior's stage: {error})"
    links, friction_values, status = solution
    standard_values = np.concatenate([standard_of(links[i] + (payload if i == n - 1 else 0)) for i in range(n)])
    return {"links": links, "friction": friction_values, "status": status,
            "beta": np.concatenate([D @ standard_values, friction_values])}


def solved(problem) -> float:
    """Clarabel at the tight tolerances, else at its defaults; "optimal_inaccurate" is accepted
    (and reported in identified.json).  Returns the optimal value."""
    cp, failure = cvxpy(), ""
    for options in (TOLERANCES, {}):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", UserWarning)
            try:
                problem.solve(solver=cp.CLARABEL, **options)
            except cp.error.SolverError as error:
                failure = f"failed ({error})"
                continue
        if problem.status == "optimal":
            return float(problem.value)
        failure = f"ended {problem.status}"
    if problem.status != "optimal_inaccurate":
        raise ConsistencyError(f"the SDP for consistent link parameters {failure}")
    return float(problem.value)


def link_fields(J: np.ndarray) -> dict:
    """mass, com and the inertia about the com (in the link frame, [Ixx, Iyy, Izz, Ixy, Iyz,
    Ixz]) of a pseudo-inertia."""
    J = (J + J.T) / 2
    m = float(J[3, 3])
    c = J[:3, 3] / m if m > 0 else np.zeros(3)
    S = J[:3, :3]
    inertia = np.trace(S) * np.eye(3) - S - m * (c @ c * np.eye(3) - np.outer(c, c))
    return {"mass": m, "com": [float(x) for x in c],
            "inertia": [float(inertia[0, 0]), float(inertia[1, 1]), float(inertia[2, 2]),
                        float(inertia[0, 1]), float(inertia[1, 2]), float(inertia[0, 2])]}


def identified_robot(spec: dict, solution: dict, source: str) -> str:
    """The input robot file with the identified links and friction (kinematics, limits, static
    friction, payload and every other field kept), as YAML text."""
    out = json.loads(json.dumps(spec))      # a deep copy of plain data
    n = len(out["joints"])
    out["name"] = f"{spec.get('name', 'robot')}_identified"
    for i, joint in enumerate(out["joints"]):
        joint.update(link_fields(solution["links"][i]))
        joint["friction"] = {**(joint.get("friction") or {}), "viscous": float(solution["friction"][i]),
                             "coulomb": float(solution["friction"][n + i])}
    header = (f"# Identified by `identify fit` from {source}: physically consistent links (pseudo-inertia\n"
              "# >= 0) reproducing the fitted base parameters; the rest of the robot file as it was.\n")
    return header + yaml.safe_dump(out, sort_keys=False)


def robot_spec(robot_file: Path) -> dict:
    spec = yaml.safe_load(Path(robot_file).read_text())
    if not isinstance(spec, dict) or "joints" not in spec or "urdf" in spec:
        raise ConsistencyError(f"{robot_file}: identified.yaml is written for DH robot files only "
                               "(this one has no joints list)")
    return spec
