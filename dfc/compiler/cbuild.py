"""Build C source into a shared library, once per source text, and load it with ctypes.

The library lands in a cache directory keyed by the sha256 of the source, the compiler and its flags
(``$DFC_CACHE_DIR``, else ``$XDG_CACHE_HOME/dfc``, else ``~/.cache/dfc``), written under a temporary name
and renamed, so that processes compiling the same architecture at once (a sweep's workers) never load a
half-written file. The compiler is ``$CC`` or the first of cc, gcc, clang on the PATH.
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import shutil
import subprocess
import tempfile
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


def library_path(source: str) -> Path:
    """Where the library of this source is (or will be) cached; compiles it when it is not there yet."""
    cc = compiler()
    if cc is None:
        raise NativeUnavailable("no C compiler on the PATH (set $CC, or install gcc)")
    key = hashlib.sha256("\0".join((source, cc, _cpu()) + FLAGS).encode()).hexdigest()[:24]
    directory = _writable(cache_dir() / "native")
    target = directory / f"step_{key}.so"
    if target.exists():
        return target
    fd, c_file = tempfile.mkstemp(suffix=".c", dir=directory)
    with os.fdopen(fd, "w") as handle:
        handle.write(source)
    partial = f"{c_file[:-2]}.so"
    try:
        done = subprocess.run([cc, *FLAGS, "-o", partial, c_file, "-lm"], capture_output=True, text=True, timeout=120)
        if done.returncode != 0:
            raise NativeUnavailable(f"{cc} failed ({done.returncode}): {done.stderr.strip()[:2000]}")
        os.replace(partial, target)
    except (OSError, subprocess.SubprocessError) as exc:
        raise NativeUnavailable(f"{cc} could not run: {exc}") from exc
    finally:
        for leftover in (c_file, partial):
            if os.path.exists(leftover):
                os.unlink(leftover)
    return target


def load(source: str) -> ctypes.CDLL:
    return ctypes.CDLL(str(library_path(source)))
