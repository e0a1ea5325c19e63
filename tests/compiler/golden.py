"""The golden record of the compiler's behaviour (issue 15): for every example and the curiosity architecture, the
generated NumPy step source and a 200-step float64 trace of every readable output, as SHA-256 digests.

    python tests/compiler/golden.py            # record (only before a change meant to alter behaviour)

tests/compiler/test_golden.py holds the compiler to the record. The inputs are deterministic: every 20 steps each
top-level input port gets new uniform values in [0, 1) from a generator seeded by the step index, so the
closed-loop architecture's fields and traces are driven, not left at rest.

The architectures are compiled from ``golden/sources/``: a copy of the files as they were when the record was
taken (commit dc8ee5a), so that the record holds the compiler, not the architectures, which may change.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path
from typing import Any, Optional

import numpy as np

GOLDEN = Path(__file__).resolve().parent / "golden"
SOURCES = GOLDEN / "sources"
STEPS = 200
ARCHITECTURES = sorted(str(p.relative_to(SOURCES)) for p in (SOURCES / "examples").glob("*.yaml")) + [
    "examples/paper/habituation.yaml",
    "examples/paper/learning_progress.yaml",
    "architectures/curiosity/curiosity.yaml",
]
BATCHED = {"examples/detection.yaml": 3, "architectures/curiosity/curiosity.yaml": 2}
"""Architectures also traced with a batch (seeds 1, 2, ...)."""


def key(path: str) -> str:
    return path.replace("/", "__").removesuffix(".yaml")


def outputs(stepper: Any) -> list[tuple[str, str]]:
    """Every (element, output) the compiled step computes, in a fixed order."""
    from dfc.lang.schema import OUTPUTS

    found = []
    for element in sorted(stepper.network.nodes):
        for output in OUTPUTS.get(stepper.network.nodes[element].kind, ()):
            try:
                stepper.read(element, output)
            except KeyError:
                continue
            found.append((element, output))
    return found


def trace(stepper: Any, steps: int = STEPS) -> dict[str, str]:
    """SHA-256 per output over ``steps`` steps, with the deterministic port inputs."""
    reads = outputs(stepper)
    digests = {f"{e}.{o}": hashlib.sha256() for e, o in reads}
    ports = sorted(stepper.input_ports)
    for step in range(steps):
        if step % 20 == 0 and ports:
            rng = np.random.default_rng(step)
            for port in ports:
                target = stepper.read(port, "output")
                stepper.set_input(port, rng.random(target.shape))
        stepper.step()
        for element, output in reads:
            digests[f"{element}.{output}"].update(np.ascontiguousarray(stepper.read(element, output)).tobytes())
    return {name: d.hexdigest() for name, d in digests.items()}


def portable(source: str, path: str) -> str:
    """A step source with the architecture's absolute path (its header line) replaced by ``path``."""
    return source.replace(str(SOURCES / path), path, 1)


def compiled(path: str, batch: int = 1, native: Optional[bool] = False) -> Any:
    import dfc

    return dfc.compile(str(SOURCES / path), dtype="float64", batch=batch, seed=1, noise="philox", native=native)


def record(path: str) -> dict[str, Any]:
    """The golden entry of one architecture: its NumPy source and traces (NumPy step; C step when it builds)."""
    from dfc.compiler.cbuild import NativeUnavailable

    entry: dict[str, Any] = {}
    plain = compiled(path)
    (GOLDEN / f"{key(path)}.numpy.py.txt").write_text(portable(plain.source, path))
    entry["numpy"] = trace(plain)
    try:
        native = compiled(path, native=True)
    except NativeUnavailable:
        native = None
    if native is not None:
        (GOLDEN / f"{key(path)}.native.py.txt").write_text(portable(native.generated.source, path))
        entry["native"] = trace(native)
    if path in BATCHED:
        entry[f"numpy_batch{BATCHED[path]}"] = trace(compiled(path, batch=BATCHED[path]))
    return entry


def main() -> int:
    GOLDEN.mkdir(exist_ok=True)
    record_ = {path: record(path) for path in ARCHITECTURES}
    (GOLDEN / "traces.json").write_text(json.dumps(record_, indent=1, sort_keys=True) + "\n")
    print(f"recorded {len(record_)} architectures in {GOLDEN}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
