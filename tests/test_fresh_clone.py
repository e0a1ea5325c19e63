"""A fresh clone at another path, beside its own ``shared/``, passes a CLI test (issue 19).

The repository is cloned (its committed HEAD) into a temporary directory; ``shared/`` is linked beside the
clone as the layout expects (``../shared``). Then:

* no file of the clone's ``tests/`` names this checkout's absolute path or that of its ``shared/`` folder;
* one CLI test file of the clone, run from the clone with this venv's python, passes — and the ``dfc`` it
  imports is the clone's.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared"
pytestmark = pytest.mark.slow  # a clone and a pytest run of its own
CLI_TEST = "tests/io/test_cosivina.py::test_cli_matches_cosivina"  # `dfc import-cosivina`, then `dfc run`, on ../shared


@pytest.fixture(scope="module")
def clone(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """``<tmp>/elsewhere/dfc`` cloned from this repository, ``<tmp>/elsewhere/shared`` a link to the real one."""
    where = tmp_path_factory.mktemp("elsewhere")
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(where / "dfc")], check=True, timeout=300)
    (where / "shared").symlink_to(SHARED, target_is_directory=True)
    return where / "dfc"


def test_no_test_names_this_checkouts_paths(clone: Path) -> None:
    absolute = (str(ROOT), str(SHARED.resolve()), str(SHARED))
    named = [f"{p.relative_to(clone)}: {a}" for p in sorted((clone / "tests").rglob("*.py")) for a in absolute if a in p.read_text()]
    assert not named, "tests that depend on where the repository lies:\n" + "\n".join(named)


def test_a_cli_test_passes_in_the_clone(clone: Path) -> None:
    env = {**os.environ, "PYTHONPATH": str(clone)}  # the clone's dfc, for the tests and the CLI they start
    where = subprocess.run([sys.executable, "-c", "import dfc; print(dfc.__file__)"], cwd=clone, env=env, capture_output=True, text=True)
    assert Path(where.stdout.strip()).resolve().is_relative_to(clone.resolve()), where.stdout + where.stderr
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-n", "0", "-p", "no:cacheprovider", CLI_TEST],
        cwd=clone, env=env, capture_output=True, text=True, timeout=900,
    )
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    assert "2 passed" in done.stdout, done.stdout[-2000:]
