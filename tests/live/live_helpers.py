"""A real ``dfc live`` server (a subprocess on a free port) and the live page in a real headless Chromium."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
import sys
import threading
import urllib.request
from contextlib import contextmanager
from pathlib import Path
from typing import Iterator

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium") or "chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"]


class Served:
    """``dfc live ARGS --port 0`` running; ``url`` once it listens, ``state()`` from ``/api/state``."""

    def __init__(self, args: list[str]):
        command = [sys.executable, "-m", "dfc.cli.main", "live", *args, "--port", "0"]
        self.process = subprocess.Popen(command, cwd=ROOT, stderr=subprocess.PIPE, stdout=subprocess.DEVNULL, text=True)
        self.lines: list[str] = []
        self.url = ""
        for line in self.process.stderr:  # type: ignore[union-attr]
            self.lines.append(line)
            found = re.search(r"at (http://\S+)", line)
            if found:
                self.url = found.group(1)
                break
        if not self.url:
            self.process.wait(30)
            raise AssertionError("dfc live did not start:\n" + "".join(self.lines))
        self._rest = threading.Thread(target=lambda: self.lines.extend(self.process.stderr), daemon=True)  # type: ignore[arg-type]
        self._rest.start()

    def state(self) -> dict:
        with urllib.request.urlopen(self.url + "api/state", timeout=30) as response:
            return json.loads(response.read())

    def stop(self) -> str:
        """SIGTERM, as Ctrl-C would; the server closes the world and the recording and exits 0."""
        if self.process.poll() is None:
            self.process.terminate()
        code = self.process.wait(60)
        self._rest.join(10)
        assert code == 0, "".join(self.lines)
        return "".join(self.lines)


@contextmanager
def served(*args: str) -> Iterator[Served]:
    server = Served([str(a) for a in args])
    try:
        yield server
    finally:
        if server.process.poll() is None:
            server.process.terminate()
            server.process.wait(60)


def open_page(context, server: Served):
    """The live page, its console errors collected in ``page.problems``, once its first frame is drawn."""
    page = context.new_page()
    problems: list[str] = []
    page.on("console", lambda m: problems.append(f"{m.type}: {m.text}") if m.type == "error" else None)
    page.on("pageerror", lambda e: problems.append(f"pageerror: {e}"))
    page.problems = problems
    page.goto(server.url, wait_until="load")
    page.wait_for_function("window.dfcLive && window.dfcLive.frames > 0", timeout=60_000)
    return page
