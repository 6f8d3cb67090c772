"""The C backend: C99 for microcontrollers, one source for float and double, caller-owned
outputs, no dynamic memory and no globals.  Builds the context of templates/c/."""
from __future__ import annotations

import sympy as sp
from sympy.logic.boolalg import Boolean

from ..module import Module, describe, free_names, uses, wrap
from ..printing import integer_temporaries, is_integer_valued
from ..program import Program, free_symbols, symbols_in
from . import elementary
from .printer import CPrinter

TEMPLATES = (("c/header.jinja", ".h", "C header"), ("c/source.jinja", ".c", "C source"))
#: The C type of integer state fields (counters and flags): exact in float builds too.
INT_TYPE = "int32_t"


def _unravel(k: int, shape) -> list[int]:
    index = []
    for dim in reversed(shape):
        index.append(k % dim)
        k //= dim
    return index[::-1]


def c_access(arg, field, k) -> str:
    if field is None:
        return arg.name if arg.shape == () else f"{arg.name}[{k}]"
    return f"{arg.name}->{field.name}" + "".join(f"[{i}]" for i in _unravel(k, field.shape))


def c_declaration(real: str, arg, in_place: bool, is_input: bool) -> str:
    if arg.fields:
        return f"{'' if in_place or not is_input else 'const '}{arg.struct} *{arg.name}"
    if arg.shape == ():
        return f"{real} {arg.name}"
    return f"{'const ' if is_input and not in_place else ''}{real} *{arg.name}"


def _assignment(c: CPrinter, field, expr) -> str:
    """An output element in its field's type: integer fields in integer arithmetic (a real
    value, should a law give one, converted explicitly)."""
    expr = sp.sympify(expr)
    if field is None or field.kind != "int":
        return c.doprint_real(expr)
    if is_integer_valued(expr, c.int_symbols):
        return c.doprint_integer(expr)
    return f"({INT_TYPE})({c.doprint_real(expr)})"


def _temporary_type(symbol, expr, ints: set, real: str) -> str:
    if isinstance(expr, Boolean):
        return "int"
    return INT_TYPE if symbol in ints else real


def function_context(name: str, program: Program, c: CPrinter, prefix: str | None = None) -> dict:
    spec = program.spec
    used = free_names(program)
    real = f"{name}_real"
    c.int_symbols = integer_temporaries(spec.inputs, program.temporaries)
    output_names = {a.name for a in spec.outputs}
    input_names = {a.name for a in spec.inputs}
    unpack = [{"symbol": s.name, "access": c_access(arg, f, k), "in_struct": f is not None,
               "c_type": INT_TYPE if f is not None and f.kind == "int" else real}
              for arg in spec.inputs
              for (f, k), s in zip(arg.elements(), arg.symbols)
              if s.name in used and c_access(arg, f, k) != s.name]   # a scalar needs no copy
    used_inputs = {arg.name for arg in spec.inputs if any(s.name in used for s in arg.symbols)}
    assignments = []
    for arg, exprs in zip(spec.outputs, program.outputs):
        for (f, k), e in zip(arg.elements(), exprs):
            assignments.append({"access": c_access(arg, f, k), "c": _assignment(c, f, e), "expr": e,
                                "in_place": arg.name in input_names and f is not None})
    temporaries = [{"symbol": s.name, "c_type": _temporary_type(s, e, c.int_symbols, real),
                    "c": c.doprint_integer(e) if s in c.int_symbols else c.doprint_real(e)}
                   for s, e in program.temporaries]
    params = [c_declaration(real, a, a.name in output_names, True) for a in spec.inputs]
    params += [c_declaration(real, a, False, False) for a in spec.outputs if a.name not in input_names]
    return {
        "symbol": f"{prefix or name}_{spec.name}",
        "doc_lines": wrap(spec.doc),
        "inputs": [describe(a) for a in spec.inputs],
        "outputs": [describe(a) for a in spec.outputs],
        "c_parameters": ", ".join(params) or "void",
        "unused_inputs": [a.name for a in spec.inputs if a.name not in used_inputs
                          and a.name not in output_names],
        "temporaries": temporaries,
        "assignments": assignments,
        "body": _body(unpack, temporaries, program, assignments),
    }


