"""Phase 3 of the step: the explicit Euler update of every state other than the fields' (docs/semantics.md).

* memory trace (gate a, sigmoid f of its input s):
      v += a dt [(s - v) f(s) / tau_build - v (1 - f(s)) / tau_decay]  (the paper's Eq. of the memory trace);
* slow boost (inputs active a, threshold thr):
      v += dt [a (a - v) a / tau_build - thr v (1 - a) / tau_decay];
* iterative boost: 0 unless ready; += rate dt per step up to its limit; held while stopped;
* Hebbian weights (pre, post, reward gate r):   W += -eta r pre (W - post) dt.

(The fields' u += dt/tau (-u + S) is in fields.py.) Work whose inputs are exactly zero is skipped by a runtime
guard, which never changes the result.
"""

from __future__ import annotations

from dfc.graph.network import Node
from dfc.ir.lower.context import Lowering
from dfc.ir.lower.fields import sigmoid
from dfc.ir.lower.registry import UPDATE, register
from dfc.ir.lower.sources import hebbian_sizes
from dfc.ir.ops import Add, AnyOf, BoolOp, Comment, Copy, Fill, Line, RaiseRowBound, Role, Ufunc, View, bcast


def lower_updates(ctx: Lowering) -> None:
    for node in ctx.net.nodes.values():
        if node.kind in UPDATE:
            UPDATE[node.kind](ctx, node)


def _state(ctx: Lowering, node: Node, shape: tuple[int, ...]) -> View:
    return ctx.buffer(f"v_{ctx.ident(node)}", shape, Role.STATE, f"state of {node.id}")


@register("memory_trace", "update")
def lower_trace(ctx: Lowering, node: Node) -> None:
    spec = node.spec
    ident = ctx.ident(node)
    v = _state(ctx, node, node.shape)
    s = ctx.slot_value(node, "input")
    if s is None:
        s = ctx.buffer(f"zero_{ident}", node.shape, Role.SCRATCH, "unconnected input")
    nd = len(node.shape)
    sg = ctx.buffer(f"sg_{ident}", node.shape, Role.SCRATCH, zeroed=False)
    d = ctx.buffer(f"d_{ident}", node.shape, Role.SCRATCH, zeroed=False)
    t = ctx.buffer(f"t_{ident}", node.shape, Role.SCRATCH, zeroed=False)
    dt = ctx.net.dt_ms
    target = sg if spec.build_target == "sigmoid" else s
    cb, cd = dt / spec.tau_build, dt / spec.tau_decay
    U = Ufunc
    # v + a dt [(s - v) f / tau_build - v (1 - f) / tau_decay] = v + a [f (cb s - (cb - cd) v) - cd v]
    body = sigmoid(spec.sigmoid, s, sg, t)
    body.append(U("multiply", (target, float(cb)), d))
    if cb != cd:
        body.append(Line([U("multiply", (v, float(cb - cd)), t), U("subtract", (d, t), d)]))
    body.append(U("multiply", (d, sg), d))
    gate = ctx.slot_value(node, "gate")
    guard = None
    if gate is None:
        body.append(Line([U("multiply", (v, float(1.0 - cd)), v), Add(v, d)]))
    else:
        gate_shape = ctx.slot_shape(node, "gate")
        g = gate.suffix(bcast(nd) if not gate_shape and nd else "")
        if spec.gate_threshold is not None:
            open_ = ctx.buffer(f"go_{ident}", gate_shape, Role.SCRATCH, zeroed=False, boolean=True)
            eff = ctx.buffer(f"ge_{ident}", gate_shape, Role.SCRATCH, zeroed=False)
            ctx.phase3.append(Line([U("greater", (gate, float(spec.gate_threshold)), open_), U("multiply", (gate, open_), eff)]))
            g = eff.suffix(bcast(nd) if not gate_shape and nd else "")
            guard = AnyOf(open_)
        else:
            guard = AnyOf(gate)
        body.append(Line([U("multiply", (v, float(cd)), t), U("subtract", (d, t), d), U("multiply", (d, g), d), Add(v, d)]))
    if nd and spec.build_target == "input":
        # s = v = 0 exactly leaves v at 0 (every term is a product with s or v): skip the work
        empty = BoolOp("or", (AnyOf(s), ctx.flags.get((node.id, "activation")) or AnyOf(v)), wrap_each=False, wrap=True)
        guard = empty if guard is None else BoolOp("and", (guard, empty), wrap_each=False)
    ctx.phase3.append(Comment(f"memory trace `{node.id}`: v += a dt [(s - v) f(s) / tau_build - v (1 - f(s)) / tau_decay]"))
    ctx.guard(guard, body, [], ctx.phase3)


