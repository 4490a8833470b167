"""A page opened in the system's headless Chromium (Debian's chromium), through Playwright."""

from contextlib import contextmanager
from pathlib import Path
import shutil
from typing import Any, Iterator, List, Tuple

import pytest

CHROMIUM = shutil.which('chromium') or shutil.which('chromium-browser')

#: Marks a test that opens a page: it skips, and says why, where no Chromium is installed.
needs_chromium = pytest.mark.skipif(
    CHROMIUM is None, reason='no Chromium on this machine (Debian package chromium): the '
                             'page is not opened in a browser')


@contextmanager
def opened(page: Path) -> Iterator[Tuple[Any, List[str], List[str]]]:
    """
    Open ``page`` once its plots have drawn; yield (the page, the requests, the errors).

    The requests are every URL it asked for; the errors its console errors and uncaught
    exceptions. Nothing is downloaded: Playwright drives the system's Chromium.
    """
    sync_api = pytest.importorskip('playwright.sync_api', reason='Playwright is not installed')
    with sync_api.sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=CHROMIUM, headless=True,
                                             args=['--no-sandbox'])
        try:
            view = browser.new_page(viewport={'width': 1200, 'height': 900})
            requests: List[str] = []
            problems: List[str] = []
            view.on('request', lambda request: requests.append(request.url))
            view.on('console', lambda message: problems.append(message.text)
                    if message.type == 'error' else None)
            view.on('pageerror', lambda error: problems.append(str(error)))
            view.goto(page.as_uri())
            view.wait_for_selector('canvas', timeout=30_000)
            view.wait_for_timeout(1000)
            yield view, requests, problems
        finally:
            browser.close()
