"""Where a control law's parameters make sense: an interval or a set of choices per field.

Shared by derive (a law declares a Domain per parameter field; derive checks the defaults and
the search boxes of `tune` against it and writes DOMAINS into the generated control module)
and the runtime (`simulate` and `tune` check every gain a study, a gains file or --set gives),
which does not import derive: the module's DOMAINS carry each domain as ``as_dict()``."""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Domain:
    """The values a parameter's every element may take, where the law's maths holds: an
    interval (either end open, closed or absent) or a set of choices (a switch).  Exported as
    DOMAINS in the generated control module; `simulate` and `tune` check every gain a study,
    a gains file or --set gives against it."""
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple = ()

    def contains(self, x: float) -> bool:
        if self.choices:
            return x in self.choices
        if math.isnan(x):
            return False
        if self.low is not None and (x <= self.low if self.low_open else x < self.low):
            return False
        return self.high is None or (x < self.high if self.high_open else x <= self.high)

    def first_outside(self, values) -> float | None:
        """The first of values (numbers) outside the domain, or None."""
        return next((float(x) for x in values if not self.contains(float(x))), None)

    def describe(self) -> str:
        """'> 0', '>= 0', 'in (1, 2)', '0 or 1': what an error message says is expected."""
        g = "{:g}".format
        if self.choices:
            return " or ".join(g(c) for c in self.choices)
        if self.low is not None and self.high is not None:
            return (f"in {'(' if self.low_open else '['}{g(self.low)}, {g(self.high)}"
                    f"{')' if self.high_open else ']'}")
        if self.low is not None:
            return f"{'>' if self.low_open else '>='} {g(self.low)}"
        if self.high is not None:
            return f"{'<' if self.high_open else '<='} {g(self.high)}"
        return "any real number"

    def as_dict(self) -> dict:
        """The form in the generated module (runtime/plan.py reads it back with from_dict)."""
        if self.choices:
            return {"choices": [float(c) for c in self.choices]}
        low, high = (None if x is None else float(x) for x in (self.low, self.high))
        return {"low": low, "high": high, "low_open": self.low_open, "high_open": self.high_open}

    @classmethod
    def from_dict(cls, d: dict) -> Domain:
        return cls(d.get("low"), d.get("high"), bool(d.get("low_open")), bool(d.get("high_open")),
                   tuple(d.get("choices", ())))


POSITIVE = Domain(0.0, low_open=True)
NON_NEGATIVE = Domain(0.0)
SWITCH = Domain(choices=(0.0, 1.0))


def between(low: float, high: float) -> Domain:
    """The open interval (low, high)."""
    return Domain(low, high, low_open=True, high_open=True)
