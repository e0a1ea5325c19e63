"""Checkpoints: the complete state of a run (state buffers, port values, noise streams, step count).

A run resumed from a checkpoint is bit-identical to an uninterrupted one. The file is an ``.npz`` with
one array per state buffer and a JSON ``__meta__`` entry (noise-stream states, step index, seeds,
architecture name and hash). A checkpoint can be loaded into another compilation of the same
architecture with different parameters (the buffers must match by name and shape): that is how a
protocol changes an input mid-run.

A checkpoint is written to a temporary name and renamed, so a full disk or a kill leaves the old file
or none, never a part. Reading one checks everything before the state is touched: the zip's checksums,
each array's header against its size, numbers only (no pickles, no strings), finite values, and the
``__meta__`` keys; a damaged or foreign file is a ``CheckpointError`` naming the file and the problem.
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from pathlib import Path
from typing import Any, Mapping, Optional

import numpy as np
from numpy.lib import format as npy

from dfc.runtime.files import FileError, write_atomically

HINT = "give a file written by `dfc run --save-state`; write it again if it was damaged"


class CheckpointError(FileError):
    """A checkpoint that cannot be read, or does not fit the architecture it is loaded into."""

    def __init__(self, message: str, file: str | Path = "checkpoint", hint: str = HINT):
        super().__init__(message, file, hint)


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
    """``state`` is a stepper's ``state_dict()``; written whole or not at all (``CheckpointError``)."""
    buffers = state["buffers"] if "buffers" in state else {**{f"state:{k}": v for k, v in state["state"].items()}, **{f"port:{k}": v for k, v in state["ports"].items()}}
    info = {"noise": _encode(state["noise"]), "step_index": int(state["step_index"]), "seeds": list(state["seeds"]), "layout": "buffers" if "buffers" in state else "reference", **meta}
    arrays = {"__meta__": np.array(json.dumps(info)), **{f"b:{k}": v for k, v in buffers.items()}}
    try:
        write_atomically(Path(path), lambda stream: np.savez(stream, **arrays), "checkpoint")
    except FileError as exc:
        raise CheckpointError(exc.message, path, exc.diagnostics.items[0].hint) from None


def _read_arrays(path: Path) -> dict[str, np.ndarray]:
    """Every array of an ``.npz``, each checked (CRC, header, size) before it is read."""
    arrays: dict[str, np.ndarray] = {}
    with zipfile.ZipFile(path) as archive:
        for info in archive.infolist():
            if not info.filename.endswith(".npy"):
                raise CheckpointError(f"unexpected entry `{info.filename}`: not a checkpoint", path)
            if info.compress_type != zipfile.ZIP_STORED or info.file_size != info.compress_size:
                raise CheckpointError(f"entry `{info.filename}` is compressed or damaged: a checkpoint stores its arrays", path)
            name = info.filename[:-4]
            data = archive.read(info)  # checks the CRC-32
            arrays[name] = _parse_npy(data, name, path)
    return arrays


