"""Lowering a convolution dst (+)= kernel * src: terms shared with other uses, the method chosen per run of
terms (dfc/ir/convolution.py), and the method's constants and scratch buffers taken into the plan."""

from __future__ import annotations

from typing import Any

from dfc.ir.convolution import Convolution, available_methods, choose_method, estimated_cost_us, make_convolution
from dfc.ir.lower.analysis import share_key
from dfc.ir.lower.context import Lowering
from dfc.ir.ops import Buffer, Copy, Role, Ufunc, View
from dfc.ir.plan import ConvChoice


def convolve(ctx: Lowering, name: str, src: View, dst: View, accumulate: bool, terms: list, shape: tuple[int, ...], border: str, where: str, label: str, shareable: bool = True) -> list:
    """Items for dst (+)= kernel * src. A term also used elsewhere on the same source is computed into a
    shared buffer on first use and scaled from there by every later use."""
    lines: list = []
    plain = []
    acc = accumulate
    for term in terms:
        key = share_key(ctx, src, term, shape, border) if shareable else None
        known = ctx.shared_done.get(key) if key is not None else None
        if key is None or key not in ctx.shared_terms or (known is not None and not 1e-6 <= abs(term.amplitude / known[1]) <= 1e6):
            plain.append(term)  # not shared, or scaling the shared result would cost precision
            continue
        if key not in ctx.shared_done:
            n = len(ctx.shared_done)
            buf = ctx.buffer(f"sh{n}_{name}", shape, Role.SCRATCH, f"convolution shared by every use of {src}", zeroed=False)
            code = convolution(ctx, f"{name}_sh{n}", [term], shape, border, where, label)
            emitted = code.emit(src, buf, accumulate=False)
            take(ctx, emitted)
            lines.extend(emitted.lines)
            ctx.shared_done[key] = (buf.text, term.amplitude)
        else:
            ctx.convolutions.append(ConvChoice(where, label, shape, border, "shared", 0.0))
        buf_name, amplitude = ctx.shared_done[key]
        buf = View(buf_name)
        ratio = term.amplitude / amplitude
        if ratio == 1.0:
            lines.append(Ufunc("add", (dst, buf), dst) if acc else Copy(dst, buf))
        else:
            lines.extend(ctx.write(lambda out, buf=buf, ratio=ratio: Ufunc("multiply", (buf, float(ratio)), out), dst, "add" if acc else "write", shape))
        acc = True
    for i, run in enumerate(method_runs(ctx, plain, shape, border)):
        code = convolution(ctx, name if i == 0 else f"{name}_{i}", run, shape, border, where, label)
        emitted = code.emit(src, dst, accumulate=acc)
        take(ctx, emitted)
        lines.extend(emitted.lines)
        acc = True
    return lines


def method_runs(ctx: Lowering, terms: list, shape: tuple[int, ...], border: str) -> list[list]:
    """A plan with ``taps`` on offer picks a method per term of a sum of kernels (a DoG's narrow Gauss tap by
    tap, its wide one banded); each term adds into the output in turn either way, so the sum's order is unchanged."""
    taps = ctx.options.taps
    if not terms or not taps or ctx.options.convolution or len(terms) == 1:
        return [terms] if terms else []
    runs: list[list] = []
    last = None
    for term in terms:
        method = choose_method([term], shape, border, ctx.batch, ctx.dtype, taps)
        if method != last:  # terms of one method stay together (an FFT transforms their sum once)
            runs.append([])
        runs[-1].append(term)
        last = method
    return runs


def convolution(ctx: Lowering, name: str, terms: list, shape: tuple[int, ...], border: str, where: str, label: str) -> Convolution:
    forced = ctx.options.convolution
    taps = ctx.options.taps
    options = available_methods(terms, shape, border, taps or forced == "taps")
    method = forced if forced in options else choose_method(terms, shape, border, ctx.batch, ctx.dtype, taps)
    ctx.convolutions.append(ConvChoice(where, label, shape, border, method, estimated_cost_us(method, terms, shape, ctx.batch, ctx.dtype, border)))
    return make_convolution(method, name, terms, shape, border, ctx.batch, ctx.dtype)


def take(ctx: Lowering, emitted: Any) -> None:
    for name, value in emitted.constants.items():
        assert name not in ctx.constants, f"constant `{name}` emitted twice"  # names must be unique per use
        ctx.constants[name] = value
    for name, (shape, zeroed) in emitted.scratch.items():
        if name not in ctx.layout.buffers:
            ctx.layout.buffers[name] = Buffer(tuple(shape), Role.SCRATCH, "", zeroed)
