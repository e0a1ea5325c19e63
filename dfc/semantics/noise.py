"""Noise streams: one independent stream per (run seed, element path).

A field with noise strength q adds q * sqrt(dt/1 ms) / (tau/1 ms) * xi per step (Cedar's scaling),
xi ~ N(0, 1) per cell. The step function asks the noise source for an *adder*: a callable that adds
``scale * xi`` to a (B, *shape) buffer, instance b drawing from the stream of seed b. Streams are keyed by
the element's path (``SeedSequence(seed, spawn_key=crc32(path))``), so adding, removing or reordering
elements leaves every other element's noise unchanged, and instance b of a batch draws exactly what a
run with seed b alone draws.

Generators (``method``):

``philox`` (the default) Philox4x32-10 + Box-Muller (dfc/semantics/philox.py), fresh normals every step:
           the number at (element, step, cell) is a pure function of the run seed, the element's path and
           the counter (step, cell), computed by the same float32 operations in NumPy and inside the native
           kernels (bit-identical); a stream's state is its step count.
``numpy``  NumPy's PCG64 + ziggurat, fresh normals every step (~10 ns per number here; docs/semantics.md).
``torch``  torch's CPU generator (vectorised), fresh normals every step (~5 ns per float32 number).
0-D elements draw their numbers in blocks of 4096 (consumed one per step), so a group of 0-D fields adds
its noise as one vector per step; a lone 0-D element is a group of one and draws the same numbers.

``pool``   a pool of 2**22 normals drawn once per instance and element group; each step reads a window
           at a uniformly random offset (one random integer per element and step). Marginally N(0, 1)
           and reproducible; values recur at random cells and times (see docs/semantics.md).
"""

from __future__ import annotations

import zlib
from typing import Callable, Optional, Sequence

import numpy as np

from dfc.semantics import philox

METHODS = ("philox", "numpy", "torch", "pool")
DEFAULT = "philox"
POOL_SIZE = 1 << 22
_OFFSET_BLOCK = 4096

Adder = Callable[[np.ndarray], None]


def _cells(shape: tuple[int, ...]) -> int:
    return int(np.prod(shape)) if shape else 1


def element_seed_sequence(seed: int, path: str) -> np.random.SeedSequence:
    return np.random.SeedSequence(entropy=seed, spawn_key=(zlib.crc32(path.encode("utf-8")),))


class _NumpyStream:
    def __init__(self, seed: int, path: str, shape: tuple[int, ...], dtype: np.dtype):
        self.path = path
        self.generator = np.random.Generator(np.random.PCG64(element_seed_sequence(seed, path)))
        self.buffer = np.empty(_cells(shape), dtype)
        self.dtype = np.dtype(dtype)

    def reseed(self, seed: int) -> None:
        self.generator = np.random.Generator(np.random.PCG64(element_seed_sequence(seed, self.path)))

    def fill(self) -> np.ndarray:
        self.generator.standard_normal(out=self.buffer, dtype=self.dtype)
        return self.buffer

    def block(self, n: int) -> np.ndarray:
        return self.generator.standard_normal(n, dtype=self.dtype)

    def state(self) -> dict:
        return {"bit_generator": self.generator.bit_generator.state}

    def set_state(self, state: dict) -> None:
        self.generator.bit_generator.state = state["bit_generator"]


class _PhiloxStream:
    """A counter-based stream: ``ctr`` = (key0, key1, step mod 2^32, step div 2^32) as uint32, read and
    advanced in place by both the NumPy step (``fill``) and the native kernels (dfc_noise_f / _d)."""

    def __init__(self, seed: int, path: str, shape: tuple[int, ...], dtype: np.dtype):
        self.path = path
        self.size = _cells(shape)
        self.ctr = np.zeros(4, np.uint32)
        self.reseed(seed)

    def reseed(self, seed: int) -> None:
        self.ctr[:2] = element_seed_sequence(seed, self.path).generate_state(2, np.uint32)
        self.ctr[2:] = 0
        self.keys = philox.round_keys(self.ctr[0], self.ctr[1])

    @property
    def step(self) -> int:
        return int(self.ctr[2]) | int(self.ctr[3]) << 32

    def _advance(self, steps: int) -> int:
        first = self.step
        after = first + steps
        self.ctr[2], self.ctr[3] = after & 0xFFFFFFFF, after >> 32
        return first

    def fill(self) -> np.ndarray:
        return philox.field_normals(self.keys, self._advance(1), self.size)

    def block(self, n: int) -> np.ndarray:
        return philox.step_normals(self.keys, self._advance(n), n)

    def state(self) -> dict:
        return {"step": self.step}

    def set_state(self, state: dict) -> None:
        step = int(state["step"])
        self.ctr[2], self.ctr[3] = step & 0xFFFFFFFF, step >> 32


