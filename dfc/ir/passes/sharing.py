"""Sharing work between uses of one source that phase 2 does not change (a field's output f(u), a trace's state):

* ``share_terms``: a convolution term (equal taps, any amplitude) used more than once on the same source is
  computed once, into a buffer of its own at its first use, and each use adds it scaled by its amplitude ratio;
* ``share_reductions``: a projection's reduction (the same function over the same axes of the same source) used by
  more than one coupling step is computed once, and each step copies it.

Both run before ``fuse_slots``, which then lets each use add the shared result into its sum directly.
"""

from __future__ import annotations

import itertools
from dataclasses import replace
from typing import Optional

from dfc.ir.ops import Buffer, Convolve, Copy, Guard, Line, Reduce, Role, Ufunc, View, walk
from dfc.ir.passes.core import map_items, units
from dfc.ir.plan import PHASES, ConvChoice, Plan
from dfc.ir.views import Resolver


def share_key(op: Convolve, term: object) -> Optional[tuple]:
    """Terms with equal taps on the same whole output (``shareable``) are computed once."""
    if not op.shareable or not term.separable or term.amplitude == 0.0:
        return None
    return (op.src.text, op.shape, op.border, tuple(term.lows), tuple(t.tobytes() for t in term.taps))


def share_terms(plan: Plan) -> Plan:
    """A convolution term used more than once on the same field output or trace (equal taps, any amplitude) is
    computed once per step into a buffer of its own, at its first use, and every use adds (or writes) it scaled by
    its amplitude's ratio; a ratio outside [1e-6, 1e6] would cost precision, so that use convolves on its own."""
    counts: dict[tuple, int] = {}
    for name in PHASES:
        for op in walk(plan.phase(name)):
            if isinstance(op, Convolve):
                for t in op.terms:
                    key = share_key(op, t)
                    if key is not None:
                        counts[key] = counts.get(key, 0) + 1
    shared = {k for k, n in counts.items() if n > 1}
    if not shared:
        return plan
    buffers = dict(plan.buffers)
    choices = list(plan.convolutions)
    done: dict[tuple, tuple[str, float]] = {}

    temps = itertools.count()

    def temp(shape: tuple[int, ...]) -> View:
        name = f"tmp_sh{next(temps)}"
        buffers[name] = Buffer(shape, Role.SCRATCH, "", False)
        return View(name)

    def rewrite(op: object) -> list:
        if not isinstance(op, Convolve) or not any(share_key(op, t) in shared for t in op.terms):
            return [op]
        lines: list = []
        plain = []
        acc = op.accumulate
        for term in op.terms:
            key = share_key(op, term)
            known = done.get(key)
            if key not in shared or (known is not None and not 1e-6 <= abs(term.amplitude / known[1]) <= 1e6):
                plain.append(term)
                continue
            if key not in done:
                buf = f"sh{len(done)}_{op.name}"
                buffers[buf] = Buffer((plan.batch, *op.shape), Role.SCRATCH, f"convolution shared by every use of {op.src}", False)
                lines.append(replace(op, out=View(buf), terms=(term,), accumulate=False, name=f"{op.name}_sh{len(done)}", shareable=False))
                done[key] = (buf, term.amplitude)
            else:
                choices.append(ConvChoice(op.where, op.label, op.shape, op.border, "shared", 0.0))
            buf, amplitude = View(done[key][0]), done[key][1]
            ratio = term.amplitude / amplitude
            if ratio == 1.0:
                lines.append(Ufunc("add", (op.out, buf), op.out) if acc else Copy(op.out, buf))
            elif acc:
                t = temp((plan.batch, *op.shape))
                lines.append(Line([Ufunc("multiply", (buf, float(ratio)), t), Ufunc("add", (op.out, t), op.out)]))
            else:
                lines.append(Ufunc("multiply", (buf, float(ratio)), op.out))
            acc = True
        if plain:
            lines.append(replace(op, terms=tuple(plain), accumulate=acc, shareable=False))
        return lines

    phases = {name: map_items(plan.phase(name), rewrite) for name in PHASES}
    return replace(plan, buffers=buffers, convolutions=choices, **phases)


def _unchanged(plan: Plan, phase: str, src: View, resolver: Resolver) -> bool:
    """Nothing of the phase writes the memory of ``src`` (a whole buffer or layout view)."""
    if src.text != src.name:
        return False
    lay = resolver.maybe(src)
    if lay is None:
        return False
    for op in walk(plan.phase(phase)):
        for w in op.writes:
            wl = resolver.maybe(w)
            if wl is None or wl.base == lay.base:
                return False
    return True


def share_reductions(plan: Plan) -> Plan:
    """Top-level units whose whole body is one ``Reduce`` of the same function, source and axes into a coupling
    step's output, on a source the phase leaves unchanged, compute it once into ``shr<n>_<first>``; every unit
    copies it (the first right after computing it)."""
    resolver = Resolver(plan)
    phases: dict[str, list] = {}
    buffers = dict(plan.buffers)
    numbers = itertools.count()
    changed = False
    for name in PHASES:
        items = list(plan.phase(name))
        uses: dict[tuple, list[int]] = {}
        for _, i in units(items):
            body = items[i].body
            if len(body) == 1 and isinstance(body[0], Reduce):
                r = body[0]
                out = buffers.get(r.out.text)
                if out is not None and out.internal:
                    uses.setdefault((r.fn, r.src.text, r.axes), []).append(i)
        for (fn, src, axes), at in uses.items():
            if len(at) < 2 or not _unchanged(plan, name, View(src), resolver):
                continue
            first = items[at[0]].body[0]
            shared = View(f"shr{next(numbers)}_{first.out.text}")
            buffers[shared.text] = Buffer(buffers[first.out.text].shape, Role.SCRATCH, f"reduction shared by every use of {src}", False)
            for k, i in enumerate(at):
                g = items[i]
                out = g.body[0].out
                body = [replace(g.body[0], out=shared), Copy(out, shared)] if k == 0 else [Copy(out, shared)]
                items[i] = Guard(g.cond, body, g.orelse)
            changed = True
        phases[name] = items
    return replace(plan, buffers=buffers, **phases) if changed else plan