def _parse_npy(data: bytes, name: str, path: Path) -> np.ndarray:
    stream = io.BytesIO(data)
    version = npy.read_magic(stream)
    read_header = {(1, 0): npy.read_array_header_1_0, (2, 0): npy.read_array_header_2_0}.get(version)
    if read_header is None:
        raise CheckpointError(f"`{name}` is in .npy format {version[0]}.{version[1]}, which checkpoints do not use", path)
    shape, fortran, dtype = read_header(stream)
    if dtype.hasobject:
        raise CheckpointError(f"`{name}` holds Python objects; a checkpoint holds numbers", path)
    expected = math.prod(shape) * dtype.itemsize
    if len(data) - stream.tell() != expected:
        raise CheckpointError(f"`{name}` is cut short or damaged ({len(data) - stream.tell()} bytes of data for shape {list(shape)}, {dtype})", path)
    if not expected:
        return np.zeros(shape, dtype=dtype)
    array = np.frombuffer(data, dtype=dtype, offset=stream.tell(), count=expected // dtype.itemsize)
    return array.reshape(shape, order="F" if fortran else "C").copy()


def _meta(arrays: Mapping[str, np.ndarray], path: Path) -> dict[str, Any]:
    raw = arrays.get("__meta__")
    if raw is None:
        raise CheckpointError("no `__meta__` entry: not a dfc checkpoint", path)
    if raw.dtype.kind != "U" or raw.shape != ():
        raise CheckpointError("`__meta__` is not a text: not a dfc checkpoint", path)
    try:
        info = json.loads(str(raw))
    except (ValueError, RecursionError) as exc:
        raise CheckpointError(f"`__meta__` is not valid JSON ({exc})", path) from None
    if not isinstance(info, dict):
        raise CheckpointError("`__meta__` is not a JSON object", path)
    missing = [k for k in ("noise", "step_index", "seeds", "layout") if k not in info]
    if missing:
        raise CheckpointError(f"`__meta__` lacks {', '.join(f'`{k}`' for k in missing)}: not a complete dfc checkpoint", path)
    step = info["step_index"]
    if not isinstance(step, int) or isinstance(step, bool) or not 0 <= step < 2**62:
        raise CheckpointError(f"`step_index` is {step!r}, not a step count", path)
    seeds = info["seeds"]
    if not isinstance(seeds, list) or not seeds or not all(isinstance(s, int) and not isinstance(s, bool) and 0 <= s < 2**63 for s in seeds):
        raise CheckpointError(f"`seeds` is {str(seeds)[:80]}, not a list of seeds", path)
    if info["layout"] not in ("buffers", "reference"):
        raise CheckpointError(f"`layout` is {str(info['layout'])[:40]!r}, not `buffers` or `reference`", path)
    return info


def _buffers(arrays: Mapping[str, np.ndarray], path: Path) -> dict[str, np.ndarray]:
    buffers = {}
    for key, value in arrays.items():
        if key == "__meta__":
            continue
        if not key.startswith("b:"):
            raise CheckpointError(f"unexpected entry `{key}`: not a dfc checkpoint", path)
        if value.dtype.kind not in "biuf":
            raise CheckpointError(f"buffer `{key[2:]}` holds {value.dtype} values; a checkpoint holds numbers", path)
        if value.dtype.kind == "f" and not np.isfinite(value).all():
            raise CheckpointError(f"buffer `{key[2:]}` holds NaN or infinite values: the run it was saved from had diverged, or the file is damaged", path)
        buffers[key[2:]] = value
    return buffers


def load_checkpoint(path: str | Path) -> tuple[dict[str, Any], dict[str, Any]]:
    """(state for ``load_state_dict``, meta); ``CheckpointError`` if the file is not a whole checkpoint."""
    path = Path(path)
    try:
        if path.is_dir():
            raise CheckpointError("this is a directory, not a checkpoint", path)
        arrays = _read_arrays(path)
    except CheckpointError:
        raise
    except FileNotFoundError:
        raise CheckpointError("no such file", path, "give the file `dfc run --save-state FILE` wrote") from None
    except (zipfile.BadZipFile, EOFError) as exc:
        reason = "an empty file" if path.stat().st_size == 0 else f"not an intact .npz ({exc})"
        raise CheckpointError(f"{reason}: the checkpoint is cut short, damaged, or not a checkpoint", path) from None
    except Exception as exc:  # noqa: BLE001 - whatever the zip or npy parser says about foreign bytes
        raise CheckpointError(f"damaged, or not a checkpoint ({type(exc).__name__}: {str(exc)[:200]})", path) from None
    info = _meta(arrays, path)
    buffers = _buffers(arrays, path)
    try:
        noise = _decode(info.pop("noise"))
    except (TypeError, ValueError, KeyError, RecursionError) as exc:
        raise CheckpointError(f"the noise state is damaged ({type(exc).__name__}: {str(exc)[:120]})", path) from None
    common = {"noise": noise, "step_index": info.pop("step_index"), "seeds": info.pop("seeds")}
    if info.pop("layout") == "buffers":
        return {"buffers": buffers, **common}, info
    state = {k[6:]: v for k, v in buffers.items() if k.startswith("state:")}
    ports = {k[5:]: v for k, v in buffers.items() if k.startswith("port:")}
    return {"state": state, "ports": ports, **common}, info


def check_compatible(saved: Mapping[str, Any], current: Mapping[str, Any], file: Optional[str | Path] = None) -> None:
    """Every saved buffer must exist with the same shape and a dtype that casts to the current one
    (raises CheckpointError naming the first misfit)."""
    where = file if file is not None else "checkpoint"
    hint = "a checkpoint fits the architecture (and stepper) that wrote it, parameters aside"
    key = "buffers" if "buffers" in saved else "state"
    if key not in current:
        raise CheckpointError("the checkpoint was written by a different stepper (compiled vs reference)", where, hint)
    groups = [key] + (["ports"] if key == "state" else [])
    for group in groups:
        for name, value in saved[group].items():
            if name not in current[group]:
                raise CheckpointError(f"the checkpoint has `{name}`, which this architecture does not have", where, hint)
            here = current[group][name]
            if here.shape != value.shape:
                raise CheckpointError(f"`{name}` has shape {value.shape} in the checkpoint but {here.shape} here", where, hint)
            if not np.can_cast(value.dtype, here.dtype, "same_kind"):
                raise CheckpointError(f"`{name}` holds {value.dtype} in the checkpoint but {here.dtype} here", where, hint)
    missing = set(current[key]) - set(saved[key])
    if missing:
        raise CheckpointError(f"the checkpoint lacks {', '.join(sorted(missing)[:5])}", where, hint)
