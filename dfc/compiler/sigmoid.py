"""The logistic sigmoid's two forms (docs/speed.md): ``exp`` (the default since stop 17) and ``tanh``.

The lowering writes the logistic f(u) = 1 / (1 + exp(-beta (u - theta))) as (1 + tanh(x)) / 2 with
x = beta/2 (u - theta), which cannot overflow. NumPy's float64 ``tanh`` is scalar on this project's machine
(14.6 ns a value against 5.6 for ``exp``; float32: 2.8 against 1.4), and ``tanh`` is 40 % of the float64 step
of COSIVINA's scene preset. ``exp_sigmoid`` rewrites every such sigmoid of a plan into the exp form,

    x = min(-2 x, L);  x = exp(x);  x = x + 1;  x = 1 / x        (L = 88 float32, 709 float64)

(-2 x = -beta (u - theta) exactly; the bound L keeps exp finite, so no overflow is raised, and changes a value
below 1e-38 by less than that). The C kernels run the element-wise part; ``exp`` stays NumPy's. The numbers are
a different rounding of the same function (within a few ulp; the reference interpreter's tolerance of 1e-12
holds), so choosing it changed every trace of an architecture with an exp sigmoid: the golden record was re-taken with it
(it is also the form Cedar and COSIVINA write). The tanh form stays, per compile
(``compile_network(..., sigmoid="tanh")``) or for a whole run (``DFC_SIGMOID=tanh``).
"""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Optional

import numpy as np

from dfc.ir.ops import Guard, Line, Ufunc
from dfc.ir.plan import PHASES, Plan

FORMS = ("exp", "tanh")
DEFAULT = "exp"


def sigmoid_form(form: Optional[str]) -> str:
    """The form asked for: ``form``, else ``$DFC_SIGMOID``, else ``DEFAULT`` (the golden record's)."""
    chosen = form or os.environ.get("DFC_SIGMOID", "") or DEFAULT
    if chosen not in FORMS:
        raise ValueError(f"sigmoid form `{chosen}` (from {'the argument' if form else '$DFC_SIGMOID'}) is not one of {', '.join(FORMS)}")
    return chosen


def _is_tanh_logistic(line: object) -> bool:
    if not isinstance(line, Line) or len(line.ops) != 3 or not all(isinstance(op, Ufunc) for op in line.ops):
        return False
    t, a, m = line.ops
    d = t.out
    return (t.op, t.args) == ("tanh", (d,)) and (a.op, a.args, a.out) == ("add", (d, 1.0), d) and (m.op, m.args, m.out) == ("multiply", (d, 0.5), d)


def _rewrite(items: list, bound: float) -> list:
    out: list = []
    for it in items:
        if isinstance(it, Guard):
            out.append(Guard(it.cond, _rewrite(it.body, bound), _rewrite(it.orelse, bound)))
        elif _is_tanh_logistic(it):
            d = it.ops[0].out
            ops = [Ufunc("multiply", (d, -2.0), d), Ufunc("minimum", (d, bound), d), Ufunc("exp", (d,), d), Ufunc("add", (d, 1.0), d), Ufunc("divide", (1.0, d), d)]
            out.append(Line(ops, it.comment))
        else:
            out.append(it)
    return out


def exp_sigmoid(plan: Plan) -> Plan:
    """The plan with every logistic sigmoid in the exp form (see the module docstring)."""
    bound = 88.0 if plan.dtype == np.float32 else 709.0
    return replace(plan, **{name: _rewrite(plan.phase(name), bound) for name in PHASES})
