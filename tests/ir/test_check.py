"""The plan checker (dfc/ir/check.py) on broken small plans, and the lowering and every pass held to it on the
golden record's architectures."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import dfc
from dfc.ir.check import problems
from dfc.ir.ops import AnyOf, Buffer, Copy, FlagRef, Guard, Line, Noise, Role, SetFlag, Starts, Statement, Ufunc, View
from dfc.ir.plan import NoiseRequest, Plan

SOURCES = Path(__file__).resolve().parents[1] / "compiler" / "golden" / "sources"
ARCHITECTURES = sorted(SOURCES.glob("examples/*.yaml")) + [SOURCES / p for p in ("examples/paper/habituation.yaml", "examples/paper/learning_progress.yaml", "architectures/curiosity/curiosity.yaml")]
"""The golden record's architectures (tests/compiler/golden.py)."""
S, X = View("S"), View("X")


def _plan(**phases) -> Plan:
    buffers = {"S": Buffer((1, 4), Role.INPUT), "X": Buffer((1, 4), Role.SCRATCH)}
    return Plan("t", "t.yaml", 1.0, 1, np.dtype(np.float64), buffers, {"s_a": ("S", "[:, 0]")}, [("Sr", View("S.reshape(1, 2, 2)"))],
                {"M": np.ones((4, 4))}, {"o_a": "S"}, [NoiseRequest("noise_a", "a", (4,), 0.1)], {}, {}, **phases)


def test_a_well_formed_plan_has_no_problems():
    plan = _plan(flags=[Line([SetFlag("nz", X)], "x")],
                 flow=[Guard(FlagRef("nz"), [Ufunc("multiply", (View("Sr"), View("M")), S), Noise("noise_a", View("s_a"))]),
                       Statement("spec = fft(S)", (S,), (View("spec"),)), Copy(View("o_a"), View("spec"))])
    assert problems(plan) == []


def test_unknown_names_early_flags_unknown_adders_and_left_starts_are_named():
    plan = _plan(flow=[Guard(FlagRef("nz"), [Copy(S, View("gone[:, 1]"))]), Guard(AnyOf(View("lost")), []), Noise("noise_b", S),
                       Starts([Copy(S, 0.0)], [Copy(View("s_a"), 0.0)])],
                 updates=[Line([SetFlag("nz", S)])])
    found = problems(plan)
    assert len(found) == 5, found
    assert found[0].startswith("flow[0]: the guard reads the zero flag `nz` before any SetFlag sets it")
    assert found[1].startswith("flow[0].body[0]: `gone` (in Copy `gone[:, 1]`) names nothing the plan binds")
    assert found[2].startswith("flow[1]: `lost`") and "noise_b" in found[3] and found[4].startswith("flow[3]: a Starts is left")
    assert len(problems(plan, prepared=False)) == 4  # a lowered plan may hold both forms of a start


@pytest.mark.parametrize("path", ARCHITECTURES, ids=lambda p: str(p.relative_to(SOURCES)))
def test_the_lowering_and_every_pass_leave_well_formed_plans(path):
    from dfc.compiler.backend import BACKENDS
    from dfc.ir.lower import lower
    from dfc.ir.passes import drop_unused_buffers

    net = dfc.network(str(path))
    for backend in BACKENDS.values():
        plan = lower(net)
        assert problems(plan, prepared=False) == []
        for rewrite in (*backend.passes(), drop_unused_buffers):
            plan = rewrite(plan)
            assert problems(plan, prepared=False) == [], rewrite.__name__
        assert problems(plan) == []
