"""Write the imported module files: YAML with provenance comments, into a directory that appears whole.

``ModuleText`` collects one module (header comments, elements with a comment each, couplings, submodule
includes) and renders it. ``write_tree`` writes all files into a fresh temporary directory next to the
target, lets the caller check the result there, and only then renames it into place, so a failed import
never leaves a half-written output directory.
"""

from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Optional

import numpy as np
import yaml

from dfc.io.cedar_json import CedarImportError


class _Dumper(yaml.SafeDumper):
    """Keys in insertion order, leaf collections in flow style."""


def _dump(value: Any) -> str:
    return yaml.dump(value, Dumper=_Dumper, sort_keys=False, default_flow_style=None, width=140, allow_unicode=True)


def _comment(text: str, indent: str) -> list[str]:
    return [f"{indent}# {line}".rstrip() for line in text.splitlines() if line.strip()] if text else []


@dataclass
class ModuleText:
    """One dfc module file being assembled."""

    header: list[str] = field(default_factory=list)
    top: dict[str, Any] = field(default_factory=dict)  # name, description, dt (top-level file only)
    elements: list[tuple[str, dict[str, Any], str]] = field(default_factory=list)  # (name, spec, comment)
    couplings: list[tuple[dict[str, Any], str]] = field(default_factory=list)  # (coupling, comment)
    omitted: list[str] = field(default_factory=list)  # connections left out, as comments
    modules: list[tuple[str, str, str]] = field(default_factory=list)  # (name, file, comment)
    arrays: dict[str, np.ndarray] = field(default_factory=dict)  # initial_file name -> values

    def render(self) -> str:
        lines = _comment("\n".join(self.header), "")
        if self.top:
            lines.append(yaml.dump(self.top, Dumper=_Dumper, sort_keys=False, default_flow_style=False, width=140, allow_unicode=True).rstrip())
        if self.elements:
            lines.append("elements:")
            for name, spec, comment in self.elements:
                lines.extend(_comment(comment, "  "))
                lines.extend("  " + line for line in _dump({name: spec}).rstrip().splitlines())
        if self.modules:
            lines.append("modules:")
            for name, file, comment in self.modules:
                lines.extend(_comment(comment, "  "))
                lines.append("  " + _dump({name: {"file": file}}).rstrip())
        if self.couplings or self.omitted:
            lines.append("couplings:")
            for coupling, comment in self.couplings:
                lines.extend(_comment(comment, "  "))
                lines.append("  - " + _dump(coupling).strip())
            lines.extend(_comment("\n".join(self.omitted), "  "))
        return "\n".join(lines) + "\n"


def write_tree(out_dir: Path, files: dict[str, ModuleText], texts: dict[str, str], check: Callable[[Path], None], force: bool) -> list[str]:
    """Write ``files`` (relative path -> module) with their arrays, and plain ``texts``, into ``out_dir`` atomically.

    ``check(main_yaml)`` runs on the complete temporary tree and raises to abort. An existing non-empty
    ``out_dir`` is replaced only with ``force``. Returns the relative paths written.
    """
    out_dir = Path(out_dir)
    if out_dir.exists() and not out_dir.is_dir():
        raise CedarImportError(f"{out_dir} exists and is not a directory")
    if out_dir.is_dir() and any(out_dir.iterdir()) and not force:
        raise CedarImportError(f"{out_dir} exists and is not empty; pass --force to replace it")
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.", dir=out_dir.parent))
    old: Optional[Path] = None
    try:
        written = []
        for rel, module in files.items():
            target = tmp / rel
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_text(module.render(), encoding="utf-8")
            written.append(rel)
            for name, array in module.arrays.items():
                np.save(target.parent / name, array)
                written.append(str(Path(rel).parent / name))
        for rel, text in texts.items():
            (tmp / rel).write_text(text, encoding="utf-8")
            written.append(rel)
        check(tmp / "main.yaml")
        if out_dir.exists():
            old = Path(tempfile.mkdtemp(prefix=f".{out_dir.name}.old.", dir=out_dir.parent))
            out_dir.rename(old / "previous")
        tmp.rename(out_dir)
        return written
    finally:
        if tmp.exists():
            shutil.rmtree(tmp, ignore_errors=True)
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)