class _TorchStream:
    def __init__(self, seed: int, path: str, shape: tuple[int, ...], dtype: np.dtype):
        import torch

        self.path = path
        self.generator = torch.Generator()
        self.reseed(seed)
        self.buffer = np.empty(_cells(shape), dtype)
        self.tensor = torch.from_numpy(self.buffer)

    def reseed(self, seed: int) -> None:
        self.generator.manual_seed(int(element_seed_sequence(seed, self.path).generate_state(1, np.uint64)[0] >> np.uint64(1)))

    def fill(self) -> np.ndarray:
        self.tensor.normal_(generator=self.generator)
        return self.buffer

    def block(self, n: int) -> np.ndarray:
        import torch

        values = torch.empty(n, dtype=self.tensor.dtype)
        values.normal_(generator=self.generator)
        return values.numpy()

    def state(self) -> dict:
        return {"torch": self.generator.get_state().numpy().copy()}

    def set_state(self, state: dict) -> None:
        import torch

        self.generator.set_state(torch.from_numpy(np.asarray(state["torch"], dtype=np.uint8)))


class _PoolStream:
    """Windows of a shared pool at random offsets drawn from this element's own integer stream."""

    def __init__(self, seed: int, path: str, shape: tuple[int, ...], dtype: np.dtype, pool: np.ndarray):
        self.path = path
        self.size = _cells(shape)
        self.pool = pool
        self.reseed(seed)

    def reseed(self, seed: int) -> None:
        self.generator = np.random.Generator(np.random.PCG64(element_seed_sequence(seed, self.path)))
        self.offsets = np.empty(0, np.int64)
        self.next = 0

    def start(self) -> int:
        """The offset of this step's window."""
        if self.next >= len(self.offsets):
            self.offsets = self.generator.integers(0, len(self.pool) - self.size + 1, size=_OFFSET_BLOCK)
            self.next = 0
        start = int(self.offsets[self.next])
        self.next += 1
        return start

    def fill(self) -> np.ndarray:
        start = self.start()
        return self.pool[start : start + self.size]

    def block(self, n: int) -> np.ndarray:
        return self.pool[self.generator.integers(0, len(self.pool), size=n)]

    def state(self) -> dict:
        return {"bit_generator": self.generator.bit_generator.state, "offsets": self.offsets.copy(), "next": self.next}

    def set_state(self, state: dict) -> None:
        self.generator.bit_generator.state = state["bit_generator"]
        self.offsets = np.asarray(state["offsets"], np.int64).copy()
        self.next = int(state["next"])


class _ScalarGroup:
    """The noise of k 0-D elements as one vector add per step: each element's stream yields blocks of
    ``_OFFSET_BLOCK`` numbers (stacked, pre-scaled), consumed one column per step. A lone 0-D element is a
    group of one, so a compiled group and the reference interpreter's single elements draw the same."""

    def __init__(self, streams: list[list], scales: Sequence[float], dtype: np.dtype):
        self.streams = streams  # [member][instance]
        self.batch = len(streams[0])
        self.scales = np.asarray(scales, dtype=dtype)
        self.values = np.empty((self.batch, _OFFSET_BLOCK, len(streams)), dtype)  # a step's numbers side by side
        self.starts: list[list[dict]] = [[{} for _ in row] for row in streams]  # stream states before each block
        self.next = _OFFSET_BLOCK

    def refill(self) -> None:
        for j, row in enumerate(self.streams):
            for b, stream in enumerate(row):
                self.starts[j][b] = stream.state()
                np.multiply(stream.block(_OFFSET_BLOCK), self.scales[j], out=self.values[b, :, j])
        self.next = 0

    def add(self, dst: np.ndarray) -> None:
        if self.next == _OFFSET_BLOCK:
            self.refill()
        np.add(dst, self.values[:, self.next], out=dst)
        self.next += 1

    def add_single(self, dst: np.ndarray) -> None:
        if self.next == _OFFSET_BLOCK:
            self.refill()
        np.add(dst, self.values[:, self.next, 0], out=dst)
        self.next += 1


