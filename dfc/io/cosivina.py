"""Import a cosivina_python architecture (the JSON of ``Simulator.saveSettings``) as one dfc YAML file.

    imported = import_file("presetThreeLayerField.json")   # raises CosivinaImportError
    write_checked(imported.yaml, "three_layer.yaml")    # validated by dfc, then renamed into place

The mapping keeps COSIVINA's numerics exactly (docs/import-cosivina.md has the table and the proofs):

* Time: one COSIVINA time unit is 1 ms: ``dt`` = deltaT ms, every ``tau`` in the same unit.
* Sizes: a COSIVINA (1, N) or (N, 1) array is a dfc shape [N] (its orientation is remembered), (1, 1) is
  0-D, (M, N) is [M, N]. numpy's implicit broadcasting ((1, N) or (M, 1) added into (M, N), a scalar
  into a vector) becomes an explicit projection on the coupling.
* Elements: each COSIVINA element becomes one dfc element of the same sanitised name; a component
  other than the default one (``verticalSum`` of SumAllDimensions, ...) becomes ``<name>_<component>``.
  Kernels are sampled as COSIVINA samples them (``discretization: cosivina``, or an exact ``array``
  kernel where a gauss spec cannot say it: a row-wise kernel on a 2-D input, a sigma of 0).
* Step order (``timing``): COSIVINA steps elements in insertion order, each reading its inputs' current
  values, so reading an element that is stepped later sees its previous value. dfc computes every
  coupling from the state before the step. The two agree when every path from a field to a field is
  one step late in COSIVINA too; a connective element read before it is stepped still holds its
  initial zeros on step 1, which ``starts_silent`` states. Any other delay is refused, naming the element.
* Noise: NormalNoise (amplitude/sqrt(dt) per step, through optional Gaussian kernels and gains into a
  field) becomes the field's ``noise`` (q sqrt(dt)/tau with q = amplitude times gains: the same
  variance and spatial correlation, not the same random numbers). A chain of amplitude 0 is dropped.
"""

from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from dfc.io.checked import out_of_range
from dfc.io.cosivina_mapping import Mapper, Row
from dfc.io.cosivina_timing import timing
from dfc.io.cosivina_source import CosivinaImportError, plain, read_simulator
from dfc.io.names import sanitize

__all__ = ["CosivinaImportError", "GeneratedInvalid", "Imported", "import_file", "write_checked"]


@dataclass
class Imported:
    """The result of an import: the YAML text and what its header says."""

    yaml: str
    rows: list[Row]
    notes: list[str]
    collisions: list[tuple[str, str, str]]
    silent: list[str]
    element_count: int
    coupling_count: int


class GeneratedInvalid(CosivinaImportError):
    """The generated YAML does not validate: a bug in the importer."""


def import_file(path: Path) -> Imported:
    """Read a COSIVINA JSON file and build the dfc YAML text (``write_checked`` writes it)."""
    path = Path(path)
    delta_t, t_zero, elements = read_simulator(path)
    m = Mapper(elements)
    m.run()
    timing(m)
    couplings = m.couplings()
    for label, fields in m.noise_targets.items():
        m.rows[label].dfc = [f"noise of {', '.join(m.rows[f].dfc[0] for f in fields)}"]
    notes = list(m.notes)
    if t_zero:
        notes.append(f"tZero = {plain(t_zero)}: dfc counts time from 0 (no COSIVINA element here depends on the time)")
    document = {
        "name": sanitize(path.stem),
        "description": f"Imported from the COSIVINA file {path.name}",
        "dt": f"{plain(delta_t)} ms",
        "elements": {name: _flow_inside(spec) for name, spec in m.elements.items()},
        "couplings": _Block(_Flow(c) for c in couplings),
    }
    rows = list(m.rows.values())
    header = _header(path.name, len(elements), delta_t, rows, notes, m.names.collisions, m.silent)
    text = header + yaml.dump(document, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=110)
    return Imported(text, rows, notes, list(m.names.collisions), list(m.silent), len(m.elements), len(couplings))