@register("slow_boost", "update")
def lower_slow_boost(ctx: Lowering, node: Node) -> None:
    spec = node.spec
    ident = ctx.ident(node)
    v = _state(ctx, node, node.shape)
    a = ctx.slot_value(node, "active") or 0.0
    th = ctx.slot_value(node, "threshold") or 0.0
    d = ctx.buffer(f"d_{ident}", node.shape, Role.SCRATCH, zeroed=False)
    t = ctx.buffer(f"t_{ident}", node.shape, Role.SCRATCH, zeroed=False)
    dt = ctx.net.dt_ms
    U = Ufunc
    out = ctx.phase3
    out.append(Comment(f"slow boost `{node.id}`: dv = a [(a - v) a / tau_build] + thr [-v (1 - a) / tau_decay] dt"))
    out.append(Line([U("subtract", (a, v), d), U("multiply", (d, a), d), U("multiply", (d, a), d), U("multiply", (d, float(dt / spec.tau_build)), d)]))
    out.append(Line([U("subtract", (1.0, a), t), U("multiply", (t, v), t), U("multiply", (t, th), t), U("multiply", (t, float(dt / spec.tau_decay)), t)]))
    out.append(Line([U("subtract", (d, t), d), Add(v, d)]))


@register("iterative_boost", "update")
def lower_iterative_boost(ctx: Lowering, node: Node) -> None:
    spec = node.spec
    ident = ctx.ident(node)
    v = _state(ctx, node, node.shape)
    ready = ctx.slot_value(node, "ready")
    stop = ctx.slot_value(node, "stop")
    on = ctx.buffer(f"rd_{ident}", node.shape, Role.SCRATCH, zeroed=False)
    hold = ctx.buffer(f"hd_{ident}", node.shape, Role.SCRATCH, zeroed=False, boolean=True)
    t = ctx.buffer(f"t_{ident}", node.shape, Role.SCRATCH, zeroed=False)
    inc = spec.rate * ctx.net.dt_ms
    out = ctx.phase3
    out.append(Comment(f"boost ramp `{node.id}`: 0 unless ready; += {inc:g} per step up to {spec.limit:g}; held while stopped"))
    if ready is None:
        out.append(Fill(v, 0.0))
        return
    out.append(Ufunc("greater", (ready, float(spec.ready_threshold)), on))
    out.append(Line([Ufunc("add", (v, float(inc)), t), Ufunc("minimum", (t, float(spec.limit)), t)]))
    if stop is not None:
        out.append(Line([Ufunc("greater", (stop, float(spec.stop_threshold)), hold), Copy(t, v, hold)]))
    out.append(Ufunc("multiply", (t, on), v))


@register("hebbian", "update")
def lower_hebbian_update(ctx: Lowering, node: Node) -> None:
    ident = ctx.ident(node)
    _, _, n, p = hebbian_sizes(node)
    pre_in, post_in, gate = ctx.slot_value(node, "pre"), ctx.slot_value(node, "post"), ctx.slot_value(node, "gate")
    if pre_in is None:
        return
    B = ctx.batch
    hc = ctx.buffer(f"hc_{ident}", (n,), Role.SCRATCH, zeroed=False)
    tw = ctx.buffer(f"TW_{ident}", (n, p), Role.SCRATCH, zeroed=False)
    ctx.bind_views.append((f"hpre_{ident}", pre_in.suffix(f".reshape({B}, {n})")))
    hpre, Wf = View(f"hpre_{ident}"), View(f"Wf_{ident}")
    post_row = View(f"hpost_{ident}")
    if post_in is not None:
        ctx.bind_views.append((post_row.text, post_in.suffix(f".reshape({B}, 1, {p})")))
    factor = -node.spec.learning_rate * ctx.net.dt_ms
    out = ctx.phase3
    out.append(Comment(f"Hebbian `{node.id}`: dW = -eta r pre (W - post) dt"))
    out.append(Ufunc("multiply", (hpre, gate[":, None"]), hc) if gate is not None else Copy(hc, hpre))
    body: list = [Ufunc("multiply", (hc, float(factor)), hc)]
    body.append(Ufunc("subtract", (Wf, post_row), tw) if post_in is not None else Copy(tw, Wf))
    body.append(Line([Ufunc("multiply", (tw, hc[":, :, None"]), tw), Add(Wf, tw)]))
    if node.id in ctx.row_bounds:  # the readout multiplies only the rows that were ever changed
        mask = ctx.buffer(f"hm_{ident}", (n,), Role.SCRATCH, zeroed=False, boolean=True)
        any_row = ctx.buffer(f"ha_{ident}", (n,), Role.SCRATCH, zeroed=False, boolean=True)
        body.append(RaiseRowBound(View(ctx.row_bounds[node.id][0]), hc, mask, any_row))
    ctx.guard(AnyOf(hc), body, [], out)
