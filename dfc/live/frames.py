"""What the live view draws, and one frame of it as a binary message.

Shown: every field (its activation u and output f(u)), memory trace and boost (its activation), and
every top-level input port (the values a schedule or a world gives). A frame holds the elements the page
asks for: 0-D values in the header, 1-D arrays as float32, 2-D arrays as uint8 over [lo, hi] of that
frame (strided to at most ``MAX_SIDE`` cells a side), so a 100×100 field costs 10 kB.

A message is ``[u32 header length][header JSON][zero padding to 4 bytes][payload]``; the header lists
each array's ``offset`` (from the payload's start), ``shape``, ``dtype`` ("f4" or "u1") and range.
"""

from __future__ import annotations

import json
import math
import struct
from dataclasses import dataclass
from typing import Any, Iterable, Optional

import numpy as np

from dfc.lang.kinds import KINDS
from dfc.runtime.stepper import Stepper
from dfc.viz.vocabulary import describe

SHOWN_KINDS = tuple(name for name, kind in KINDS.items() if "activation" in kind.state)  # fields, traces, boosts
MAX_SIDE = 128


@dataclass(frozen=True)
class Shown:
    """An element the page can draw: its channels ("u", and "f" for a field's output f(u))."""

    id: str
    kind: str
    module: str
    shape: tuple[int, ...]
    channels: tuple[str, ...]
    what: str
    description: str

    def as_dict(self) -> dict[str, Any]:
        return {"id": self.id, "kind": self.kind, "module": self.module, "shape": list(self.shape), "channels": list(self.channels), "what": self.what, "description": self.description}


def shown_elements(network: Any) -> list[Shown]:
    """The drawable elements of a network, in the order the architecture lists them."""
    out = []
    for path, element in network.architecture.elements.items():
        top_port = element.kind == "input_port" and not element.module
        if element.kind not in SHOWN_KINDS and not top_port:
            continue
        shape = tuple(network.nodes[path].shape)
        channels = ("u", "f") if element.kind == "field" else ("u",)
        out.append(Shown(path, element.kind, element.module, shape, channels, describe(element, shape), element.spec.description or ""))
    return out


OUTPUT_OF = {"u": "activation", "f": "sigmoid"}


def channel_view(stepper: Stepper, shown: Shown, channel: str) -> np.ndarray:
    """The array of one channel of instance 0 (a view: the caller copies it)."""
    output = "output" if shown.kind == "input_port" else OUTPUT_OF[channel]
    return stepper.read(shown.id, output)[0, ...]


class Snapshots:
    """The asked-for channels, looked up once per compiled step, read by the simulation thread between two
    steps (``take`` gives views: encode them before the next step)."""

    def __init__(self, shown: Iterable[Shown]):
        self.shown = {s.id: s for s in shown}
        self._views: Optional[dict[tuple[str, str], np.ndarray]] = None
        self._stepper: Any = None

    def take(self, stepper: Stepper, wanted: Iterable[tuple[str, str]]) -> dict[tuple[str, str], np.ndarray]:
        """(element, channel) -> the live array of instance 0 (a 2-D one strided to ``MAX_SIDE``); unknown pairs
        are skipped."""
        if stepper is not self._stepper or not stepper.live_views:  # a new stepper, or one whose arrays change: look again
            self._views, self._stepper = {}, stepper
        views = self._views
        assert views is not None
        out = {}
        for key in wanted:
            view = views.get(key)
            if view is None:
                shown = self.shown.get(key[0])
                if shown is None or key[1] not in shown.channels:
                    continue
                view = channel_view(stepper, shown, key[1])
                if view.ndim == 2:
                    view = view[:: -(-view.shape[0] // MAX_SIDE), :: -(-view.shape[1] // MAX_SIDE)]
                views[key] = view
            out[key] = view
        return out


def encode(header: dict[str, Any], arrays: dict[tuple[str, str], np.ndarray]) -> bytes:
    """One binary frame: 0-D values go into ``header["scalars"]``, arrays into the payload."""
    scalars: dict[str, dict[str, float]] = {}
    described = []
    chunks: list[bytes] = []
    scratch: dict[tuple[int, ...], np.ndarray] = {}
    offset = 0
    for (element, channel), value in arrays.items():
        if value.ndim == 0:
            scalars.setdefault(element, {})[channel] = _finite(float(value))
            continue
        entry: dict[str, Any] = {"id": element, "ch": channel, "shape": list(value.shape), "offset": offset}
        if value.ndim == 1:
            data = np.asarray(value, "<f4").tobytes()
            entry["dtype"] = "f4"
        else:
            lo, hi = float(value.min()), float(value.max())
            data = _levels(value, lo, hi, scratch).tobytes()
            entry.update(dtype="u1", lo=_finite(lo), hi=_finite(hi))
        described.append(entry)
        data += b"\0" * (-len(data) % 4)
        chunks.append(data)
        offset += len(data)
    text = json.dumps({**header, "scalars": scalars, "arrays": described}, separators=(",", ":"), allow_nan=False).encode("utf-8")
    text += b" " * (-(len(text) + 4) % 4)
    return b"".join([struct.pack("<I", len(text)), text, *chunks])


def _levels(value: np.ndarray, lo: float, hi: float, scratch: dict[tuple[int, ...], np.ndarray]) -> np.ndarray:
    """uint8 levels q = round(255 (v - lo) / (hi - lo)), in a float32 scratch array (three passes and the
    cast, no temporaries); a flat or non-finite array is all zeros."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi <= lo:
        return np.zeros(value.shape, np.uint8)
    buf = scratch.get(value.shape)
    if buf is None:
        buf = scratch[value.shape] = np.empty(value.shape, np.float32)
    np.subtract(value, lo, out=buf, casting="unsafe")  # >= 0 (a float64 difference cast to float32 stays >= 0)
    np.multiply(buf, np.float32(255.0 / (hi - lo)), out=buf)
    np.add(buf, np.float32(0.5), out=buf)  # in [0.5, 255.5]: the cast truncates to 0..255
    return buf.astype(np.uint8)


def decode(message: bytes) -> tuple[dict[str, Any], dict[tuple[str, str], np.ndarray]]:
    """The inverse of ``encode`` (2-D values back in [lo, hi], to 1/255 of the range): for tests and scripts."""
    (length,) = struct.unpack_from("<I", message)
    header = json.loads(message[4 : 4 + length].decode("utf-8"))
    payload = memoryview(message)[4 + length :]
    arrays: dict[tuple[str, str], np.ndarray] = {}
    for entry in header["arrays"]:
        count = int(np.prod(entry["shape"]))
        if entry["dtype"] == "f4":
            arrays[(entry["id"], entry["ch"])] = np.frombuffer(payload, "<f4", count, entry["offset"]).reshape(entry["shape"])
        else:
            q = np.frombuffer(payload, np.uint8, count, entry["offset"]).reshape(entry["shape"]).astype(np.float64)
            arrays[(entry["id"], entry["ch"])] = entry["lo"] + q * (entry["hi"] - entry["lo"]) / 255.0
    for element, values in header["scalars"].items():
        for channel, value in values.items():
            arrays[(element, channel)] = np.asarray(value)
    return header, arrays


def _finite(value: float) -> Optional[float]:
    return value if math.isfinite(value) else None
