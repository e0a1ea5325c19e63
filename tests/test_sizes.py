"""No module of dfc/ over about 500 lines: one module can be read alone (a kind, a stage, a backend each)."""

from __future__ import annotations

from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "dfc"
LIMIT = 520

PENDING_IR_REFACTOR: set[str] = set()
"""Files of dfc/compiler or dfc/ir over the limit while the step-IR refactor (issue 15) is underway: listed by the
test, let pass (none today: codegen.py and native.py are already below it). TODO(lead): remove when it lands."""


def test_no_module_of_dfc_is_over_the_limit():
    sizes = {str(p.relative_to(PACKAGE.parent)): len(p.read_text(encoding="utf-8").splitlines()) for p in sorted(PACKAGE.rglob("*.py"))}
    assert sizes, "no module found: the test would pass whatever the sizes"
    over = {path: n for path, n in sizes.items() if n > LIMIT}
    pending = {path: n for path, n in over.items() if path in PENDING_IR_REFACTOR}
    if pending:
        print("over the limit until the IR refactor lands (PENDING_IR_REFACTOR): " + ", ".join(f"{p} ({n} lines)" for p, n in pending.items()))
    rest = {path: n for path, n in over.items() if path not in PENDING_IR_REFACTOR}
    assert not rest, f"modules over {LIMIT} lines (split them along a natural seam): " + ", ".join(f"{p} ({n})" for p, n in rest.items())
