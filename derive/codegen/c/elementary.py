"""sin, cos, exp and tanh for the generated C, in the precision of ``<name>_real``, without a
libm call on the path a controller or model function takes.

Why: a joint angle's sine and cosine are most of what a model function costs beyond its
arithmetic (glibc's ``sincos`` is about 20 ns a joint on an x86 host), and on a Cortex-M4F
newlib's ``expf``, ``tanhf``, ``sinf`` and ``cosf`` are generic routines (30-240 instructions a
call) that the compiler cannot inline, so every float value live across a call is spilled.  The
functions here are short, branch-free on their fast path and inlined:

* range reduction by Cody-Waite: ``k = round(x / c)`` by the add-and-subtract of 1.5 * 2^(p-1)
  (exact in round-to-nearest), then ``r = x - k c`` with ``c`` split into parts whose products
  with ``k`` are exact, so ``r`` carries no error beyond its own rounding;
* the Taylor series of sin, cos and exp on the reduced interval (|r| <= pi/4, |r| <= ln2/2),
  with exact coefficients 1/n! rounded once and as many terms as the precision needs (the first
  term left out is below 0.2 ulp there);
* 2^k by writing the exponent bits.

Outside the fast path's range (|x| from 1e5 in double and 200 in float for sin and cos, exp
near overflow or underflow, NaN and infinities) each function calls libm, so every input gets
libm's answer or one within a few ulp of it (tests/test_elementary.py measures the error against
long double on the host: below 2 ulp for sin and cos, 1.5 for exp and 3 for tanh, in float and
in double).  The magic-number rounding needs IEEE arithmetic in the type's own precision, so
libm is used throughout when ``FLT_EVAL_METHOD`` is not 0 (x87), under ``-ffast-math``
(``__FAST_MATH__``), or when the user defines ``<NAME>_USE_LIBM``.

They are the default of a float build only (``<NAME>_USE_FLOAT``: a microcontroller, whose
newlib routines are slow and cost more for larger angles).  A double build calls libm unless
``<NAME>_USE_OWN_MATH`` is defined: a host's libm (glibc) picks a fused-multiply-add variant
at run time, and without contraction (``-std=c99`` on x86) these kernels are slower than it;
with contraction they are faster (docs/elementary-functions.md)."""
from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from math import factorial

import mpmath
import numpy as np

OWN = ("sin", "cos", "exp", "tanh")   # the sympy functions this module replaces


@dataclass(frozen=True)
class Precision:
    real: str
    suffix: str           # of literals and of libm's names
    bits: int             # significand bits
    uint: str
    exponent_bias: int
    sin_terms: int        # odd powers r^3 ... beyond r
    cos_terms: int        # even powers r^4 ... beyond 1 - r^2/2
    exp_terms: int        # powers r^2 ... beyond 1 + r
    trig_limit: str       # |x| below which sin/cos reduce exactly enough (k < 2^(bits - split))
    split: int            # bits of each leading part of pi/2 and ln 2
    pio2_parts: int       # pi/2 in this many parts (the rest rounded to the type)
    exp_limit: str        # |x| below which 2^k is a normal number and exp(x) finite
    tanh_one: str         # |x| above which tanh rounds to +-1

    @property
    def sign_bit(self) -> int:
        """31 or 63: the significand's bits after the leading one, then the exponent's."""
        return self.bits - 1 + (self.exponent_bias + 1).bit_length()


FLOAT = Precision(real="float", suffix="f", bits=24, uint="uint32_t", exponent_bias=127,
                  sin_terms=4, cos_terms=4, exp_terms=6, trig_limit="200.0F", split=12, pio2_parts=4,
                  exp_limit="87.0F", tanh_one="9.1F")
DOUBLE = Precision(real="double", suffix="", bits=53, uint="uint64_t", exponent_bias=1023,
                   sin_terms=8, cos_terms=7, exp_terms=12, trig_limit="1.0e5", split=33, pio2_parts=3,
                   exp_limit="708.0", tanh_one="19.1")


