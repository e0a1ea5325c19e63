"""Build C source into a shared library, once per source text (native.py loads it with ctypes).

The library lands in a cache directory keyed by the sha256 of the source, the compiler and its flags
(``$DFC_CACHE_DIR``, else ``$XDG_CACHE_HOME/dfc``, else ``~/.cache/dfc``), written under a temporary name
and renamed, so that processes compiling the same architecture at once (a sweep's workers) never load a
half-written file. The compiler is ``$CC`` or the first of cc, gcc, clang on the PATH.

``BackgroundBuild`` runs a build on a thread (the compiler is a subprocess, so the GIL is free while it
works): the compiled architecture steps with NumPy meanwhile (compiled.py). ``check_compiler`` compiles an
empty function once per process and compiler, so a missing or broken compiler is known before that.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import threading
import time
from pathlib import Path
from typing import Optional

FLAGS = ("-O3", "-march=native", "-fopenmp-simd", "-ffp-contract=off", "-fno-math-errno", "-fPIC", "-shared", "-std=c99")
"""No contraction into fused multiply-adds and no fast-math: each operation rounds as NumPy's does.
``-march=native`` vectorises for this CPU, so the cache key includes the CPU's model and flags."""


def _cpu() -> str:
    try:
        with open("/proc/cpuinfo") as handle:
            lines = [line for line in handle if line.startswith(("model name", "flags"))]
        return "".join(sorted(set(lines)))
    except OSError:
        import platform

        return platform.processor() or platform.machine()


class NativeUnavailable(RuntimeError):
    """No C compiler, or the compiler failed: the caller falls back to the NumPy step."""


def compiler() -> Optional[str]:
    wanted = os.environ.get("CC")
    for name in ([wanted] if wanted else []) + ["cc", "gcc", "clang"]:
        path = shutil.which(name)
        if path:
            return path
    return None


def cache_dir() -> Path:
    if os.environ.get("DFC_CACHE_DIR"):
        return Path(os.environ["DFC_CACHE_DIR"])
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "dfc"


def _writable(path: Path) -> Path:
    try:
        path.mkdir(parents=True, exist_ok=True)
        if os.access(path, os.W_OK):
            return path
    except OSError:
        pass
    fallback = Path(tempfile.gettempdir()) / f"dfc-{os.getuid() if hasattr(os, 'getuid') else 'user'}"
    fallback.mkdir(parents=True, exist_ok=True)
    return fallback


def _compiler() -> str:
    cc = compiler()
    if cc is None:
        raise NativeUnavailable("no C compiler on the PATH (set $CC, or install gcc)")
    return cc


def _target(source: str, cc: str) -> Path:
    key = hashlib.sha256("\0".join((source, cc, _cpu()) + FLAGS).encode()).hexdigest()[:24]
    return _writable(cache_dir() / "native") / f"step_{key}.so"


def cached_library(source: str) -> Optional[Path]:
    """The cached library of this source, or None when it still has to be built (or there is no compiler)."""
    cc = compiler()
    if cc is None:
        return None
    target = _target(source, cc)
    return target if target.exists() else None


_PROBES: dict[str, Optional[str]] = {}  # compiler -> why it cannot build (None: it can)


def check_compiler() -> None:
    """Raise ``NativeUnavailable`` unless the compiler builds an empty library with ``FLAGS`` (checked once)."""
    cc = _compiler()
    if cc not in _PROBES:
        with tempfile.TemporaryDirectory(prefix="dfc-probe-") as directory:
            try:
                _run(cc, Path(directory) / "probe.c", "int dfc_probe(void) { return 0; }\n", Path(directory) / "probe.so")
                _PROBES[cc] = None
            except NativeUnavailable as exc:
                _PROBES[cc] = str(exc)
    if _PROBES[cc] is not None:
        raise NativeUnavailable(_PROBES[cc])


def _run(cc: str, c_file: Path, source: str, output: Path) -> None:
    c_file.write_text(source, encoding="utf-8")
    try:
        done = subprocess.run([cc, *FLAGS, "-o", str(output), str(c_file), "-lm"], capture_output=True, text=True, timeout=120)
    except (OSError, subprocess.SubprocessError) as exc:
        raise NativeUnavailable(f"{cc} could not run: {exc}") from exc
    if done.returncode != 0:
        raise NativeUnavailable(f"{cc} failed ({done.returncode}): {done.stderr.strip()[:2000]}")


