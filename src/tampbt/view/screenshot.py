"""Headless Chromium pictures of web pages (the live view, replays): Debian's ``chromium`` and
``chromium-driver`` driven by selenium, fully offline.

WebGL runs on SwiftShader (software GL), so viser's three.js canvas draws on a machine without
a GPU or a display. viser's page fades in over a second or more, so :func:`page_screenshot`
polls screenshots until the picture is drawn and still, bounded by ``wait_s``.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

from tampbt.atomic import write_bytes_atomic
from tampbt.errors import ExecutionError, UsageError

if TYPE_CHECKING:
    from selenium.webdriver.remote.webdriver import WebDriver

__all__ = ["BROWSER_FLAGS", "find_browser", "open_page", "page_screenshot"]

_APT_HINT = "apt-get install chromium chromium-driver"

# Flags every page gets. SwiftShader is named explicitly: Chromium no longer falls back to it
# silently for WebGL, and without WebGL viser's canvas stays empty.
BROWSER_FLAGS: tuple[str, ...] = (
    "--headless=new",
    "--no-sandbox",
    "--use-gl=angle",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--hide-scrollbars",
    "--mute-audio",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-extensions",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)

# viser warns in a corner notification that WebGL is software-rendered: true, but noise in a
# picture meant to show the scene.
_HIDE_SOFTWARE_GL_NOTICE = """
for (const n of document.querySelectorAll('.mantine-Notification-root')) {
  if ((n.textContent || '').includes('Software WebGL')) { n.style.display = 'none'; }
}
"""


def find_browser() -> tuple[Path, Path]:
    """The Chromium binary and its chromedriver, or a :class:`UsageError` naming the packages.

    ``TAMPBT_CHROMIUM`` and ``TAMPBT_CHROMEDRIVER`` override the search of ``PATH``.
    """
    found: list[Path] = []
    for env, names, package in (
        ("TAMPBT_CHROMIUM", ("chromium", "chromium-browser"), "chromium"),
        ("TAMPBT_CHROMEDRIVER", ("chromedriver",), "chromium-driver"),
    ):
        given = os.environ.get(env)
        if given:
            if not (os.path.isfile(given) and os.access(given, os.X_OK)):
                raise UsageError(f"{env}={given} is not an executable file",
                                 hint=f"unset {env} or point it at the program")
            found.append(Path(given))
            continue
        path = next((p for p in map(shutil.which, names) if p), None)
        if path is None:
            raise UsageError(
                f"headless screenshots need {names[0]} (Debian package {package}), "
                "which is not installed", hint=_APT_HINT)
        found.append(Path(path))
    return found[0], found[1]


@contextmanager
def open_page(url: str, width: int = 1280, height: int = 800) -> Iterator[WebDriver]:
    """A headless Chromium showing ``url`` with a ``width`` x ``height`` viewport.

    Each call starts its own browser with a fresh temporary profile, removed afterwards with
    the browser. No network access is needed: selenium is given the chromedriver and the
    browser binary, so selenium-manager never runs.
    """
    if width < 1 or height < 1:
        raise UsageError(f"page size must be positive, not {width}x{height}")
    chromium, chromedriver = find_browser()
    # Imported here: selenium is only needed by whoever takes pictures.
    from selenium import webdriver
    from selenium.common.exceptions import WebDriverException
    from selenium.webdriver.chrome.service import Service

    os.environ.setdefault("SE_OFFLINE", "true")  # belt and braces: never download a driver
    profile = tempfile.mkdtemp(prefix="tampbt-chromium-")
    driver: WebDriver | None = None
    try:
        options = webdriver.ChromeOptions()
        options.binary_location = str(chromium)
        for flag in (*BROWSER_FLAGS, f"--user-data-dir={profile}",
                     f"--window-size={width},{height}"):
            options.add_argument(flag)
        try:
            driver = webdriver.Chrome(options=options,
                                      service=Service(executable_path=str(chromedriver)))
        except WebDriverException as error:
            first = (error.msg or str(error)).strip().splitlines()[0]
            raise ExecutionError(f"headless Chromium did not start: {first}",
                                 hint=f"check that {chromium} and {chromedriver} are the same "
                                 f"version ({_APT_HINT})") from None
        # --window-size counts the (invisible) browser frame; the viewport is set exactly.
        driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", {
            "width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
        try:
            driver.get(url)
        except WebDriverException as error:
            first = (error.msg or str(error)).strip().splitlines()[0]
            raise ExecutionError(f"cannot open {url}: {first}",
                                 hint="is the server running and the port right?") from None
        yield driver
    finally:
        if driver is not None:
            # The browser may already be gone; the profile is removed all the same.
            with contextlib.suppress(Exception):
                driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def _has_canvas(driver: WebDriver) -> bool:
    return bool(driver.execute_script("return document.querySelectorAll('canvas').length > 0"))


def page_screenshot(url: str, out_png: str | Path, width: int = 1280, height: int = 800,
                    wait_s: float = 8.0,
                    ready: Callable[[WebDriver], bool] | None = None,
                    settle_s: float = 1.5) -> Path:
    """Render ``url`` in headless Chromium and write a ``width`` x ``height`` PNG to ``out_png``.

    Waits (at most ``wait_s`` seconds) until ``ready(driver)`` holds (default: the page has a
    canvas) and the picture is drawn (not one uniform colour) and has not changed for
    ``settle_s`` seconds (viser's fade-in is over, and on a busy machine the scene's objects
    arrive after the panels: a shorter window caught the page without them). A page that keeps moving (a live run) is taken as it is when
    ``wait_s`` runs out. The file is written atomically: a failure leaves no partial PNG.

    Raises :class:`UsageError` when Chromium is missing and :class:`ExecutionError` when the
    page is not ready or still blank after ``wait_s``.
    """
    from PIL import Image

    out = Path(out_png)
    if not out.parent.is_dir():
        raise UsageError("the screenshot's folder does not exist", file=out.parent,
                         hint="create it first or choose another path")
    is_ready = ready if ready is not None else _has_canvas
    from selenium.common.exceptions import WebDriverException

    try:
        with open_page(url, width=width, height=height) as driver:
            deadline = time.monotonic() + wait_s
            png: bytes | None = None
            drawn = False
            previous: bytes | None = None
            same_since = 0.0
            while True:
                if is_ready(driver):
                    driver.execute_script(_HIDE_SOFTWARE_GL_NOTICE)
                    png = driver.get_screenshot_as_png()
                    pixels = Image.open(io.BytesIO(png)).convert("RGB")
                    low, high = zip(*pixels.getextrema(), strict=True)
                    drawn = low != high
                    raw = pixels.tobytes()
                    now = time.monotonic()
                    if raw != previous:
                        previous, same_since = raw, now
                    elif drawn and now - same_since >= settle_s:
                        break
                if time.monotonic() >= deadline:
                    break
                time.sleep(0.25)
            if png is None:
                raise ExecutionError(f"the page at {url} was not ready after {wait_s:g} s",
                                     hint="raise wait_s or check the page loads")
            if not drawn:
                raise ExecutionError(f"the page at {url} stayed blank for {wait_s:g} s",
                                     hint="WebGL may not work in this Chromium; raise wait_s")
    except WebDriverException as error:
        # e.g. "Timed out receiving message from renderer": software WebGL too slow
        first = (error.msg or str(error)).strip().splitlines()[0]
        raise ExecutionError(f"headless Chromium gave up on the page: {first}",
                             hint="the machine may be too busy to draw WebGL without a "
                             "GPU; try again, or a smaller size") from None
    write_bytes_atomic(out, png)
    return out