def literal(value, p: Precision) -> str:
    """``value`` rounded once to the type, as an exact hexadecimal literal."""
    rounded = float(np.float32(float(value))) if p.real == "float" else float(value)
    text = "0.0" if rounded == 0 else rounded.hex()
    if "p" in text:                                   # 0x1.8000000000000p+23 -> 0x1.8p+23
        mantissa, exponent = text.split("p")
        text = mantissa.rstrip("0").rstrip(".") + "p" + exponent
    return text + ("F" if p.real == "float" else "")


def split(value: mpmath.mpf, parts: int, p: Precision) -> list[str]:
    """``value`` as a sum of ``parts`` numbers: every part but the last has ``p.split``
    significant bits (so k times it is exact for |k| < 2^(bits - split)), the last is the rest
    rounded to the type."""
    out, rest = [], mpmath.mpf(value)
    for _ in range(parts - 1):
        exponent = int(mpmath.floor(mpmath.log(abs(rest), 2)))
        scale = mpmath.mpf(2) ** (exponent - p.split + 1)
        part = mpmath.floor(rest / scale) * scale
        out.append(literal(float(part), p))
        rest -= part
    out.append(literal(float(rest), p))
    return out


def horner(variable: str, coefficients: list[str]) -> str:
    text = coefficients[-1]
    for c in reversed(coefficients[:-1]):
        text = f"{c} + {variable}*({text})"
    return text


def taylor(powers, p: Precision) -> list[str]:
    return [literal(Fraction((-1) ** sign, factorial(n)), p) for n, sign in powers]


def definitions(name: str, used: set[str], p: Precision) -> list[str]:
    """The C definitions of the used functions (``sin``/``cos`` share the reduction and the
    kernels, ``exp``/``tanh`` the reduction by ln 2), each ``static``, for one precision."""
    with mpmath.workprec(256):      # pi/2 and ln 2 well beyond the splits' 119 bits
        return _definitions(name, used, p)


