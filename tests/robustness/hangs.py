"""``no_hang``: fail an in-process call that does not return in time (SIGALRM, main thread only)."""

from __future__ import annotations

import signal
from contextlib import contextmanager
from typing import Any, Iterator


@contextmanager
def no_hang(what: str, seconds: int = 20) -> Iterator[None]:
    """Raise ``TimeoutError`` naming ``what`` when the block runs longer than ``seconds``."""

    def expired(signum: int, frame: Any) -> None:
        raise TimeoutError(f"{what}: no answer after {seconds} s (a hang)")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