def library_path(source: str) -> Path:
    """Where the library of this source is (or will be) cached; compiles it when it is not there yet."""
    cc = _compiler()
    return _build(source, cc, _target(source, cc))


def _build(source: str, cc: str, target: Path) -> Path:
    if target.exists():
        return target
    directory = target.parent
    _remove_stale(directory)
    fd, c_file = tempfile.mkstemp(suffix=".c", dir=directory)
    os.close(fd)
    partial = f"{c_file[:-2]}.so"
    try:
        _run(cc, Path(c_file), source, Path(partial))
        os.replace(partial, target)
    except OSError as exc:
        raise NativeUnavailable(f"the library could not be written to {directory}: {exc}") from exc
    finally:
        for leftover in (c_file, partial):
            if os.path.exists(leftover):
                os.unlink(leftover)
    return target


STALE_S = 3600.0
"""A build's temporary files older than this (s) were left by a process killed mid-build: the next build removes them
(a build takes seconds, so no running build's files are that old)."""


def _remove_stale(directory: Path) -> None:
    cutoff = time.time() - STALE_S
    for leftover in [*directory.glob("tmp*.c"), *directory.glob("tmp*.so")]:
        try:
            if leftover.stat().st_mtime < cutoff:
                leftover.unlink()
        except OSError:  # removed meanwhile by another process, or not ours to remove
            pass


_BUILDS: dict[Path, "BackgroundBuild"] = {}
_BUILDS_LOCK = threading.Lock()


def build_in_background(source: str) -> "BackgroundBuild":
    """Start building the library of ``source`` (or join the build of the same library already running)."""
    cc = _compiler()
    target = _target(source, cc)
    with _BUILDS_LOCK:
        build = _BUILDS.get(target)
        if build is None or (build.done() and not target.exists()):
            build = _BUILDS[target] = BackgroundBuild(source, cc, target)
        return build


if hasattr(os, "register_at_fork"):  # a forked child has none of its parent's threads: nor their builds
    os.register_at_fork(after_in_child=_BUILDS.clear)


class BackgroundBuild:
    """A library built on a thread. Not a daemon: a process that ends first still waits for the
    build, so the next run of the same architecture finds it cached."""

    def __init__(self, source: str, cc: str, target: Path):
        self._finished = threading.Event()
        self._path: Optional[Path] = None
        self._error: Optional[NativeUnavailable] = None
        self._thread = threading.Thread(target=self._build, args=(source, cc, target), name="dfc-native-build")
        self._thread.start()

    def _build(self, source: str, cc: str, target: Path) -> None:
        try:
            self._path = _build(source, cc, target)
        except NativeUnavailable as exc:
            self._error = exc
        except Exception as exc:  # noqa: BLE001 - reported to the caller as the build's failure
            self._error = NativeUnavailable(f"the build failed: {type(exc).__name__}: {exc}")
        finally:
            self._finished.set()

    def done(self) -> bool:
        if not self._finished.is_set() and not self._thread.is_alive():  # a forked child: the thread stayed behind
            self._error = NativeUnavailable("the build ran in the parent of this (forked) process")
            self._finished.set()
        return self._finished.is_set()

    def result(self, timeout: Optional[float] = None) -> Path:
        """The library (waiting up to ``timeout`` s); raises ``NativeUnavailable`` if the build failed."""
        if not self.done():
            self._thread.join(timeout)
        if not self.done():
            raise TimeoutError(f"the native kernels are still being built after {timeout} s")
        if self._error is not None:
            raise self._error
        assert self._path is not None
        return self._path


def philox_probe_library(vector: bool = True):  # pragma: no cover - needs a C compiler; tests skip without one
    """The probe library built (and cached) by the native kernels' builder, with its functions typed
    (``vector=False``: the scalar path, even on an AVX2 CPU)."""
    import ctypes

    from dfc.semantics.philox import probe_source

    lib = ctypes.CDLL(str(library_path(probe_source(vector))))
    p, n = ctypes.c_void_p, ctypes.c_long
    for name, args in (("dfc_philox_block", [p, p, p]), ("dfc_box_muller_n", [p, p, p, p, n]), ("dfc_box_muller8_n", [p, p, p, p, n]),
                       ("dfc_noise_f_n", [p, p, n, ctypes.c_float]), ("dfc_noise_d_n", [p, p, n, ctypes.c_double])):
        getattr(lib, name).argtypes = args
        getattr(lib, name).restype = None
    lib.dfc_vector.restype = ctypes.c_int
    return lib
