"""Phase 3 of the step: the explicit Euler update of every state, written as NumPy source (docs/semantics.md).

* fields, one statement per stack range (emitted in phase 4, each range just before its new f(u)):
      u += dt/tau (-u + S),  S = h + every input (built in phase 2);
* memory trace (gate a, sigmoid f of its input s):
      v += a dt [(s - v) f(s) / tau_build - v (1 - f(s)) / tau_decay]  (the paper's Eq. of the memory trace);
* slow boost (inputs active a, threshold thr):
      v += dt [a (a - v) a / tau_build - thr v (1 - a) / tau_decay];
* iterative boost: 0 unless ready; += rate dt per step up to its limit; held while stopped;
* Hebbian weights (pre, post, reward gate r):   W += -eta r pre (W - post) dt.

Work whose inputs are exactly zero is skipped by a runtime guard, which never changes the result.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dfc.compiler.layout import FieldGroup
from dfc.compiler.literals import _bcast, _lit
from dfc.graph.network import Node

if TYPE_CHECKING:
    from dfc.compiler.codegen import Codegen

    _Base = Codegen
else:
    _Base = object


def hebbian_sizes(node: Node) -> tuple[tuple[int, ...], tuple[int, ...], int, int]:
    """A Hebbian element's pre and post shapes and their cell counts (W is stored as n x p)."""
    pre, post = tuple(node.spec.pre_shape), tuple(node.spec.post_shape)
    return pre, post, int(np.prod(pre)) if pre else 1, int(np.prod(post)) if post else 1


