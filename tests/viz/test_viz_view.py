"""``dfc view``: one self-contained HTML report, driven in a real headless Chromium."""

from __future__ import annotations

import re
import shutil
from pathlib import Path
from typing import Iterator

import pytest
from playwright.sync_api import BrowserContext, Page, sync_playwright
from typer.testing import CliRunner

from dfc.cli.main import app
from dfc.viz.run import Run

runner = CliRunner()
CHROMIUM = shutil.which("chromium") or "chromium"  # wherever the system put it (tools/prereqs.sh checks it is there)
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def report(run: Path, out: Path) -> Path:
    result = runner.invoke(app, ["view", str(run), "-o", str(out)])
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory) -> Iterator[BrowserContext]:
    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM, args=FLAGS, headless=True, viewport={"width": 1280, "height": 900}
        )
        yield context
        context.close()


class Opened:
    """A page with every console message, page error and request it made."""

    def __init__(self, context: BrowserContext, file: Path):
        self.page: Page = context.new_page()
        self.console: list[str] = []
        self.failed: list[str] = []
        self.requests: list[str] = []
        self.page.on("console", lambda m: self.console.append(f"{m.type}: {m.text}") if m.type in ("error", "warning") else None)
        self.page.on("pageerror", lambda e: self.console.append(f"pageerror: {e}"))
        self.page.on("requestfailed", lambda r: self.failed.append(r.url))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.goto(file.as_uri(), wait_until="load")


def test_the_report_is_self_contained(tmp_path: Path, world_recording: Path):
    text = report(world_recording, tmp_path / "run.html").read_text(encoding="utf-8")
    external = [u for u in re.findall(r"""(?:src|href)\s*=\s*["']([^"']+)""", text) if not u.startswith(("data:", "#"))]
    assert external == []
    assert not re.search(r"https?://(?!www\.w3\.org/)", text), "only SVG namespace URIs may name a web address"
    assert "dmp 1: first error &lt;b&gt;" in text, "event details are escaped"


@pytest.mark.browser
def test_report_in_chromium_one_panel_per_probe_and_click_to_highlight(tmp_path: Path, browser: BrowserContext, world_recording: Path):
    file = report(world_recording, tmp_path / "run.html")
    run = Run.open(world_recording)
    opened = Opened(browser, file)
    page = opened.page
    assert opened.console == [] and opened.failed == []
    assert all(u.startswith(("file:", "data:")) for u in opened.requests), opened.requests

    panels = page.locator("section.panel")
    assert panels.count() == len(run.probes)
    assert sorted(panels.evaluate_all("ps => ps.map(p => p.dataset.probe)")) == sorted(run.probes)
    assert page.locator("section.panel img").evaluate_all("imgs => imgs.every(i => i.complete && i.naturalWidth > 300)")

    network = run.network()
    modules = network.architecture.modules
    assert page.locator("#diagram svg").count() == len(modules), "the overview and one diagram per module"
    assert page.locator("#diagram .view:visible").count() == 1, "one at a time"
    assert page.locator("#diagram g.node.element").count() == len(network.architecture.elements), "each element drawn once"
    assert page.locator("#diagram g.cluster").count() == len(modules) - 1
    assert page.locator("#diagram g.node.probed").count() == len(run.probes)
    overview = page.locator('#diagram .view[data-module=""]')
    assert overview.is_visible() and overview.locator("g.node.module.box").count() == len(modules[""].submodules)
    assert page.locator('[id="el-left.field"]').is_hidden(), "inside a module: not in the overview"

    overview.locator('[id="mod-left"]').click()
    assert page.locator('#diagram .view[data-module="left"]').is_visible() and overview.is_hidden()
    assert page.locator("#crumbs").inner_text() == "architecture › left"
    page.locator('[id="el-left.field"]').click()
    target = page.locator('[id="panel-left.field"]')
    assert "highlight" in target.get_attribute("class")
    assert page.locator("section.panel.highlight").count() == 1
    box = target.bounding_box()
    assert box is not None and 0 <= box["y"] < 900, "the panel is scrolled into view"
    assert "left.field · field · 1-D 50 · recorded: left.field" in page.locator("#selection").inner_text()
    assert "selected" in page.locator('[id="el-left.field"]').get_attribute("class")

    page.locator('#crumbs a[data-module=""]').click()
    assert overview.is_visible()
    overview.locator('[id="mod-right"]').click()
    page.locator('[id="el-right.trace"]').click(force=True)
    assert page.locator("section.panel.highlight").count() == 0
    assert "right.trace · memory_trace" in page.locator("#selection").inner_text() and "not recorded" in page.locator("#selection").inner_text()

    page.locator('[id="panel-decision.select"] h3').click()
    assert page.locator('[id="el-decision.select"]').is_visible(), "the panel's title opens the diagram its element is in"
    assert "selected" in page.locator('[id="el-decision.select"]').get_attribute("class")
    assert page.locator("#crumbs").inner_text() == "architecture › decision"
    page.locator('#diagram .view[data-module="decision"] [id="mod-decision.detect"]').click()
    assert page.locator('[id="el-decision.detect.node"]').is_visible()
    assert page.locator("#crumbs").inner_text() == "architecture › decision › detect"

    rows = page.locator("#events-table tbody tr")
    assert rows.count() == len(run.events)
    assert "dmp 1: first error <b>" in rows.nth(len(run.events) - 1).inner_text()
    assert opened.console == [] and opened.failed == []
    opened.page.close()


@pytest.mark.browser
def test_report_of_a_real_run_with_2d_probes(tmp_path: Path, browser: BrowserContext, recording: Path):
    file = report(recording, tmp_path / "every_kind.html")
    opened = Opened(browser, file)
    page = opened.page
    assert opened.console == [] and opened.failed == []
    assert page.locator("section.panel").count() == 6
    assert page.locator("#events").inner_text().strip() == "no world events recorded"
    page.locator('[id="el-weights"]').click()
    assert page.locator('[id="panel-weights:weights"]').get_attribute("class") == "panel highlight"
    fitted = "fit" in (page.locator("#diagram").get_attribute("class") or "")
    page.locator("#fit").click()
    assert fitted != ("fit" in (page.locator("#diagram").get_attribute("class") or ""))
    opened.page.close()
