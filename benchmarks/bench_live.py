"""What the live view costs the simulation, and the frame rate its page keeps, on the curiosity architecture.

Run: ``.venv/bin/python benchmarks/bench_live.py [--rounds 3] [--seconds 8] [--refresh 20]``.

Three ways of running curiosity (38 fields, 17 of them 100×100; no world, so only the view's cost is
measured) as fast as it goes, each in a process of its own, interleaved ``rounds`` times (the median is
reported, since the machine is shared):

* ``dfc run``: headless, the steps/s it reports;
* ``dfc live``, no page: the server stepping with nobody watching (steps/s from ``/api/state``);
* ``dfc live`` + page: a headless Chromium (1500×1000) showing every drawable element of every module
  ("all": 38 fields, 15 memory traces, 2 boosts, 12 top-level inputs; all of them are sent in every frame,
  the page draws those in view) at the default refresh; steps/s from ``/api/state``, frames drawn per
  second from the page itself (``dfcLive.frames``), and the time the simulation thread spent taking
  and encoding frames (``frame_seconds``).

The slowdown is 1 - (steps/s with the page) / (steps/s of ``dfc run``). The page's browser competes with
the simulation for the cores (two here), so the same is measured once more without it: in one process,
``Simulator.run`` against a ``LiveRun`` whose frames are taken as fast as they come.
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import statistics
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from typing import Any, Optional

ROOT = Path(__file__).resolve().parents[1]
CURIOSITY = ROOT / "architectures" / "curiosity" / "curiosity.yaml"
CHROMIUM = shutil.which("chromium") or "chromium"
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking"]


def dfc(*args: str) -> list[str]:
    return [sys.executable, "-m", "dfc.cli.main", *args]


def headless_rate(seconds: float, guess: float) -> float:
    """steps/s that ``dfc run`` reports for ≈ ``seconds`` of stepping."""
    steps = max(200, int(seconds * guess))
    done = subprocess.run(dfc("run", str(CURIOSITY), "--steps", str(steps), "-q"), cwd=ROOT, capture_output=True, text=True, check=True)
    found = re.search(r"([\d,]+) steps/s", done.stderr)
    if not found:
        raise RuntimeError(f"dfc run said: {done.stderr}")
    return float(found.group(1).replace(",", ""))


class Live:
    """``dfc live curiosity --speed max`` on a free port."""

    def __init__(self, refresh: float):
        self.process = subprocess.Popen(dfc("live", str(CURIOSITY), "--speed", "max", "--refresh", str(refresh), "--port", "0"), cwd=ROOT, stderr=subprocess.PIPE, text=True)
        self.url = ""
        for line in self.process.stderr:  # type: ignore[union-attr]
            found = re.search(r"at (http://\S+)", line)
            if found:
                self.url = found.group(1)
                break
        if not self.url:
            raise RuntimeError("dfc live did not start")

    def state(self) -> dict[str, Any]:
        with urllib.request.urlopen(self.url + "api/state", timeout=30) as response:
            return json.loads(response.read())

    def close(self) -> None:
        self.process.terminate()
        self.process.wait(60)


def live_rate(refresh: float, seconds: float, page: bool) -> dict[str, Optional[float]]:
    """steps/s, frames/s drawn by the page (None without a page) and the simulation thread's time spent on
    frames (ms per frame, share of the wall time), over ``seconds`` after a warm-up."""
    live = Live(refresh)
    try:
        if not page:
            time.sleep(2.0)
            return _window(live, seconds, None)
        from playwright.sync_api import sync_playwright

        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=CHROMIUM, args=FLAGS, headless=True)
            view = browser.new_page(viewport={"width": 1500, "height": 1000})
            view.goto(live.url)
            view.wait_for_function("window.dfcLive && dfcLive.frames > 0", timeout=120_000)
            view.locator('nav#modules button[data-module="*"]').click()
            view.wait_for_function("dfcLive.frames > 10", timeout=120_000)
            measured = _window(live, seconds, view)
            browser.close()
            return measured
    finally:
        live.close()


def _browser_seconds() -> float:
    """CPU seconds used so far by the Chromium processes this benchmark started (psutil)."""
    import psutil

    total = 0.0
    for child in psutil.Process().children(recursive=True):
        try:
            if "chrom" in child.name().lower():
                times = child.cpu_times()
                total += times.user + times.system
        except psutil.NoSuchProcess:
            pass
    return total


def _window(live: Live, seconds: float, view: Any) -> dict[str, Optional[float]]:
    first, t0 = live.state(), time.perf_counter()
    drawn0 = view.evaluate("dfcLive.frames") if view is not None else 0
    browser0 = _browser_seconds() if view is not None else 0.0
    time.sleep(seconds)
    last, t1 = live.state(), time.perf_counter()
    drawn1 = view.evaluate("dfcLive.frames") if view is not None else 0
    browser = _browser_seconds() - browser0 if view is not None else None
    sent = last["frames"] - first["frames"]
    building = last["frame_seconds"] - first["frame_seconds"]
    return {
        "steps_per_s": (last["step"] - first["step"]) / (t1 - t0),
        "frames_per_s": (drawn1 - drawn0) / (t1 - t0) if view is not None else None,
        "frame_ms": 1000.0 * building / sent if sent else None,
        "frame_share": building / (t1 - t0),
        "browser_ms_per_frame": 1000.0 * browser / max(drawn1 - drawn0, 1) if browser is not None else None,
        "browser_share": browser / (t1 - t0) if browser is not None else None,
    }


def in_process(rounds: int, seconds: float, refresh: float) -> dict[str, float]:
    """The simulation thread's own cost, without a browser competing for the cores: one compiled curiosity,
    stepped alternately by ``Simulator.run`` on this thread (as ``dfc run`` does) and by a ``LiveRun`` whose
    frames (every drawable element, 2-D ones as u only, as the page asks for them, at ``refresh``) go to a
    consumer that takes each one at once."""
    from dfc.lang.diagnostics import Diagnostics
    from dfc.live.runner import LiveRun
    from dfc.app.job import Job, prepare, start

    job = Job(CURIOSITY, steps=0)
    prepared = prepare(job, Diagnostics())
    prepared.stepper.wait_native()
    session = start(job, prepared)
    plain, live_rates, shares = [], [], []
    for _ in range(rounds):
        started, first = time.perf_counter(), session.sim.step_index
        while time.perf_counter() - started < seconds:
            session.sim.run(steps=50)
        plain.append((session.sim.step_index - first) / (time.perf_counter() - started))
        live = LiveRun(job, prepared, session, refresh_hz=refresh, speed=None)
        live.subscribe([(s.id, c) for s in live.shown for c in (s.channels if len(s.shape) < 2 else ("u",))])
        live.publish = lambda header, message, live=live: live.want_frame()
        live.start()
        time.sleep(1.0)
        first, spent, started = live.status()["step"], live.frame_seconds, time.perf_counter()
        time.sleep(seconds)
        status, wall = live.status(), time.perf_counter() - started
        live.stop()
        live_rates.append((status["step"] - first) / wall)
        shares.append((status["frame_seconds"] - spent) / wall)
    run, watched = statistics.median(plain), statistics.median(live_rates)
    return {"plain_steps_per_s": run, "live_steps_per_s": watched, "slowdown": 1.0 - watched / run, "frame_share": statistics.median(shares), "samples": {"plain": plain, "live": live_rates}}


def measure(rounds: int = 3, seconds: float = 8.0, refresh: float = 20.0) -> dict[str, Any]:
    """Medians over ``rounds`` interleaved rounds: steps/s of the three ways, frames/s, the slowdown."""
    subprocess.run(dfc("run", str(CURIOSITY), "--steps", "5", "-q"), cwd=ROOT, capture_output=True, check=True)  # the kernels' cache
    runs, alone, watched = [], [], []
    for _ in range(rounds):
        runs.append(headless_rate(seconds, runs[-1] if runs else 150.0))
        alone.append(live_rate(refresh, seconds, page=False))
        watched.append(live_rate(refresh, seconds, page=True))
    run = statistics.median(runs)
    thread = in_process(rounds, seconds, refresh)

    def median(rows: list[dict[str, Any]], key: str) -> float:
        return statistics.median(r[key] for r in rows)

    return {
        "refresh_hz": refresh, "rounds": rounds, "seconds": seconds,
        "run_steps_per_s": run, "live_steps_per_s": median(alone, "steps_per_s"), "live_page_steps_per_s": median(watched, "steps_per_s"),
        "page_frames_per_s": median(watched, "frames_per_s"), "frame_ms": median(watched, "frame_ms"), "frame_share": median(watched, "frame_share"),
        "browser_ms_per_frame": median(watched, "browser_ms_per_frame"), "browser_share": median(watched, "browser_share"),
        "slowdown": 1.0 - median(watched, "steps_per_s") / run, "slowdown_no_page": 1.0 - median(alone, "steps_per_s") / run,
        "thread": thread, "samples": {"run": runs, "live": alone, "live_page": watched},
    }


def main(argv: Optional[list[str]] = None) -> dict[str, Any]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--seconds", type=float, default=8.0, help="length of each measuring window")
    parser.add_argument("--refresh", type=float, default=20.0, help="the page's refresh (dfc live's default: 20)")
    args = parser.parse_args(argv)
    result = measure(args.rounds, args.seconds, args.refresh)
    print(f"\nlive view on curiosity (no world, speed max), refresh {result['refresh_hz']:g} Hz, median of {result['rounds']} rounds of {result['seconds']:g} s")
    print(f"{'':28}{'steps/s':>10}{'vs dfc run':>12}{'frames/s':>10}")
    rows = (("dfc run (headless)", result["run_steps_per_s"], None, None), ("dfc live, no page", result["live_steps_per_s"], -result["slowdown_no_page"], None), ("dfc live + page (all fields)", result["live_page_steps_per_s"], -result["slowdown"], result["page_frames_per_s"]))
    for name, rate, change, frames in rows:
        print(f"{name:28}{rate:>10,.0f}{'' if change is None else f'{change:+.1%}':>12}{'' if frames is None else f'{frames:.1f}':>10}")
    print(f"the simulation thread spends {result['frame_ms']:.2f} ms taking and encoding a frame of all 67 elements: {result['frame_share']:.1%} of its time")
    print(f"the browser spends {result['browser_ms_per_frame']:.1f} ms of CPU per frame drawn: {result['browser_share']:.0%} of a core")
    thread = result["thread"]
    print(f"in one process, no browser: Simulator.run {thread['plain_steps_per_s']:,.0f} steps/s, LiveRun sending every element at {result['refresh_hz']:g} Hz "
          f"{thread['live_steps_per_s']:,.0f} steps/s ({-thread['slowdown']:+.1%}; frames {thread['frame_share']:.1%} of the time)")
    samples = {k: [round(v) if isinstance(v, float) else round(v["steps_per_s"]) for v in vs] for k, vs in result["samples"].items()}
    samples.update({f"in_process_{k}": [round(v) for v in vs] for k, vs in thread["samples"].items()})
    print("samples (steps/s): " + json.dumps(samples))
    return result


if __name__ == "__main__":
    main()