class EulerUpdates(_Base):
    """The phase-3 half of ``Codegen``: its methods append to ``self.phase3``."""

    def _euler(self, group: FieldGroup, start: int, stop: int) -> str:
        """u += dt/tau (-u + S) for fields start:stop of a stack (phase 4, just before their f(u))."""
        g = group.name
        sl = f"[:, {start}:{stop}]" if (start, stop) != (0, group.k) else ""
        c = self._group_params(group, start, stop, "dt_tau", [self.net.dt_ms / m.spec.tau for m in group.members[start:stop]])
        # the sigmoid scratch T is free here: reusing it keeps the step's memory footprint small
        S, U, T = f"S_{g}{sl}", f"U_{g}{sl}", f"T_{g}{sl}"
        return f"np.subtract({S}, {U}, out={T}); np.multiply({T}, {c}, out={T}); np.add({U}, {T}, out={U})"

    def _emit_phase3(self) -> None:
        for node in self.net.nodes.values():
            if node.kind == "memory_trace":
                self._emit_trace(node)
            elif node.kind == "slow_boost":
                self._emit_slow_boost(node)
            elif node.kind == "iterative_boost":
                self._emit_iterative_boost(node)
            elif node.kind == "hebbian":
                self._emit_hebbian_update(node)

    def _state(self, node: Node, shape: tuple[int, ...]) -> str:
        ident = self.ident(node)
        name = self.buffer(f"v_{ident}", shape, "state", f"state of {node.id}")
        return name

    def _emit_trace(self, node: Node) -> None:
        spec = node.spec
        ident = self.ident(node)
        v = self._state(node, node.shape)
        s = self.slot_value(node, "input")
        if s is None:
            s = self.buffer(f"zero_{ident}", node.shape, "scratch", "unconnected input")
        nd = len(node.shape)
        sg = self.buffer(f"sg_{ident}", node.shape, "scratch", zeroed=False)
        d = self.buffer(f"d_{ident}", node.shape, "scratch", zeroed=False)
        t = self.buffer(f"t_{ident}", node.shape, "scratch", zeroed=False)
        dt = self.net.dt_ms
        target = sg if spec.build_target == "sigmoid" else s
        cb, cd = dt / spec.tau_build, dt / spec.tau_decay
        # v + a dt [(s - v) f / tau_build - v (1 - f) / tau_decay] = v + a [f (cb s - (cb - cd) v) - cd v]
        body = self._sigmoid(spec.sigmoid, s, sg, t)
        body.append(f"np.multiply({target}, {_lit(cb)}, out={d})")
        if cb != cd:
            body.append(f"np.multiply({v}, {_lit(cb - cd)}, out={t}); np.subtract({d}, {t}, out={d})")
        body.append(f"np.multiply({d}, {sg}, out={d})")
        gate = self.slot_value(node, "gate")
        guard = None
        if gate is None:
            body.append(f"np.multiply({v}, {_lit(1.0 - cd)}, out={v}); np.add({v}, {d}, out={v})")
        else:
            gate_nd = len(self._slot_shape(node, "gate"))
            g = gate + (_bcast(nd) if gate_nd == 0 and nd else "")
            if spec.gate_threshold is not None:
                open_ = self.buffer(f"go_{ident}", self._slot_shape(node, "gate"), "scratch", zeroed=False, boolean=True)
                eff = self.buffer(f"ge_{ident}", self._slot_shape(node, "gate"), "scratch", zeroed=False)
                self.phase3.append(f"np.greater({gate}, {_lit(spec.gate_threshold)}, out={open_}); np.multiply({gate}, {open_}, out={eff})")
                g = eff + (_bcast(nd) if gate_nd == 0 and nd else "")
                guard = f"{open_}.any()"
            else:
                guard = f"{gate}.any()"
            body.append(f"np.multiply({v}, {_lit(cd)}, out={t}); np.subtract({d}, {t}, out={d}); np.multiply({d}, {g}, out={d}); np.add({v}, {d}, out={v})")
        if nd and spec.build_target == "input":
            # s = v = 0 exactly leaves v at 0 (every term is a product with s or v): skip the work
            empty = f"({s}.any() or {self.flags.get((node.id, 'activation')) or v + '.any()'})"
            guard = empty if guard is None else f"{guard} and {empty}"
        label = f"memory trace `{node.id}`: v += a dt [(s - v) f(s) / tau_build - v (1 - f(s)) / tau_decay]"
        self.phase3.append(f"# {label}")
        self._guard(guard, body, [], self.phase3)

    def _emit_slow_boost(self, node: Node) -> None:
        spec = node.spec
        ident = self.ident(node)
        v = self._state(node, node.shape)
        a = self.slot_value(node, "active") or "0.0"
        th = self.slot_value(node, "threshold") or "0.0"
        d = self.buffer(f"d_{ident}", node.shape, "scratch", zeroed=False)
        t = self.buffer(f"t_{ident}", node.shape, "scratch", zeroed=False)
        dt = self.net.dt_ms
        self.phase3.append(f"# slow boost `{node.id}`: dv = a [(a - v) a / tau_build] + thr [-v (1 - a) / tau_decay] dt")
        self.phase3.append(f"np.subtract({a}, {v}, out={d}); np.multiply({d}, {a}, out={d}); np.multiply({d}, {a}, out={d}); np.multiply({d}, {_lit(dt / spec.tau_build)}, out={d})")
        self.phase3.append(f"np.subtract(1.0, {a}, out={t}); np.multiply({t}, {v}, out={t}); np.multiply({t}, {th}, out={t}); np.multiply({t}, {_lit(dt / spec.tau_decay)}, out={t})")
        self.phase3.append(f"np.subtract({d}, {t}, out={d}); np.add({v}, {d}, out={v})")

    def _emit_iterative_boost(self, node: Node) -> None:
        spec = node.spec
        ident = self.ident(node)
        v = self._state(node, node.shape)
        ready = self.slot_value(node, "ready")
        stop = self.slot_value(node, "stop")
        on = self.buffer(f"rd_{ident}", node.shape, "scratch", zeroed=False)
        hold = self.buffer(f"hd_{ident}", node.shape, "scratch", zeroed=False, boolean=True)
        t = self.buffer(f"t_{ident}", node.shape, "scratch", zeroed=False)
        inc = spec.rate * self.net.dt_ms
        self.phase3.append(f"# boost ramp `{node.id}`: 0 unless ready; += {inc:g} per step up to {spec.limit:g}; held while stopped")
        if ready is None:
            self.phase3.append(f"{v}.fill(0.0)")
            return
        self.phase3.append(f"np.greater({ready}, {_lit(spec.ready_threshold)}, out={on})")
        self.phase3.append(f"np.add({v}, {_lit(inc)}, out={t}); np.minimum({t}, {_lit(spec.limit)}, out={t})")
        if stop is not None:
            self.phase3.append(f"np.greater({stop}, {_lit(spec.stop_threshold)}, out={hold}); np.copyto({t}, {v}, where={hold})")
        self.phase3.append(f"np.multiply({t}, {on}, out={v})")

    def _emit_hebbian_update(self, node: Node) -> None:
        ident = self.ident(node)
        _, _, n, p = hebbian_sizes(node)
        pre_in, post_in, gate = self.slot_value(node, "pre"), self.slot_value(node, "post"), self.slot_value(node, "gate")
        if pre_in is None:
            return
        B = self.batch
        hc = self.buffer(f"hc_{ident}", (n,), "scratch", zeroed=False)
        tw = self.buffer(f"TW_{ident}", (n, p), "scratch", zeroed=False)
        self.bind_views.append((f"hpre_{ident}", f"{pre_in}.reshape({B}, {n})"))
        post_row = f"hpost_{ident}"
        if post_in is not None:
            self.bind_views.append((post_row, f"{post_in}.reshape({B}, 1, {p})"))
        factor = -node.spec.learning_rate * self.net.dt_ms
        out = self.phase3
        out.append(f"# Hebbian `{node.id}`: dW = -eta r pre (W - post) dt")
        gate_expr = f"np.multiply(hpre_{ident}, {gate}[:, None], out={hc})" if gate else f"np.copyto({hc}, hpre_{ident})"
        out.append(gate_expr)
        body = [f"np.multiply({hc}, {_lit(factor)}, out={hc})"]
        if post_in is not None:
            body.append(f"np.subtract(Wf_{ident}, {post_row}, out={tw})")
        else:
            body.append(f"np.copyto({tw}, Wf_{ident})")
        body.append(f"np.multiply({tw}, {hc}[:, :, None], out={tw}); np.add(Wf_{ident}, {tw}, out=Wf_{ident})")
        if node.id in self.row_bounds:  # the readout multiplies only the rows that were ever changed
            mask = self.buffer(f"hm_{ident}", (n,), "scratch", zeroed=False, boolean=True)
            any_row = self.buffer(f"ha_{ident}", (n,), "scratch", zeroed=False, boolean=True)
            body.append(f"_raise_row_bound({self.row_bounds[node.id][0]}, {hc}, {mask}, {any_row})")
        self._guard(f"{hc}.any()", body, [], out)
