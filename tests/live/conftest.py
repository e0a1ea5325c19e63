"""The headless Chromium of the live page's tests (one per module)."""

from __future__ import annotations

import pytest

from live_helpers import CHROMIUM, FLAGS


@pytest.fixture(scope="module")
def browser(tmp_path_factory: pytest.TempPathFactory):
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        context = playwright.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")), executable_path=CHROMIUM, args=FLAGS, headless=True, viewport={"width": 1400, "height": 950}
        )
        yield context
        context.close()
