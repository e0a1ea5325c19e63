"""Reading the JSON of imported files (COSIVINA settings, Cedar architectures) within limits.

``read_json(path, error)`` returns the parsed document or raises ``error`` (the importer's user-error
type) with a message naming the file: not found, not UTF-8, larger than ``MAX_JSON_BYTES``, not JSON
(line and column), a non-finite constant (``NaN``, ``Infinity``), an integer of more than ``MAX_DIGITS``
digits, or nesting deeper than Python can follow.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

from dfc.lang.yamlsource import MAX_DIGITS

MAX_JSON_BYTES = 20_000_000  # the paper's Cedar architecture is 344 KB


def read_json(path: Path, error: Callable[[str], Exception], **hooks: Any) -> Any:
    """The document of ``path``; every problem raises ``error(message)``. ``hooks`` go to ``json.loads``."""
    try:
        size = path.stat().st_size
        if size > MAX_JSON_BYTES:
            raise error(f"{path}: the file is {size / 1e6:.1f} MB; dfc imports files of at most {MAX_JSON_BYTES / 1e6:.0f} MB")
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text (byte {exc.start} is 0x{exc.object[exc.start]:02x}); is this a JSON file?") from None
    except OSError as exc:
        raise error(f"cannot read {path}: {exc.strerror or exc}") from None
    return parse_json_text(text, str(path), error, **hooks)


def parse_json_text(text: str, where: str, error: Callable[[str], Exception], **hooks: Any) -> Any:
    def constant(name: str) -> Any:
        raise error(f"{where}: `{name}` is not a finite number; write a number")

    def integer(digits: str) -> int:
        if len(digits.lstrip("-")) > MAX_DIGITS:
            raise error(f"{where}: an integer of {len(digits.lstrip('-'))} digits; dfc reads numbers of at most {MAX_DIGITS} digits")
        return int(digits)

    try:
        return json.loads(text, parse_constant=constant, parse_int=integer, **hooks)
    except json.JSONDecodeError as exc:
        ends_early = exc.pos >= len(text.rstrip()) or not text.rstrip().endswith(("}", "]"))
        hint = " (the file ends early: truncated?)" if ends_early else ""
        raise error(f"{where}: not valid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}{hint}") from None
    except RecursionError:
        raise error(f"{where}: the JSON nests too deeply for dfc to read") from None
