"""The small traps a newcomer fell into (issue 19), each through the real ``dfc`` command line.

* a run of an architecture of 2-D fields only records them (it recorded nothing);
* a time option without a unit (``--duration 2``) is a user error saying how to write it (it was an
  "internal error ... a bug in dfc");
* a parameter without a unit is reported where ``${tau}`` is used *and* where ``tau`` is set;
* ``--probe uu`` answers with the close element names;
* no flag shows ``<bool>`` in ``--help``.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import h5py
import pytest

import dfc
from dfc.app.job import default_probes

ROOT = Path(__file__).resolve().parents[2]
DFC = [sys.executable, "-m", "dfc.cli.main"]
FIELD_2D = ROOT / "examples" / "field_2d.yaml"


def cli(*args: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([*DFC, *args], cwd=cwd, capture_output=True, text=True, timeout=300)


def test_an_architecture_of_2d_fields_only_records_its_fields(tmp_path: Path) -> None:
    record = tmp_path / "run.h5"
    done = cli("run", str(FIELD_2D), "--duration", "200 ms", "--record", str(record), "-q")
    assert done.returncode == 0, done.stderr
    assert "recorded 1 probe(s)" in done.stderr
    with h5py.File(record, "r") as h5:
        assert list(h5["probes"]) == ["u"] and h5["probes/u"].shape == (10, 100, 100)  # 10 steps of 20 ms
    plotted = cli("plot", str(record), "-o", str(tmp_path / "run.png"))
    assert plotted.returncode == 0, plotted.stderr


def test_default_probes_keep_0d_and_1d_only_when_there_are_some() -> None:
    assert default_probes(dfc.network(str(ROOT / "examples" / "working_memory.yaml"))) == ["cue", "memory"]
    assert default_probes(dfc.network(str(FIELD_2D))) == ["u"]


@pytest.mark.parametrize(
    "args, fix",
    [
        (("run", str(FIELD_2D), "--duration", "2"), "--duration 2: a time needs its unit: write `2 s` or `2000 ms`"),
        (("run", str(FIELD_2D), "--duration", "0.5"), "--duration 0.5: a time needs its unit: write `0.5 s` or `500 ms`"),
        (("run", str(FIELD_2D), "--steps", "2", "--dt", "10"), "--dt 10: a time needs its unit: write `10 ms` or `0.01 s`"),
        (("run", str(FIELD_2D), "--duration", "2 parsecs"), "--duration 2 parsecs: unknown time unit 'parsecs'"),
    ],
)
def test_a_time_without_its_unit_is_a_user_error_with_the_fix(args: tuple[str, ...], fix: str) -> None:
    done = cli(*args)
    assert done.returncode == 2
    assert done.stderr.startswith(f"error: {fix}"), done.stderr
    assert "internal error" not in done.stderr and "Traceback" not in done.stderr


def test_plot_at_without_a_unit_is_a_user_error_with_the_fix(tmp_path: Path) -> None:
    record = tmp_path / "run.h5"
    assert cli("run", str(FIELD_2D), "--steps", "3", "--record", str(record), "-q").returncode == 0
    done = cli("plot", str(record), "--at", "2", "-o", str(tmp_path / "x.png"))
    assert done.returncode == 1 and done.stderr.strip() == "error: --at 2: a time needs its unit: write `2 s` or `2000 ms`", done.stderr


ARCHITECTURE = """\
name: unitless
dt: 20 ms
parameters:
  tau: 100
elements:
  u:
    kind: field
    shape: [50]
    tau: ${tau}
    resting_level: -5
"""


def test_a_parameter_without_a_unit_is_reported_where_used_and_where_set(tmp_path: Path) -> None:
    path = tmp_path / "unitless.yaml"
    path.write_text(ARCHITECTURE)
    done = cli("validate", str(path))
    assert done.returncode == 1
    used, hint = done.stdout.strip().splitlines()
    assert used.startswith(f"{path}:9:10: error: element `u`: `tau`: the duration 100 has no unit"), done.stdout
    assert hint.strip() == f"hint: the value comes from `${{tau}}`: parameter `tau` is set at {path}:4:8; fix it there"
    overridden = cli("validate", str(path), "-p", "tau=50")
    assert "parameter `tau` is set at <command line>: -p tau=50" in overridden.stdout, overridden.stdout


def test_an_unknown_probe_lists_the_close_element_names(tmp_path: Path) -> None:
    done = cli("run", str(FIELD_2D), "--duration", "100 ms", "--probe", "uu")
    assert done.returncode == 1
    assert done.stderr.strip() == "error: --probe uu: the architecture has no element `uu`; did you mean `u`?"
    nested = cli("run", "architectures/curiosity/curiosity.yaml", "--steps", "1", "--probe", "visual_memry:activation")
    assert nested.returncode == 1 and "did you mean `habituation.visual_memory`?" in nested.stderr, nested.stderr
    far = cli("run", str(FIELD_2D), "--duration", "100 ms", "--probe", "zzz")
    assert far.stderr.strip().endswith("its elements are `stimulus`, `u`"), far.stderr


@pytest.mark.parametrize("command", ["run", "sweep", "compile", "validate", "schema", "show", "render", "plot", "inspect", "view"])
def test_no_flag_shows_bool_in_help(command: str) -> None:
    done = cli(command, "--help", cwd=ROOT)
    assert done.returncode == 0, done.stderr
    flagged = [line for line in done.stdout.splitlines() if "<bool>" in line and "--help" not in line]
    assert not flagged, "\n".join(flagged)
