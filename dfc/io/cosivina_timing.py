"""The step order of a COSIVINA import: dfc steps synchronously, COSIVINA in insertion order.

``timing(mapper)``, after ``Mapper.run()``, marks the reads that are silent on step 1 and refuses orders dfc
cannot express (the rule is in its docstring and docs/import-cosivina.md).
"""

from __future__ import annotations

from dfc.io.cosivina_mapping import Mapper, Read
from dfc.io.cosivina_source import SOURCES, CosElement, CosivinaImportError


def timing(m: Mapper) -> None:
    """Check that dfc's synchronous step reproduces COSIVINA's insertion-order step; mark the reads
    that must be silent on step 1.

    A read of input i by element c is *late* when i is stepped after c (or is c itself): it sees the
    value i had after the previous step. A field's output after step k depends on the field states
    after step k (lag 0). A connective element's value lags by its input's lag, plus 1 for a late
    read; all its field-derived inputs must agree. dfc gives a field, on every step, functions of the
    states before that step, so everything a field reads must arrive with lag 1 in total. Values that
    depend only on stimuli are constant once computed; they may arrive one step late at most (that
    step is silent). A late read of a connective element sees its initial zeros on step 1: silent.
    """
    reads_of: dict[str, list[Read]] = {}
    for r in m.reads:
        if r.internal is None:
            reads_of.setdefault(r.reader.label, []).append(r)
    memo: dict[str, tuple[str, int]] = {}
    stack: list[str] = []

    def late(r: Read) -> int:
        return int(m.by_label[r.source[0]].index >= r.reader.index)

    def info(e: CosElement) -> tuple[str, int]:
        """('field', 0), ('source', 0), ('dynamic', lag) or ('static', first settled step)."""
        if e.cls == "NeuralField":
            return "field", 0
        if e.cls in SOURCES:
            return "source", 0
        if e.label in memo:
            return memo[e.label]
        if e.label in stack:
            loop = " -> ".join(stack[stack.index(e.label):] + [e.label])
            raise CosivinaImportError(f"{e.where()}: loop without a field ({loop}); dfc needs a dynamic element in every loop")
        stack.append(e.label)
        lags: dict[int, str] = {}
        settle = 1
        for r in reads_of.get(e.label, []):
            source = m.by_label[r.source[0]]
            kind, value = info(source)
            if kind in ("field", "dynamic"):
                lags.setdefault(value + late(r), source.label)
            elif kind == "static":
                settle = max(settle, value + late(r))
        stack.pop()
        if len(lags) > 1:
            (a, la), (b, lb) = sorted(lags.items())[:2]
            raise CosivinaImportError(
                f"{e.where()}: combines '{la}' (lagging the fields by {a} step(s)) with '{lb}' (lagging by {b}); "
                "dfc computes all inputs from the same state"
            )
        if lags:
            lag = next(iter(lags))
            if lag > 1:
                raise CosivinaImportError(f"{e.where()}: lags the fields by {lag} steps (it reads '{lags[lag]}' before that is stepped); dfc delays a coupling by one step only")
            if settle > lag + 1:
                raise CosivinaImportError(f"{e.where()}: reads a stimulus-derived input that is not yet computed when the fields need it; move it before '{e.label}' in the file")
            memo[e.label] = ("dynamic", lag)
        else:
            if settle > 2:
                raise CosivinaImportError(f"{e.where()}: its stimulus-derived value takes {settle} steps to arrive; dfc can hold back one step only")
            memo[e.label] = ("static", settle)
        return memo[e.label]

    for e in m.order:
        if e.label in m.chain:
            continue
        own = info(e)
        for r in reads_of.get(e.label, []):
            source = m.by_label[r.source[0]]
            kind, value = info(source)
            r.silent = bool(late(r)) and kind in ("dynamic", "static")
            if own[0] != "field":
                continue
            if kind in ("field", "dynamic") and value + late(r) == 0:
                raise CosivinaImportError(
                    f"{e.where()}: reads '{source.label}', which is stepped before it and so already holds this step's value "
                    "computed from updated fields; dfc computes every input from the state before the step. "
                    f"Move '{source.label}' after '{e.label}' in the file"
                )
            if kind in ("field", "dynamic") and value + late(r) > 1:
                raise CosivinaImportError(f"{e.where()}: reads '{source.label}' two steps late (a true one-step delay); dfc cannot express it")
            if kind == "static" and value + late(r) > 2:
                raise CosivinaImportError(f"{e.where()}: reads '{source.label}' before its stimulus-derived value has arrived; dfc can hold back one step only")


