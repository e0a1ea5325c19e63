"""Lowering the fields (stacked by shape, dfc/ir/layout.py): their outputs f(u), zero flags, input sums S and
Euler updates (docs/semantics.md):

* S = h + g sum f (global inhibition) + q/sqrt(dt) xi (noise) + lateral kernel * f + every coupling (flow.py);
* u += dt/tau (-u + S), one statement per range of fields sharing a sigmoid kind, then its new f(u).
"""

from __future__ import annotations

import math
from typing import Any, Optional

import numpy as np

from dfc.ir.layout import FieldGroup
from dfc.ir.lower.context import Lowering
from dfc.ir.lower.convolve import convolve
from dfc.ir.ops import FALSE, Comment, Convolve, Copy, Fill, FlagRef, Line, MatMul, Noise, Operand, Role, SetFlag, Starts, Ufunc, View, is_lit
from dfc.ir.plan import NoiseRequest
from dfc.lang.model import kernel_label
from dfc.semantics.kernels import centre_value, kernel_terms


def sigmoid(spec: Any, src: View, dst: View, tmp: View, params: Optional[dict[str, Operand]] = None) -> list:
    """dst = f(src) for a sigmoid ``spec`` (params: per-field parameters replacing the spec's literals)."""
    p = params or {}
    kind = spec.kind
    U = Ufunc
    if kind == "abs":
        # 0.5 (1 + b x / (1 + b |x|)) written as 0.5 + 0.5 x / (1/b + |x|): one pass fewer
        theta = p.get("threshold", float(spec.threshold))
        inv = p.get("inv_beta", float(1.0 / spec.beta) if spec.beta else None)
        x = src
        lines: list = []
        if not is_lit(theta, 0.0):
            lines.append(U("subtract", (src, theta), dst))
            x = dst
        if inv is None:  # b = 0: a constant 0.5
            return [Fill(dst, 0.5)]
        lines.append(Line([U("abs", (x,), tmp), U("add", (tmp, inv), tmp), U("divide", (x, tmp), dst), U("multiply", (dst, 0.5), dst), U("add", (dst, 0.5), dst)]))
        return lines
    if kind == "exp":  # 1/(1+exp(-x)) = (1 + tanh(x/2)) / 2, which cannot overflow
        half = p.get("half_beta", float(spec.beta / 2))
        theta = p.get("threshold", float(spec.threshold))
        first = U("multiply", (src, half), dst) if is_lit(theta, 0.0) else Line([U("subtract", (src, theta), dst), U("multiply", (dst, half), dst)])
        return [first, Line([U("tanh", (dst,), dst), U("add", (dst, 1.0), dst), U("multiply", (dst, 0.5), dst)])]
    if kind == "heaviside":
        return [U("greater", (src, p.get("threshold", float(spec.threshold))), dst)]
    if kind in ("relu", "semilinear"):
        theta, beta = p.get("threshold", float(spec.threshold)), p.get("beta", float(spec.beta))
        lines = [Line([U("maximum", (src, theta), dst), U("subtract", (dst, theta), dst)]) if not is_lit(theta, 0.0) else U("maximum", (src, 0.0), dst)]
        if not is_lit(beta, 1.0):
            lines.append(U("multiply", (dst, beta), dst))
        return lines
    assert kind == "linear"
    lines = [U("multiply", (src, p.get("factor", float(spec.factor))), dst)]
    offset = p.get("offset", float(spec.offset))
    if not is_lit(offset, 0.0):
        lines.append(U("add", (dst, offset), dst))
    return lines


def euler(ctx: Lowering, group: FieldGroup, start: int, stop: int) -> Line:
    """u += dt/tau (-u + S) for fields start:stop of a stack (phase 4, just before their f(u))."""
    g = group.name
    sl = f"[:, {start}:{stop}]" if (start, stop) != (0, group.k) else ""
    c = ctx.group_params(group, start, stop, "dt_tau", [ctx.net.dt_ms / m.spec.tau for m in group.members[start:stop]])
    # the sigmoid scratch T is free here: reusing it keeps the step's memory footprint small
    S, U, T = View(f"S_{g}{sl}"), View(f"U_{g}{sl}"), View(f"T_{g}{sl}")
    return Line([Ufunc("subtract", (S, U), T), Ufunc("multiply", (T, c), T), Ufunc("add", (U, T), U)])


