"""``dfc live`` in a real headless Chromium: the page draws the run, and the run obeys the page."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from dfc.viz.run import Run

from live_helpers import ROOT, open_page, served

pytestmark = pytest.mark.browser
DETECTION = ROOT / "examples" / "detection.yaml"
FIELD_2D = ROOT / "examples" / "field_2d.yaml"
POINTER = ROOT / "examples" / "worlds" / "pointer.yaml"


def frames_later(page, count: int = 3) -> None:
    seen = page.evaluate("dfcLive.frames")
    page.wait_for_function(f"dfcLive.frames >= {seen + count}", timeout=60_000)


@pytest.mark.parametrize("file, element", [(DETECTION, "u"), (FIELD_2D, "u")], ids=["1-D curve", "2-D heatmap"])
def test_the_page_draws_a_field_that_changes_between_frames(browser, file: Path, element: str):
    with served(file, "--seed", "1") as server:
        page = open_page(browser, server)
        page.wait_for_function(f"dfcLive.last['{element}'] && dfcLive.last['{element}'].u", timeout=60_000)
        frames_later(page, 1)
        canvas = page.locator(f'[id="panel-{element}"] canvas').first
        before = canvas.evaluate("c => c.toDataURL()")
        values = page.evaluate(f"Array.from(dfcLive.last['{element}'].u.data)")
        frames_later(page)
        after = canvas.evaluate("c => c.toDataURL()")
        later = page.evaluate(f"Array.from(dfcLive.last['{element}'].u.data)")
        assert before != after, "the drawing changed"
        assert values != later, "the field's values changed"
        assert page.locator("#step-count").inner_text() != "0"
        assert page.problems == []
        page.close()
        server.stop()


def test_moving_a_slider_changes_the_run_as_p_does(browser, tmp_path: Path):
    steps = ["--steps", "150", "--seed", "1"]
    with served(DETECTION, *steps, "--paused", "--speed", "max", "--record", tmp_path / "live.h5") as server:
        page = open_page(browser, server)
        page.locator('.param[data-key="stimulus_strength"] input[type=range]').fill("3")
        page.wait_for_selector('.param.changed[data-key="stimulus_strength"]:not(.pending)', timeout=60_000)
        assert server.state()["changed"] == {"stimulus_strength": 3.0}
        page.locator("#run").click()
        page.wait_for_function("dfcLive.state === 'ended'", timeout=120_000)
        assert page.locator("#step-count").inner_text() == "150 / 150"
        assert page.problems == []
        page.close()
        server.stop()
    for name, extra in (("plain.h5", []), ("given.h5", ["-p", "stimulus_strength=3"])):
        command = [sys.executable, "-m", "dfc.cli.main", "run", str(DETECTION), *steps, "--record", str(tmp_path / name), "-q", *extra]
        subprocess.run(command, cwd=ROOT, check=True, capture_output=True)
    live, plain, given = (Run.open(tmp_path / n).values("u") for n in ("live.h5", "plain.h5", "given.h5"))
    assert live.shape == plain.shape == (150, 100)
    assert not np.allclose(live, plain), "the slider changed the run"
    np.testing.assert_array_equal(live, given)


def test_pause_stops_the_step_counter_and_step_runs_that_many(browser):
    with served(DETECTION, "--seed", "1") as server:
        page = open_page(browser, server)
        page.wait_for_function("dfcLive.step > 5", timeout=60_000)
        page.locator("#pause").click()
        page.wait_for_function("dfcLive.state === 'paused'", timeout=30_000)
        shown = page.locator("#step-count").inner_text()
        at = server.state()["step"]
        time.sleep(1.0)  # a running detection run would take 50 steps in this second
        assert server.state()["step"] == at and page.locator("#step-count").inner_text() == shown == str(at)
        page.locator("#step-n").fill("7")
        page.locator("#step").click()
        page.wait_for_function(f"dfcLive.step === {at + 7}", timeout=30_000)
        assert server.state()["step"] == at + 7
        page.locator("#run").click()
        page.wait_for_function(f"dfcLive.step > {at + 7}", timeout=30_000)
        page.locator("#reset").click()
        page.wait_for_function("dfcLive.step < 20", timeout=30_000)
        assert page.problems == []
        page.close()
        server.stop()


def test_the_diagram_selects_plots_and_opens_modules(browser):
    file = ROOT / "examples" / "modules_twice.yaml"
    with served(file) as server:
        page = open_page(browser, server)
        modules = page.locator("nav#modules button").evaluate_all("bs => bs.map(b => b.dataset.module)")
        assert modules[-1] == "*" and len(modules) >= 3
        collapsed = page.locator('#diagram[data-module=""] g.module.collapsed').first
        collapsed.wait_for(timeout=30_000)
        target = collapsed.get_attribute("id")[len("mod-"):]
        collapsed.click()
        assert page.locator("nav#modules button.active").get_attribute("data-module") == target
        node = page.locator(f'#diagram[data-module="{target}"] g.node.element.kind-field').first
        node.wait_for(timeout=30_000)
        element = node.get_attribute("id")[len("el-"):]
        node.click()
        assert "highlight" in page.locator(f'[id="panel-{element}"]').get_attribute("class")
        assert page.locator(".panel.highlight").count() == 1
        assert page.problems == []
        page.close()
        server.stop()


def test_a_world_shows_its_counters_and_events_to_every_page(browser):
    world = f"{ROOT / 'examples' / 'worlds' / 'pointer.py'}:make_world"
    with served(POINTER, "--world", world, "--speed", "10", "--world-option", "period_ms=500") as server:
        page = open_page(browser, server)
        assert page.locator("#world-box").is_visible()
        page.wait_for_function("document.querySelectorAll('#events li').length >= 3", timeout=60_000)
        counters = page.locator("#counters").inner_text()
        assert "jumps" in counters and "hits" in counters
        assert "respawn" in page.locator("#events").inner_text()
        page.locator("#pause").click()
        page.wait_for_function("dfcLive.state === 'paused'", timeout=30_000)
        count = server.state()["events"]
        listed = f"dfcLive.events === {count} && document.querySelectorAll('#events li').length === {min(count, 300)}"  # the newest 300
        page.wait_for_function(listed, timeout=30_000)
        later = open_page(browser, server)  # a page opened later lists the events from the start
        later.wait_for_function(listed, timeout=30_000)
        later.locator("#reset").click()
        page.wait_for_function("document.querySelectorAll('#events li').length === 0", timeout=30_000)
        assert server.state()["world"]["jumps"] == 0
        assert page.problems == [] and later.problems == []
        later.close()
        page.close()
        out = server.stop()
    assert "stopped at step" in out
