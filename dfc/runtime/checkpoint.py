"""Checkpoints: the complete state of a run (state buffers, port values, noise streams, step count).

A run resumed from a checkpoint is bit-identical to an uninterrupted one. The file is an ``.npz`` with
one array per state buffer and a JSON ``__meta__`` entry (noise-stream states, step index, seeds,
architecture name and hash). A checkpoint can be loaded into another compilation of the same
architecture with different parameters (the buffers must match by name and shape): that is how a
protocol changes an input mid-run.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Mapping

import numpy as np


class CheckpointError(ValueError):
    """A checkpoint that does not fit the architecture it is loaded into."""


def _encode(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return {"__array__": value.tolist(), "dtype": value.dtype.name}
    if isinstance(value, dict):
        return {k: _encode(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_encode(v) for v in value]
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def _decode(value: Any) -> Any:
    if isinstance(value, dict):
        if "__array__" in value:
            return np.asarray(value["__array__"], dtype=value["dtype"])
        return {k: _decode(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_decode(v) for v in value]
    return value


def save_checkpoint(path: str | Path, state: Mapping[str, Any], meta: Mapping[str, Any]) -> None:
    """``state`` is a stepper's ``state_dict()``."""
    buffers = state["buffers"] if "buffers" in state else {**{f"state:{k}": v for k, v in state["state"].items()}, **{f"port:{k}": v for k, v in state["ports"].items()}}
    info = {"noise": _encode(state["noise"]), "step_index": int(state["step_index"]), "seeds": list(state["seeds"]), "layout": "buffers" if "buffers" in state else "reference", **meta}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as fh:
        np.savez(fh, __meta__=np.array(json.dumps(info)), **{f"b:{k}": v for k, v in buffers.items()})


def load_checkpoint(path: str | Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """(state for ``load_state_dict``, meta)."""
    try:
        with np.load(path, allow_pickle=False) as data:
            info = json.loads(str(data["__meta__"]))
            buffers = {k[2:]: data[k] for k in data.files if k.startswith("b:")}
    except (OSError, ValueError, KeyError) as exc:
        raise CheckpointError(f"cannot read checkpoint {path}: {exc}") from None
    common = {"noise": _decode(info.pop("noise")), "step_index": info.pop("step_index"), "seeds": info.pop("seeds")}
    if info.pop("layout") == "buffers":
        return {"buffers": buffers, **common}, info
    state = {k[6:]: v for k, v in buffers.items() if k.startswith("state:")}
    ports = {k[5:]: v for k, v in buffers.items() if k.startswith("port:")}
    return {"state": state, "ports": ports, **common}, info


def check_compatible(saved: Mapping[str, Any], current: Mapping[str, Any]) -> None:
    """Every saved buffer must exist with the same shape (raises CheckpointError naming the first misfit)."""
    key = "buffers" if "buffers" in saved else "state"
    if key not in current:
        raise CheckpointError("the checkpoint was written by a different stepper (compiled vs reference)")
    for name, value in saved[key].items():
        if name not in current[key]:
            raise CheckpointError(f"the checkpoint has `{name}`, which this architecture does not have")
        if current[key][name].shape != value.shape:
            raise CheckpointError(f"`{name}` has shape {value.shape} in the checkpoint but {current[key][name].shape} here")
    missing = set(current[key]) - set(saved[key])
    if missing:
        raise CheckpointError(f"the checkpoint lacks {', '.join(sorted(missing)[:5])}")