def lower_field_outputs(ctx: Lowering) -> None:
    """Every range's f(u) (outputs and phase 4, after its Euler update) and the zero flags of phase 1."""
    out = ctx.phase1
    for group in ctx.layout.groups:
        for kind, start, stop in group.ranges:
            members = group.members[start:stop]
            sl = f"[:, {start}:{stop}]" if (start, stop) != (0, group.k) else ""
            src, dst, tmp = View(f"U_{group.name}{sl}"), View(f"F_{group.name}{sl}"), View(f"T_{group.name}{sl}")
            specs = [m.spec.sigmoid for m in members]
            params = {}
            for attr in ("beta", "threshold", "factor", "offset"):
                if hasattr(specs[0], attr):
                    params[attr] = ctx.group_params(group, start, stop, attr, [getattr(s, attr) for s in specs])
            if kind == "abs" and specs[0].beta:  # ranges never mix zero and non-zero slopes (layout._range_key)
                params["inv_beta"] = ctx.group_params(group, start, stop, "inv_beta", [1.0 / sp.beta for sp in specs])
            if kind == "exp":
                params["half_beta"] = ctx.group_params(group, start, stop, "half_beta", [s.beta / 2 for s in specs])
            names = ", ".join(f"`{m.id}`" for m in members)
            items = sigmoid(specs[0], src, dst, tmp, params)
            ctx.outputs.append(Comment(f"{kind} sigmoid of {names}"))
            ctx.outputs.extend(items)
            ctx.phase4.append(Comment(f"fields {names}: u += dt/tau (-u + S), S = h + every input; then f(u)"))
            ctx.phase4.append(euler(ctx, group, start, stop))
            ctx.phase4.extend(items)
            if kind in ("heaviside", "relu", "semilinear") and group.shape:
                for m in members:
                    flag = f"nz_{ctx.ident(m)}"
                    out.append(Line([SetFlag(flag, View(f"f_{ctx.ident(m)}"))], f"`{m.id}` has output above threshold"))
                    ctx.flags[(m.id, "sigmoid")] = FlagRef(flag)


def lower_group_inputs(ctx: Lowering, group: FieldGroup) -> None:
    """S = h + self-excitation or global inhibition, plus noise; then lateral interaction and couplings add
    into S: the resting level starts the sum, so the Euler update is u += dt/tau (S - u)."""
    out = ctx.phase2
    nd = len(group.shape)
    g = group.name
    S, F = View(f"S_{g}"), View(f"F_{g}")
    gis = [m.spec.global_inhibition for m in group.members]
    levels = [m.spec.resting_level for m in group.members]
    if nd == 0:
        h = ctx.group_params(group, 0, group.k, "h", levels)
        selfs = []
        for m in group.members:
            c = sum(centre_value(kernel_terms(k, (), m.spec.border), m.spec.border) for k in m.spec.lateral)
            selfs.append(c + m.spec.global_inhibition)
        if any(selfs):
            coef = ctx.group_params(group, 0, group.k, "self", selfs)
            out.append(Comment(f"nodes {', '.join(m.id for m in group.members)}: h + self-excitation (kernel centre) + global inhibition"))
            out.append(Line([Ufunc("multiply", (F, coef), S), Ufunc("add", (S, h), S)]))
        else:
            out.append(Comment(f"nodes {', '.join(m.id for m in group.members)}: resting level h"))
            out.append(Copy(S, h))
        noisy = [(j, m) for j, m in enumerate(group.members) if m.spec.noise.strength > 0]
        if noisy and len(noisy) == group.k and all(m.spec.noise.kernel is None for m in group.members):
            members = tuple((m.id, m.spec.noise.strength / math.sqrt(ctx.net.dt_ms)) for _, m in noisy)
            ctx.noise.append(NoiseRequest(f"noise_{g}", "", (), 0.0, members))
            out.append(Line([Noise(f"noise_{g}", S)], f"nodes {', '.join(m.id for m in group.members)}: noise q/sqrt(dt) * xi (x dt/tau below)"))
            return
        for m in group.members:
            lower_noise(ctx, m, out)
        return
    if any(gis):
        gsum = ctx.buffer(f"G_{g}", (group.k,), Role.SCRATCH, "h + g * sum of each field's output", zeroed=False)
        coef = ctx.flat_params(ctx.group_params(group, 0, group.k, "global", gis), group)
        h = ctx.group_params(group, 0, group.k, "h", levels)
        hk = ctx.flat_params(h, group)
        cells = int(np.prod(group.shape))
        ones = ctx.const(f"ones_{g}", np.ones((cells, 1)))
        ctx.bind_views.append((f"Fr_{g}", View(f"F_{g}.reshape({ctx.batch}, {group.k}, {cells})")))
        out.append(Comment(f"h + global inhibition g * sum of f over all cells, for {', '.join(m.id for m in group.members)}"))
        out.append(Line([MatMul(View(f"Fr_{g}"), ones, gsum["..., None"]), Ufunc("multiply", (gsum, coef), gsum), Ufunc("add", (gsum, hk), gsum)]))
        starts: list[Operand] = [gsum[f":, {j}{', None' * nd}"] for j in range(group.k)]
        whole: Optional[Operand] = gsum["..., " + ", ".join(["None"] * nd)]
    else:
        out.append(Comment(f"resting level h of {', '.join(m.id for m in group.members)}"))
        starts = [float(level) for level in levels]
        known = set(ctx.constants)
        whole = ctx.group_params(group, 0, group.k, "h", levels)
    only_joined = tuple(n for n in ctx.constants if n not in known) if not any(gis) else ()
    noise: list[list] = []
    for m in group.members:
        noise.append([])
        lower_noise(ctx, m, noise[-1])
    joined = [Copy(S, whole)] + [it for items in noise for it in items]
    # field by field, so that each field's start and noise are one pass of a fused loop
    split = [it for m, start, items in zip(group.members, starts, noise) for it in [Copy(View(f"s_{ctx.ident(m)}"), start), *items]]
    out.append(Starts(joined, split, only_joined))
    for m in group.members:
        ident = ctx.ident(m)
        terms = [t for k in m.spec.lateral for t in kernel_terms(k, m.shape, m.spec.border)]
        if terms:
            label = " + ".join(kernel_label(k) for k in m.spec.lateral)
            lines = convolve(ctx, f"lat_{ident}", View(f"f_{ident}"), View(f"s_{ident}"), True, terms, m.shape, m.spec.border, f"lateral of {m.id}", label)
            out.append(Comment(f"`{m.id}`: lateral interaction {label}"))
            ctx.guard(ctx.flags.get((m.id, "sigmoid")), lines, [], out)


