"""PD + gravity compensation, the baseline users reach for first (Takegaki & Arimoto 1981):
tau = G(q) - Kp e - Kd e' with the derived G.  Not in the paper; a reference like computed
torque, but needing only G(q).

Choice: no friction compensation.  Compensating Coulomb friction needs sign(dq), which
chatters on a measured velocity near rest; the viscous part only adds damping, which the
loop has already.  Without a feedforward of M q_d'', tracking a moving reference leaves an
error of about M q_d''/Kp: the price of the simplest law (docs/gains.md)."""
from __future__ import annotations

from .law import NON_NEGATIVE, ControlLaw, ControlSymbols
from .parts import errors, vector


def pd_gravity(chain, graph, dyn, sym: ControlSymbols) -> ControlLaw:
    n = sym.n
    law = ControlLaw(
        "pd_gravity", "PD + gravity compensation",
        "tau = G(q) - Kp e - Kd e' with the derived G(q); no friction compensation.",
        n)
    # Generic declared defaults; derive replaces them with the robot set (docs/gains.md).
    law.params = [vector("kp", n, 100.0, "proportional gain Kp [N m/rad]", NON_NEGATIVE),
                  vector("kd", n, 10.0, "derivative gain Kd [N m s/rad]", NON_NEGATIVE)]
    kp, kd = law.param("kp"), law.param("kd")
    e, de = errors(sym)
    gravity = dyn.gravity_torque()
    law.tau = [gravity[i] - kp[i] * e[i] - kd[i] * de[i] for i in range(n)]
    return law
