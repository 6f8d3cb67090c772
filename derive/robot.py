"""The robot description: typed, validated, parsed once at the edge of the pipeline.

A robot file (YAML) becomes a frozen :class:`Robot`.  Every later stage takes this value
and never reads the file again.  Conventions follow the Robotics Toolbox for Python so a
model can be ported from it: standard (distal) or modified (Craig, proximal) DH; the centre
of mass and the inertia of link i are expressed in frame i; the inertia is taken about the
centre of mass, in the axes of frame i.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


class RobotFileError(Exception):
    """A robot file that cannot be used; the message names the file and the field."""

    def __init__(self, path: str | Path, field: str, message: str):
        self.path, self.field, self.message = str(path), field, message
        super().__init__(f"{path}: {field}: {message}" if field else f"{path}: {message}")


@dataclass(frozen=True)
class Friction:
    viscous: float = 0.0   # N m s / rad
    coulomb: float = 0.0   # N m
    static: float = 0.0    # N m, break-away torque at rest (used by the simulator only)


@dataclass(frozen=True)
class Limits:
    q: tuple[float, float] = (float("-inf"), float("inf"))   # rad
    dq: float = float("inf")                                   # rad/s
    torque: float = float("inf")                               # N m


@dataclass(frozen=True)
class Joint:
    """One revolute joint and the link it drives (DH row plus inertial parameters)."""
    a: float
    alpha: float
    d: float
    offset: float
    mass: float
    com: Vec3
    inertia: Mat3          # about the COM, axes of frame i, symmetric 3x3
    friction: Friction = Friction()
    limits: Limits = Limits()


@dataclass(frozen=True)
class Payload:
    mass: float = 0.0
    com: Vec3 = (0.0, 0.0, 0.0)   # in the last link frame


@dataclass(frozen=True)
class BasePose:
    """Pose of the arm's base in the world (inertial) frame, as in eqs. (2)-(4)."""
    position: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)    # roll phi, pitch theta, yaw psi: R = Rz(psi) Ry(theta) Rx(phi)


@dataclass(frozen=True)
class Robot:
    name: str                     # a C identifier; prefixes every generated symbol
    dh: str                       # "standard" | "modified"
    gravity: Vec3                 # m/s^2, base frame
    joints: tuple[Joint, ...]
    payload: Payload = Payload()
    base: BasePose = BasePose()
    source: str = "<memory>"      # file it came from (for messages and the generated preamble)
    source_sha256: str = ""       # hash of the file's bytes, written into generated code

    @property
    def dof(self) -> int:
        return len(self.joints)