class _GroupMember:
    """Member j, instance b of a scalar group, as the stream interface NoiseSource keeps per path."""

    def __init__(self, group: _ScalarGroup, j: int, b: int):
        self.group, self.j, self.b = group, j, b

    @property
    def stream(self):
        return self.group.streams[self.j][self.b]

    def reseed(self, seed: int) -> None:
        self.stream.reseed(seed)
        self.group.next = _OFFSET_BLOCK

    def state(self) -> dict:
        g = self.group
        if g.next == _OFFSET_BLOCK:
            return {"stream": self.stream.state(), "next": _OFFSET_BLOCK}
        return {"stream": g.starts[self.j][self.b], "next": g.next}

    def set_state(self, state: dict) -> None:
        g = self.group
        self.stream.set_state(state["stream"])
        g.next = int(state["next"])
        if g.next < _OFFSET_BLOCK:  # redraw the block this state started, then continue inside it
            g.starts[self.j][self.b] = state["stream"]
            np.multiply(self.stream.block(_OFFSET_BLOCK), g.scales[self.j], out=g.values[self.b, :, self.j])


class NoiseSource:
    """All noise streams of one run: ``seeds[b]`` is the seed of batch instance b."""

    def __init__(self, seeds: Sequence[int], dtype: np.dtype, method: str = DEFAULT):
        if method not in METHODS:
            raise ValueError(f"unknown noise generator {method!r}; choose one of {', '.join(METHODS)}")
        self.seeds = [int(s) for s in seeds]
        self.dtype = np.dtype(dtype)
        self.method = method
        self.streams: dict[str, list] = {}
        self._pools: list[np.ndarray] = []
        self._scaled: dict[tuple[int, float], np.ndarray] = {}  # (instance, scale) -> scale * pool

    def _pool(self, b: int) -> np.ndarray:
        while len(self._pools) <= b:
            self._pools.append(self._draw_pool(self.seeds[len(self._pools)]))
        return self._pools[b]

    def _draw_pool(self, seed: int) -> np.ndarray:
        generator = np.random.Generator(np.random.PCG64(element_seed_sequence(seed, "<noise pool>")))
        return generator.standard_normal(POOL_SIZE, dtype=self.dtype)

    def reseed(self, seeds: Sequence[int]) -> None:
        """Restart every stream from new seeds (same number of instances), in place."""
        if len(seeds) != len(self.seeds):
            raise ValueError(f"expected {len(self.seeds)} seeds, got {len(seeds)}")
        self.seeds = [int(s) for s in seeds]
        for b, pool in enumerate(self._pools):
            np.copyto(pool, self._draw_pool(self.seeds[b]))
        for (b, scale), scaled in self._scaled.items():
            np.multiply(self._pools[b], self.dtype.type(scale), out=scaled)
        for streams in self.streams.values():
            for stream, seed in zip(streams, self.seeds):
                stream.reseed(seed)

    def _new_streams(self, path: str, shape: tuple[int, ...]) -> list:
        if path in self.streams:
            raise ValueError(f"noise stream for `{path}` requested twice")
        streams = []
        for b, seed in enumerate(self.seeds):
            if self.method == "philox":
                streams.append(_PhiloxStream(seed, path, shape, self.dtype))
            elif self.method == "numpy":
                streams.append(_NumpyStream(seed, path, shape, self.dtype))
            elif self.method == "torch":
                streams.append(_TorchStream(seed, path, shape, self.dtype))
            else:
                streams.append(_PoolStream(seed, path, shape, self.dtype, self._pool(b)))
        return streams

    def scalar_group(self, paths: Sequence[str], scales: Sequence[float]) -> Adder:
        """A callable adding ``scales[j] * xi_j`` to column j of a (B, k) buffer, for k 0-D elements."""
        group = _ScalarGroup([self._new_streams(p, ()) for p in paths], scales, self.dtype)
        for j, path in enumerate(paths):
            self.streams[path] = [_GroupMember(group, j, b) for b in range(len(self.seeds))]
        return group.add

    def adder(self, path: str, shape: tuple[int, ...], scale: float) -> Adder:
        """A callable adding ``scale * xi`` to a (B, *shape) buffer, xi drawn fresh for this step."""
        if not shape:
            group = _ScalarGroup([self._new_streams(path, ())], [scale], self.dtype)
            self.streams[path] = [_GroupMember(group, 0, b) for b in range(len(self.seeds))]
            return group.add_single
        streams = self._new_streams(path, shape)
        self.streams[path] = streams
        if self.method == "pool" and self._prescaled_ok(scale):
            return self._pool_adder(streams, tuple(shape), scale)
        tmp = np.empty((len(self.seeds),) + tuple(shape), self.dtype)
        rows = tmp.reshape(len(self.seeds), -1)
        factor = self.dtype.type(scale)

        def add(dst: np.ndarray) -> None:
            for b, stream in enumerate(streams):
                np.multiply(stream.fill(), factor, out=rows[b])
            np.add(dst, tmp, out=dst)

        if self.method == "philox":  # dst += factor * xi, in the native kernels: dfc/compiler/native.py
            add.philox_streams = (streams, tuple(shape), scale)  # type: ignore[attr-defined]
        return add

    def _prescaled_ok(self, scale: float) -> bool:
        """Pools pre-multiplied by a noise scale cost POOL_SIZE numbers each: keep at most 8 per run."""
        scales = {k[1] for k in self._scaled}
        return float(scale) in scales or (len(scales) + 1) * len(self.seeds) <= 8

    def _scaled_pool(self, b: int, scale: float) -> np.ndarray:
        key = (b, float(scale))
        if key not in self._scaled:
            self._scaled[key] = self._pool(b) * self.dtype.type(scale)
        return self._scaled[key]

    def _pool_adder(self, streams: list, shape: tuple[int, ...], scale: float) -> Adder:
        """dst += window of the pool pre-multiplied by ``scale``: one pass, no scratch (same numbers as
        multiplying each step, since each product is the same two factors)."""
        size = _cells(shape)
        pools = [self._scaled_pool(b, scale) for b in range(len(streams))]
        if len(streams) == 1:
            (stream,), (pool,) = streams, pools
            full = (1,) + shape

            def add_one(dst: np.ndarray) -> None:
                start = stream.start()
                np.add(dst, pool[start : start + size].reshape(full), out=dst)

            add_one.pool_windows = (streams, pools, shape)  # type: ignore[attr-defined] # for dfc/compiler/native.py
            return add_one

        def add(dst: np.ndarray) -> None:
            for b, stream in enumerate(streams):
                start = stream.start()
                np.add(dst[b], pools[b][start : start + size].reshape(shape), out=dst[b])

        add.pool_windows = (streams, pools, shape)  # type: ignore[attr-defined] # for dfc/compiler/native.py
        return add

    def state(self) -> dict[str, list[dict]]:
        return {path: [s.state() for s in streams] for path, streams in self.streams.items()}

    def set_state(self, state: dict[str, list[dict]]) -> None:
        for path, streams in self.streams.items():
            for stream, saved in zip(streams, state[path]):
                stream.set_state(saved)


def seeds_for(seed: Optional[int], batch: int, seeds: Optional[Sequence[int]] = None) -> list[int]:
    """Instance b of a batch run with run seed s uses seed s + b, unless seeds are given one by one."""
    if seeds is not None:
        if len(seeds) != batch:
            raise ValueError(f"{len(seeds)} seeds given for a batch of {batch}")
        return [int(s) for s in seeds]
    base = 0 if seed is None else int(seed)
    return [base + b for b in range(batch)]
