"""Denavit-Hartenberg tables as chain joints: the one place that knows the two conventions.

* standard (distal): ^{i-1}T_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i): joint i turns
  about z of frame i-1, so before = identity and after = Tz(d) Tx(a) Rx(alpha);
* modified (Craig, proximal): ^{i-1}T_i = Rx(alpha_i) Tx(a_i) Rz(q_i + offset_i) Tz(d_i): joint i
  turns about z of frame i, so before = Rx(alpha) Tx(a) Tz(d) (Tz commutes with Rz) and
  after = identity.
"""
from __future__ import annotations

from .chain import IDENTITY, Body, Joint, Transform
from .graph import sin_cos

CONVENTIONS = ("standard", "modified")


def rx(alpha) -> list:
    sa, ca = sin_cos(alpha)
    return [[1, 0, 0], [0, ca, -sa], [0, sa, ca]]


def dh_joint(convention: str, a, alpha, d, offset, body: Body, viscous, coulomb) -> Joint:
    if convention == "standard":
        before, after = IDENTITY, Transform(rx(alpha), [a, 0, d])
    elif convention == "modified":
        sa, ca = sin_cos(alpha)
        before, after = Transform(rx(alpha), [a, -sa * d, ca * d]), IDENTITY
    else:
        raise ValueError(f"unknown DH convention {convention!r} (expected {' or '.join(CONVENTIONS)})")
    return Joint(before, after, offset, body, viscous, coulomb)