def _definitions(name: str, used: set[str], p: Precision) -> list[str]:
    real, f = p.real, p.suffix
    one = literal(1, p)
    magic = literal(1.5 * 2.0 ** (p.bits - 1), p)
    lines: list[str] = []
    if used & {"sin", "cos"}:
        parts = split(mpmath.pi / 2, p.pio2_parts, p)
        reduction = "xr"
        for part in parts:
            reduction = f"({reduction} - k*{part})"
        sin_c = taylor([(2 * i + 1, i) for i in range(1, p.sin_terms + 1)], p)
        cos_c = taylor([(2 * i, i) for i in range(2, p.cos_terms + 2)], p)
        lines += [
            f"/* sin(x + shift pi/2) for |x| < {p.trig_limit} (else a value to discard): x - k pi/2 with",
            "   k = round(2x/pi), both kernels, and a select on k + shift by bits, not branches, so",
            "   that sin(x) and cos(x) of one x share everything up to the select. */",
            f"static inline {real} {name}_sin_shifted({real} x, uint32_t shift)",
            "{",
            f"    union {{ {real} value; {p.uint} bits; }} s, c, v;",
            f"    const {real} xr = (fabs{f}(x) < {p.trig_limit}) ? x : {literal(0, p)};",
            f"    const {real} k = (xr*{literal(2 / mpmath.pi, p)} + {magic}) - {magic};",
            "    const uint32_t quadrant = (uint32_t)(int32_t)k + shift;",
            f"    const {real} r = {reduction[1:-1]};",
            f"    const {real} z = r*r;",
            f"    const {p.uint} odd = ({p.uint})0 - ({p.uint})(quadrant & 1U);",
            f"    s.value = r + r*z*({horner('z', sin_c)});",
            f"    c.value = ({one} - {literal(0.5, p)}*z) + z*z*({horner('z', cos_c)});",
            f"    v.bits = ((s.bits & ~odd) | (c.bits & odd)) ^ (({p.uint})(quadrant & 2U) << {p.sign_bit - 1});",
            "    return v.value;",
            "}",
        ]
        for fn, shift in (("sin", "0U"), ("cos", "1U")):
            if fn in used:
                lines += [
                    "",
                    f"static inline {real} {name}_{fn}({real} x)",
                    "{",
                    f"    const {real} fast = {name}_sin_shifted(x, {shift});",
                    f"    return (fabs{f}(x) < {p.trig_limit}) ? fast : {fn}{f}(x);",
                    "}",
                ]
    if used & {"exp", "tanh"}:
        ln2_hi, ln2_lo = split(mpmath.log(2), 2, p)
        exp_c = taylor([(n, 0) for n in range(2, p.exp_terms + 2)], p)
        lines += [
            "",
            f"/* r = x - k ln 2 with k = round(x / ln 2), and 2^k in *scale (|x| < {p.exp_limit}). */",
            f"static inline {real} {name}_reduce_ln2({real} x, {real} *scale)",
            "{",
            f"    union {{ {real} value; {p.uint} bits; }} pow2;",
            f"    const {real} k = (x*{literal(1 / mpmath.log(2), p)} + {magic}) - {magic};",
            f"    pow2.bits = ({p.uint})((int)k + {p.exponent_bias}) << {p.bits - 1};",
            "    *scale = pow2.value;",
            f"    return (x - k*{ln2_hi}) - k*{ln2_lo};",
            "}",
            "",
            "/* exp(r) - 1 for |r| <= ln2/2. */",
            f"static inline {real} {name}_expm1_kernel({real} r)",
            "{",
            f"    return r + r*r*({horner('r', exp_c)});",
            "}",
        ]
        if "exp" in used:
            lines += [
                "",
                f"static inline {real} {name}_exp({real} x)",
                "{",
                f"    {real} scale, r;",
                f"    if (!(fabs{f}(x) < {p.exp_limit})) {{",
                f"        return exp{f}(x);",
                "    }",
                f"    r = {name}_reduce_ln2(x, &scale);",
                f"    return scale*({one} + {name}_expm1_kernel(r));",
                "}",
            ]
        if "tanh" in used:
            lines += [
                "",
                "/* tanh |x| = e / (e + 2) with e = exp(2|x|) - 1 = 2^k (exp(r) - 1) + (2^k - 1),",
                "   which has no cancellation, so small arguments keep their relative accuracy. */",
                f"static inline {real} {name}_tanh({real} x)",
                "{",
                f"    const {real} a = fabs{f}(x);",
                f"    {real} scale, r, e;",
                f"    if (!(a < {p.tanh_one})) {{      /* tanh rounds to +-1 there; NaN stays NaN */",
                f"        return isnan(x) ? x : ((x < {literal(0, p)}) ? -{one} : {one});",
                "    }",
                f"    r = {name}_reduce_ln2(a + a, &scale);",
                f"    e = scale*{name}_expm1_kernel(r) + (scale - {one});",
                f"    e = e/(e + {literal(2, p)});",
                f"    return (x < {literal(0, p)}) ? -e : ((x > {literal(0, p)}) ? e : x);   /* tanh(-0) = -0 */",
                "}",
            ]
    return lines


def block(name: str, used: set[str]) -> list[str]:
    """The preprocessor block that points ``<NAME>_SIN`` etc. at the functions here (defining
    them for float and double builds) or, when they are off, at libm; empty when the code uses
    none of them."""
    used = set(used) & set(OWN)
    if not used:
        return []
    NAME = name.upper()
    guard = (f"#if !defined({NAME}_USE_LIBM) && !defined(__FAST_MATH__) "
             "&& defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD == 0 \\\n"
             f"    && (defined({NAME}_USE_FLOAT) || defined({NAME}_USE_OWN_MATH))")
    lines = ["", "#include <float.h>", "#include <stdint.h>", "",
             "/* sin, cos, exp and tanh inlined, without libm on their fast path, in a float build or",
             f"   with -D{NAME}_USE_OWN_MATH; libm's in a double build or with -D{NAME}_USE_LIBM (see",
             "   the project's docs/elementary-functions.md). */",
             guard]
    lines += [f"#define {NAME}_{fn.upper()} {name}_{fn}" for fn in sorted(used)]
    lines.append(f"#ifdef {NAME}_USE_FLOAT")
    lines += definitions(name, used, FLOAT)
    lines.append("#else")
    lines += definitions(name, used, DOUBLE)
    lines += ["#endif", f"#elif defined({NAME}_USE_FLOAT)"]
    lines += [f"#define {NAME}_{fn.upper()} {fn}f" for fn in sorted(used)]
    lines.append("#else")
    lines += [f"#define {NAME}_{fn.upper()} {fn}" for fn in sorted(used)]
    lines.append("#endif")
    return lines
