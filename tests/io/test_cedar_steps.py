"""``dfc import-cedar``: Cedar steps beyond mid.json's classes, each imported and run.

* A NeuralField saved with ``"activation as output": "true"`` offers its activation u: a coupling from
  it reads u (not f(u)), held to a NumPy integration of the two fields.
"""

from __future__ import annotations

import numpy as np

import dfc
from dfc.io.cedar import import_cedar
from test_cedar import conn, encode, gauss_kernel, neural_field, sig, transfer


def _activation_as_output(value: str) -> list:
    source = neural_field("u", [], 20, -1, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3], 5)])
    source[1][1] = ("activation as output", value)
    return [
        ("meta", [("format", "1")]),
        ("steps", [
            source,
            ("cedar.processing.sources.Boost", [("name", "b"), ("strength", "3"), ("active", "true"), ("deactivate on reset", "false")]),
            ("cedar.processing.StaticGain", [("name", "g"), ("gain factor", "0.5")]),
            neural_field("v", [], 40, -2, sig("ExpSigmoid", 4), 0, [gauss_kernel(0, [3], 5)]),
        ]),
        ("triggers", [("cedar.processing.LoopedTrigger", [("name", "t"), ("step size", "0.01 s"), ("loop mode", "fake deltaT"), ("fake Euler step size", "0.01 s"), ("listeners", ["u", "v"])])]),
        ("connections", [conn("b.boost", "u.input"), conn("u.activation", "g.input"), conn("g.output", "v.input")]),
    ]


def test_activation_as_output_couples_the_activation(tmp_path):
    source = tmp_path / "act.json"
    source.write_text(encode(_activation_as_output("true")))
    report = import_cedar(source, tmp_path / "out")
    assert {r.cedar: r.kind for r in report.rows}["u"] == "field"
    assert "output: activation" in (tmp_path / "out" / "main.yaml").read_text()
    compiled = dfc.compile(dfc.load(tmp_path / "out" / "main.yaml"))
    u, v, dt = -1.0, -2.0, 10.0
    for _ in range(200):
        compiled.step()
        u, v = u + dt / 20 * (-u - 1 + 3), v + dt / 40 * (-v - 2 + 0.5 * u)
    assert abs(compiled.read("u", "activation")[0] - u) < 1e-9 and abs(compiled.read("v", "activation")[0] - v) < 1e-9
    # v settles at -2 + 0.5·u = -1 with u = 2; reading f(u) ≈ 1 instead it would settle at -1.5
    assert abs(v + 1) < 1e-3 and abs(float(transfer("ExpSigmoid", np.array(2.0), 4)) - 1) < 1e-3