def lower_noise(ctx: Lowering, m: Any, out: list) -> None:
    """S += q/sqrt(dt) * xi for one field or node (xi convolved with the noise kernel when it has one)."""
    q = m.spec.noise.strength
    if q <= 0:
        return
    ident = ctx.ident(m)
    scale = q / math.sqrt(ctx.net.dt_ms)
    name = f"noise_{ident}"
    ctx.noise.append(NoiseRequest(name, m.id, m.shape, scale))
    if m.spec.noise.kernel is not None:
        xi = ctx.buffer(f"xi_{ident}", m.shape, Role.SCRATCH, f"noise of {m.id}")
        terms = kernel_terms(m.spec.noise.kernel, m.shape, m.spec.border)
        out.append(Comment(f"`{m.id}`: correlated noise, q = {q:g}"))
        out.append(Line([Fill(xi, 0.0), Noise(name, xi)]))
        out.append(Convolve(View(f"s_{ident}"), xi, tuple(terms), m.shape, m.spec.border, True, f"nk_{ident}", f"noise kernel of {m.id}", kernel_label(m.spec.noise.kernel), per_term=False))
    else:
        out.append(Line([Noise(name, View(f"s_{ident}"))], f"`{m.id}`: noise q = {q:g}, q/sqrt(dt) * xi (x dt/tau below)"))


def lower_other_flags(ctx: Lowering) -> None:
    """Zero flags of the traces' states and the unconnected ports (phase 1); a gauss input of amplitude 0."""
    out = ctx.phase1
    for node in ctx.net.nodes.values():
        ident = ctx.ident(node)
        if node.kind == "memory_trace" and node.shape and ctx.consumers[node.id]:
            flag = f"nz_{ident}"
            out.append(Line([SetFlag(flag, View(f"v_{ident}"))], f"memory trace `{node.id}` is not empty"))
            ctx.flags[(node.id, "activation")] = FlagRef(flag)
        elif node.kind == "input_port" and node.shape and not node.inputs["input"]:
            flag = f"nz_{ident}"
            out.append(Line([SetFlag(flag, View(f"o_{ident}"))], f"port `{node.id}` is not zero"))
            ctx.flags[(node.id, "output")] = FlagRef(flag)
        elif node.kind == "gauss_input" and node.spec.amplitude == 0.0:
            ctx.flags[(node.id, "output")] = FALSE