def _body(unpack, temporaries, program: Program, assignments) -> list[str]:
    """The function's statements in an order that keeps few values live (a Cortex-M4 has 32
    float registers, and whatever lives across a libm call is spilled): the plain array
    inputs (which may point anywhere) are read first, as before any write; each struct
    field (a controller's parameters and state) is read right before its first use, and
    each element of an in-place struct (the state) is written as soon as its value is
    known, so that the old and new weights of an adaptive law are not all live at once.
    A state element is read before it is written, and not written at all when its next value
    is itself (the held terms); other outputs are written last."""
    loads = {u["symbol"]: f"const {u['c_type']} {u['symbol']} = {u['access']};" for u in unpack}
    element_load = {u["access"]: u["symbol"] for u in unpack}
    position = {t["symbol"]: k for k, t in enumerate(temporaries)}
    body = []

    def load(names):
        for name in names:
            if name in loads:
                body.append(loads.pop(name))

    def load_for(expr):
        # in the expression's deterministic symbol order, but only walked when one of its
        # symbols still waits for its load (most have none: the plain inputs come first)
        if loads and any(n.name in loads for n in free_symbols(expr)):
            load(n.name for n in symbols_in(expr))

    def write(a):
        # a held state element: in place, its next value is already there.  Only an atom can
        # print as the element's load symbol (any other node prints an operator or a call),
        # so no other expression is printed to compare
        expr = sp.sympify(a["expr"])
        if a["in_place"] and expr.is_Atom and str(expr) == element_load.get(a["access"]):
            return
        load([element_load.get(a["access"])])
        load_for(expr)
        body.append(f"{a['access']} = {a['c']};")
    load([u["symbol"] for u in unpack if not u["in_struct"]])
    ready = [[] for _ in range(len(temporaries) + 1)]     # in-place writes after temporary k - 1
    for a in assignments:
        if a["in_place"]:
            deps = [position[n.name] for n in free_symbols(sp.sympify(a["expr"])) if n.name in position]
            ready[max(deps, default=-1) + 1].append(a)
    for a in ready[0]:
        write(a)
    for k, (t, (_, expr)) in enumerate(zip(temporaries, program.temporaries)):
        load_for(expr)
        body.append(f"const {t['c_type']} {t['symbol']} = {t['c']};")
        for a in ready[k + 1]:
            write(a)
    for a in assignments:
        if not a["in_place"]:
            write(a)
    return body


def struct_definitions(name: str, programs) -> list[dict]:
    """C structs of the struct arguments, once each, in first-use order."""
    seen, structs = set(), []
    for program in programs:
        for arg in program.spec.inputs + program.spec.outputs:
            if arg.fields and arg.struct not in seen:
                seen.add(arg.struct)
                structs.append({"type": arg.struct, "doc": arg.doc, "fields": [
                    {"declaration": f"{INT_TYPE if f.kind == 'int' else name + '_real'} {f.name}"
                                    + "".join(f"[{d}]" for d in f.shape),
                     "doc": f.doc} for f in arg.fields]})
    return structs


def context(module: Module) -> dict:
    name, programs = module.robot, module.programs
    c = CPrinter(name)
    functions = [function_context(name, p, c, module.prefix) for p in programs]
    NAME, PREFIX = name.upper(), module.prefix.upper()
    # integer constants (sizes such as NQ, NV) become macros too; dicts stay Python-only
    sizes = [{"macro": f"{PREFIX}_{key}", "value": value} for key, value in module.constants
             if isinstance(value, int) and not isinstance(value, bool)]
    sizes += [{"macro": f"{PREFIX}_{p.spec.name.upper()}_{a.name.upper()}_SIZE", "value": a.size}
              for p in programs for a in p.spec.outputs if not a.fields and a.shape != ()]
    code = "\n".join(t["c"] for f in functions for t in f["temporaries"]) + "\n".join(
        a["c"] for f in functions for a in f["assignments"])
    # only the libm macros the code uses: unused macros are warnings for some firmware builds;
    # sin, cos, exp and tanh get their macros from the elementary block (its own or libm's)
    used = [(m, m.lower()) for m in sorted(set(CPrinter.FUNCTIONS.values()) | {"POW", "FMIN", "FMAX"})
            if f"{NAME}_{m}(" in code]
    return {"name": name, "NAME": NAME, "PREFIX": PREFIX, "dof": module.dof, "functions": functions, "sizes": sizes,
            "structs": struct_definitions(name, programs), "extra_header": "",
            "uses_int": any(f.kind == "int" for p in programs for a in p.spec.inputs + p.spec.outputs
                            for f in a.fields),
            "guard": f"{module.base.upper()}_H", "header": f"{module.base}.h",
            "module_doc": module.doc, "uses_sign": uses(programs, sp.sign),
            "math_functions": [(m, fn) for m, fn in used if fn not in elementary.OWN],
            "elementary": elementary.block(name, {fn for _, fn in used})}