def write_checked(text: str, out: Path) -> list[str]:
    """Write ``text`` to ``out`` only if dfc accepts it: through a temporary file in the same folder,
    validated, then renamed (all or nothing). Returns dfc's warnings; raises ``GeneratedInvalid``."""
    from dfc.graph.network import build_network
    from dfc.lang.diagnostics import DiagnosticError, Diagnostics
    from dfc.lang.loader import load

    out = Path(out)
    try:
        handle, name = tempfile.mkstemp(prefix=f".{out.stem}.", suffix=".yaml", dir=out.parent)
    except OSError as exc:
        raise CosivinaImportError(f"cannot write {out}: {exc.strerror or exc}") from None
    temporary = Path(name)
    try:
        with os.fdopen(handle, "w", encoding="utf-8") as stream:
            stream.write(text)
        umask = os.umask(0)
        os.umask(umask)
        temporary.chmod(0o666 & ~umask)  # mkstemp makes it private; the output is an ordinary file
        diag = Diagnostics()
        try:
            build_network(load(temporary, [], [], diag), diag)
        except DiagnosticError as exc:
            user = out_of_range(exc.diagnostics, str(temporary), str(out))
            if user:
                raise CosivinaImportError(user) from None
            raise GeneratedInvalid("the generated YAML does not validate:\n" + "\n".join(d.format() for d in exc.diagnostics.sorted())) from None
        os.replace(temporary, out)
    finally:
        temporary.unlink(missing_ok=True)
    return [d.format().replace(str(temporary), str(out)) for d in diag.sorted() if d.severity == "warning"]


def _header(source: str, count: int, delta_t: float, rows: list[Row], notes: list[str], collisions: list[tuple[str, str, str]], silent: list[str]) -> str:
    lines = [
        f"Imported by `dfc import-cosivina` from {source} ({count} COSIVINA elements).",
        f"Time: one COSIVINA time unit = 1 ms, so dt = deltaT = {plain(delta_t)} ms and every tau is in the same unit.",
        "Kernels are sampled as COSIVINA samples them (`discretization: cosivina`, or exact `array` values).",
        "",
        "COSIVINA element -> dfc:",
    ]
    width = max((len(f"{r.label} ({r.cls})") for r in rows), default=0)
    for r in rows:
        target = ", ".join(r.dfc) or "-"
        lines.append(f"  {f'{r.label} ({r.cls})':<{width}}  -> {target}" + (f"  [{'; '.join(r.notes)}]" if r.notes else ""))
    if silent:
        lines += ["", "starts_silent (COSIVINA steps these after their readers; on step 1 they still hold their initial zeros):"]
        lines += [f"  {s}" for s in silent]
    if collisions:
        lines += ["", "Renamed to avoid a collision:"] + [f"  '{o}' -> {g} ({w} was taken)" for o, w, g in collisions]
    lines += ["", "Not exact:"]
    noise = any(r.cls == "NormalNoise" and r.dfc for r in rows)
    lines.append("  noise: same variance and kernel as COSIVINA, other random numbers (COSIVINA's reach the field a step later)" if noise else "  nothing (no noise is mapped)")
    lines += [f"  {n}" for n in notes]
    return "".join(f"# {line}".rstrip() + "\n" for line in lines) + "\n"


class _Flow(dict):
    """A mapping written on one line."""


class _Block(list):
    """A list written one item per line."""


class _Dumper(yaml.SafeDumper):
    """Elements as blocks, their nested mappings and lists in flow style; one coupling per line."""


_Dumper.add_representer(_Flow, lambda d, data: d.represent_mapping("tag:yaml.org,2002:map", data, flow_style=True))
_Dumper.add_representer(list, lambda d, data: d.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True))
_Dumper.add_representer(_Block, lambda d, data: d.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=False))


def _flow_inside(spec: dict[str, Any]) -> dict[str, Any]:
    def flow(value: Any) -> Any:
        if isinstance(value, dict):
            return _Flow({k: flow(v) for k, v in value.items()})
        if isinstance(value, list):
            return [flow(v) for v in value]
        return value

    return {k: flow(v) for k, v in spec.items()}
