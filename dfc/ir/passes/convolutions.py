"""Passes on the plan's convolutions (``Convolve``, dfc/ir/ops.py), in the order a backend runs them:

* ``fold_gains``: a coupling's kernel step and its gain step, one convolution with the gain in its amplitudes;
* (``share_terms``, sharing.py: a term used more than once on one source computed once and scaled per use;)
* ``expand_convolutions(taps, forced)``: each ``Convolve`` replaced by the operations of its method (matrix,
  banded, taps, fft: dfc/ir/convolution.py), chosen by the cost model or ``forced``; with ``taps`` on offer (a
  backend that fuses loops) a sum of kernels may take a method per run of terms. The method's constants and
  scratch buffers join the plan, and each choice is listed in ``plan.convolutions``. It is the last pass that
  sees a ``Convolve``: after it the plan holds only operations every backend runs.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Optional

from dfc.ir.convolution import available_methods, choose_method, estimated_cost_us, make_convolution
from dfc.ir.ops import Buffer, Convolve, Copy, Fill, Guard, Line, Role, Starts, Ufunc, View
from dfc.ir.passes.core import NameIndex, Pass, drop_unnamed, units
from dfc.ir.plan import PHASES, ConvChoice, Plan


def _method_runs(op: Convolve, plan: Plan, taps: bool, forced: Optional[str]) -> list[list]:
    """The terms in runs of one method: with ``taps`` on offer and no method forced, each term of a sum of
    kernels by its own (a DoG's narrow Gauss tap by tap, its wide one banded); each term adds into the output
    in turn either way, so the sum's order is unchanged. Terms of one method stay together (an FFT transforms
    their sum once)."""
    terms = list(op.terms)
    if not terms or not taps or forced or len(terms) == 1 or not op.per_term:
        return [terms] if terms else []
    runs: list[list] = []
    last = None
    for term in terms:
        method = choose_method([term], op.shape, op.border, plan.batch, plan.dtype, taps)
        if method != last:
            runs.append([])
        runs[-1].append(term)
        last = method
    return runs


def expand_convolutions(taps: bool = False, forced: Optional[str] = None) -> Pass:
    """The pass replacing every ``Convolve`` by its method's operations (``taps``: the taps method is on offer;
    ``forced``: a method the user asked for, where it applies)."""

    def expand(plan: Plan) -> Plan:
        constants = dict(plan.constants)
        buffers = dict(plan.buffers)
        choices = list(plan.convolutions)
        done: dict[int, list] = {}  # a Convolve in both forms of a Starts is expanded once

        def one(op: Convolve) -> list:
            if id(op) in done:
                return done[id(op)]
            items: list = []
            accumulate = op.accumulate
            for i, run in enumerate(_method_runs(op, plan, taps, forced)):
                options = available_methods(run, op.shape, op.border, taps or forced == "taps")
                method = forced if forced in options else choose_method(run, op.shape, op.border, plan.batch, plan.dtype, taps)
                choices.append(ConvChoice(op.where, op.label, op.shape, op.border, method, estimated_cost_us(method, run, op.shape, plan.batch, plan.dtype, op.border)))
                code = make_convolution(method, op.name if i == 0 else f"{op.name}_{i}", run, op.shape, op.border, plan.batch, plan.dtype)
                emitted = code.emit(op.src, op.out, accumulate=accumulate)
                for name, value in emitted.constants.items():
                    assert name not in constants, f"constant `{name}` emitted twice"  # names are unique per use
                    constants[name] = value
                for name, (shape, zeroed) in emitted.scratch.items():
                    if name not in buffers:
                        buffers[name] = Buffer(tuple(shape), Role.SCRATCH, "", zeroed)
                items.extend(emitted.lines)
                accumulate = True
            done[id(op)] = items
            return items

        def walk(items: list) -> list:
            out: list = []
            for it in items:
                if isinstance(it, Convolve):
                    out.extend(one(it))
                elif isinstance(it, Guard):
                    out.append(Guard(it.cond, walk(it.body), walk(it.orelse)))
                elif isinstance(it, Starts):
                    out.append(replace(it, joined=walk(it.joined), split=walk(it.split)))
                elif isinstance(it, Line):
                    assert not any(isinstance(op, Convolve) for op in it.ops), "a Convolve stands alone"
                    out.append(it)
                else:
                    out.append(it)
            return out

        phases = {name: walk(plan.phase(name)) for name in PHASES}
        return replace(plan, constants=constants, buffers=buffers, convolutions=choices, **phases)

    expand.__name__ = expand.__qualname__ = f"expand_convolutions(taps={taps}, forced={forced!r})"
    return expand


# ---------------------------------------------------------------------------------------------- gains
def _gain_of(op: object, x: str) -> Optional[tuple[float, View]]:
    """(g, y) when ``op`` is y = g * x in one of the forms the lowering writes a gain step in (write mode)."""
    if isinstance(op, Copy) and op.where is None and isinstance(op.src, View) and op.src.text == x:
        return 1.0, op.out
    if isinstance(op, Ufunc) and op.op == "negative" and isinstance(op.args[0], View) and op.args[0].text == x:
        return -1.0, op.out
    if isinstance(op, Ufunc) and op.op == "multiply" and len(op.args) == 2 and isinstance(op.args[0], View) and op.args[0].text == x and isinstance(op.args[1], float):
        return op.args[1], op.out
    return None


def fold_gains(plan: Plan) -> Plan:
    """A coupling's kernel step followed by its gain step, y = g (k * x), becomes one convolution with the gain in
    its amplitudes, y = (g k) * x: one pass over the cells less, and no buffer for k * x. Both are top-level
    guarded units; the kernel's output is a coupling step's (``internal``) read by nothing but the gain, and the
    gain writes a coupling step's output too (an element's output keeps its own rounding). The convolution takes
    the gain's place (its guard, on the same zero flag) and the kernel's name."""
    phases = {name: list(plan.phase(name)) for name in PHASES}
    index = NameIndex(plan)
    gone: set[str] = set()
    for name in PHASES:
        items = phases[name]
        convs = {}
        for c, i in units(items):
            g = items[i]
            if len(g.body) == 1 and isinstance(g.body[0], Convolve) and not g.body[0].accumulate and g.orelse in ([], [Fill(g.body[0].out, 0.0)]):
                x = g.body[0].out.text
                if x in plan.buffers and plan.buffers[x].internal:
                    convs[x] = (c, i)
        if not convs:
            continue
        drop: set[int] = set()
        for c, i in units(items):
            g = items[i]
            if len(g.body) != 1:
                continue
            for x, (kc, ki) in convs.items():
                found = _gain_of(g.body[0], x)
                if found is None or ki in drop or ki >= i:
                    continue
                factor, y = found
                if y.name not in plan.buffers or not plan.buffers[y.name].internal:
                    continue
                if not index.only_in(x, name, (ki, i)):
                    continue
                k = items[ki].body[0]
                terms = tuple(replace(t, amplitude=t.amplitude * factor) for t in k.terms)
                folded = replace(k, out=y, terms=terms, label=f"{k.label} ×{factor:g}")
                items[i] = Guard(g.cond, [folded], g.orelse)
                drop |= {ki} | ({kc} if kc is not None else set())
                gone.add(x)
                break
        phases[name] = [it for j, it in enumerate(items) if j not in drop]
    if not gone:
        return plan
    out = replace(plan, **phases)
    return replace(out, buffers=drop_unnamed(out, dict(plan.buffers), gone))
