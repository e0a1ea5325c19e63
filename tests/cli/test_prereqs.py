"""tools/prereqs.sh, run by ``make test`` / ``make demo`` before anything else (issue 19).

Each case runs the real script (and once the real ``make test``) with a PATH that is this machine's
PATH less some programs: a directory of links to every program on the PATH except the ones dropped.
Installation is disabled (``DFC_NO_INSTALL=1``), so a missing program must stop it with one line.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCRIPT = ROOT / "tools" / "prereqs.sh"
COMPILERS = {"cc", "gcc", "clang"}


def path_without(tmp_path: Path, *dropped: str) -> str:
    """A PATH of one directory linking every program of the current PATH but ``dropped``."""
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir()
    for folder in os.environ["PATH"].split(os.pathsep):
        if not os.path.isdir(folder):
            continue
        for entry in os.scandir(folder):
            link = bin_dir / entry.name
            if entry.name not in dropped and not link.exists() and os.access(entry.path, os.X_OK) and entry.is_file():
                link.symlink_to(entry.path)
    assert not any((bin_dir / name).exists() for name in dropped)
    return str(bin_dir)


def environment(path: str) -> dict[str, str]:
    env = {k: v for k, v in os.environ.items() if k != "CC"}
    return {**env, "PATH": path, "DFC_NO_INSTALL": "1"}


def prereqs(tmp_path: Path, *dropped: str, args: tuple[str, ...] = ()) -> subprocess.CompletedProcess:
    env = environment(path_without(tmp_path, *dropped))
    return subprocess.run(["/bin/bash", str(SCRIPT), *args], env=env, capture_output=True, text=True, timeout=60)


def test_make_test_stops_at_once_with_one_line_when_dot_and_chromium_are_missing(tmp_path: Path) -> None:
    env = environment(path_without(tmp_path, "dot", "chromium"))
    # a venv that cannot be made: had the check not stopped make, setup would fail right after it
    done = subprocess.run(
        [shutil.which("make"), "-C", str(ROOT), "test", "PYTHON=false", f"VENV={tmp_path / 'no-venv'}"],
        env=env, capture_output=True, text=True, timeout=120,
    )
    assert done.returncode != 0
    ours = [line for line in done.stderr.splitlines() if "***" not in line]  # make adds its own "*** Error 1"
    assert ours == ["error: missing dot (graphviz), chromium: install them first (Debian/Ubuntu: sudo apt-get install graphviz chromium), then run make again"], done.stderr
    assert "venv" not in done.stdout + done.stderr  # nothing after the check ran
    assert "prereqs" in done.stderr  # make names the target that stopped it


def test_one_missing_program_is_the_only_one_named(tmp_path: Path) -> None:
    done = prereqs(tmp_path, "chromium")
    assert done.returncode == 1
    assert done.stderr.splitlines() == ["error: missing chromium: install them first (Debian/Ubuntu: sudo apt-get install chromium), then run make again"]


def test_a_missing_c_compiler_is_a_warning_unless_required(tmp_path: Path) -> None:
    optional = prereqs(tmp_path, *COMPILERS)
    assert optional.returncode == 0, optional.stderr
    assert len(optional.stderr.splitlines()) == 1 and optional.stderr.startswith("warning: no C compiler"), optional.stderr
    shutil.rmtree(tmp_path / "bin")
    required = prereqs(tmp_path, *COMPILERS, args=("--with-cc",))
    assert required.returncode == 1
    assert required.stderr.splitlines() == ["error: missing a C compiler: install them first (Debian/Ubuntu: sudo apt-get install gcc libc6-dev), then run make again"]


def test_nothing_is_said_when_everything_is_there(tmp_path: Path) -> None:
    done = prereqs(tmp_path)
    compiler = any(shutil.which(name) for name in COMPILERS)  # optional: without one, only the warning
    assert done.returncode == 0 and done.stdout == ""
    assert done.stderr == "" if compiler else done.stderr.startswith("warning: no C compiler")
