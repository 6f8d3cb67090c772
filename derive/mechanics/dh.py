"""Denavit-Hartenberg tables as chain joints: the one place that knows the two conventions.

* standard (distal): ^{i-1}T_i = Rz(q_i + offset_i) Tz(d_i) Tx(a_i) Rx(alpha_i): joint i turns
  about z of frame i-1, so before = identity and after = Tz(d) Tx(a) Rx(alpha);
* modified (Craig, proximal): ^{i-1}T_i = Rx(alpha_i) Tx(a_i) Rz(q_i + offset_i) Tz(d_i): joint i
  turns about z of frame i, so before = Rx(alpha) Tx(a) Tz(d) (Tz commutes with Rz) and
  after = identity.

A prismatic joint has a constant angle theta and its variable adds to d:
standard Rz(theta) Tz(q + offset + d) Tx(a) Rx(alpha), so before = Rz(theta) and after as
above; modified Rx(alpha) Tx(a) Rz(theta) Tz(q + offset + d), so before = Rx(alpha) Tx(a)
Rz(theta) Tz(d) and after = identity (Tz commutes with Tz).
"""
from __future__ import annotations

from .chain import IDENTITY, PRISMATIC, REVOLUTE, Body, Joint, Transform, compose
from .graph import sin_cos

CONVENTIONS = ("standard", "modified")


def rx(alpha) -> list:
    sa, ca = sin_cos(alpha)
    return [[1, 0, 0], [0, ca, -sa], [0, sa, ca]]


def rz(theta) -> list:
    st, ct = sin_cos(theta)
    return [[ct, -st, 0], [st, ct, 0], [0, 0, 1]]


def dh_joint(convention: str, a, alpha, d, offset, body: Body, viscous, coulomb,
             kind: str = REVOLUTE, theta=0) -> Joint:
    if convention not in CONVENTIONS:
        raise ValueError(f"unknown DH convention {convention!r} (expected {' or '.join(CONVENTIONS)})")
    if kind == PRISMATIC:
        return _prismatic(convention, a, alpha, d, offset, body, viscous, coulomb, theta)
    if convention == "standard":
        before, after = IDENTITY, Transform(rx(alpha), [a, 0, d])
    else:
        sa, ca = sin_cos(alpha)
        before, after = Transform(rx(alpha), [a, -sa * d, ca * d]), IDENTITY
    return Joint(before, after, offset, body, viscous, coulomb)


def _prismatic(convention, a, alpha, d, offset, body, viscous, coulomb, theta) -> Joint:
    turn = Transform(rz(theta), [0, 0, 0])
    if convention == "standard":
        before, after = (IDENTITY if turn.is_identity else turn), Transform(rx(alpha), [a, 0, d])
    else:
        before = compose(Transform(rx(alpha), [a, 0, 0]), Transform(rz(theta), [0, 0, d]))
        after = IDENTITY
    return Joint(before, after, offset, body, viscous, coulomb, PRISMATIC)
