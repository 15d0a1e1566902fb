"""Headless Chromium screenshots (tampbt.view.screenshot): a real viser scene rendered through
SwiftShader WebGL, checked by its pixels. Skips without chromium unless
TAMPBT_REQUIRE_BROWSER=1 (CI), where a missing browser is a failure."""

from __future__ import annotations

import io
import os
import socket
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from PIL import Image
from selenium.webdriver.remote.webdriver import WebDriver

from tampbt.errors import ExecutionError, UsageError
from tampbt.view.screenshot import find_browser, open_page, page_screenshot


def _need_browser() -> None:
    try:
        find_browser()
    except UsageError as error:
        if os.environ.get("TAMPBT_REQUIRE_BROWSER") == "1":
            pytest.fail(f"TAMPBT_REQUIRE_BROWSER=1 but {error}")
        pytest.skip(str(error))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


BOX_RGB = (40, 200, 60)  # a green nothing else on viser's page has


@pytest.fixture
def box_scene() -> Iterator[str]:
    _need_browser()
    import viser

    server = viser.ViserServer(host="127.0.0.1", port=_free_port(), verbose=False)
    server.scene.add_box("/box", color=BOX_RGB, dimensions=(1.0, 1.0, 1.0))
    try:
        yield f"http://127.0.0.1:{server.get_port()}"
    finally:
        server.stop()


def _green_fraction(pixels: np.ndarray) -> float:
    r, g, b = (pixels[..., i].astype(int) for i in range(3))
    # Lit and shaded faces differ in brightness, not in which channel dominates.
    return float(((g > 100) & (g > r + 60) & (g > b + 60)).mean())


def test_viser_box_is_rendered(box_scene: str, tmp_path: Path) -> None:
    def box_drawn(driver: WebDriver) -> bool:
        # the panels draw before the box arrives over the websocket on a busy machine
        shot = np.asarray(Image.open(io.BytesIO(driver.get_screenshot_as_png())).convert("RGB"))
        return _green_fraction(shot) > 0.01

    out = page_screenshot(box_scene, tmp_path / "box.png", width=800, height=600,
                          wait_s=40.0, ready=box_drawn)
    assert out == tmp_path / "box.png"
    image = Image.open(out)
    assert image.size == (800, 600)
    pixels = np.asarray(image.convert("RGB"))
    assert pixels.std() > 5, "the screenshot is (nearly) uniform"
    # A 1 m box at viser's default camera covers a few percent of the view.
    assert _green_fraction(pixels) > 0.01
    # The box sits in the middle of the view, not only in a corner widget.
    h, w = pixels.shape[:2]
    assert _green_fraction(pixels[h // 3: 2 * h // 3, w // 3: 2 * w // 3]) > 0.1
    assert [p.name for p in tmp_path.iterdir()] == ["box.png"]  # no temporary left behind


def test_open_page_gives_the_viewport_asked_for(box_scene: str) -> None:
    with open_page(box_scene, width=640, height=480) as driver:
        size = driver.execute_script("return [window.innerWidth, window.innerHeight]")
        profile = driver.capabilities["chrome"]["userDataDir"]
        assert size == [640, 480]
        assert Path(profile).is_dir()
    assert not Path(profile).exists()  # the fresh profile is removed with the browser


def test_blank_page_is_an_error_and_writes_nothing(tmp_path: Path) -> None:
    _need_browser()
    blank = "data:text/html,<body style='margin:0;background:%23fff'><canvas></canvas></body>"
    with pytest.raises(ExecutionError, match="stayed blank"):
        page_screenshot(blank, tmp_path / "blank.png", wait_s=1.0)
    assert list(tmp_path.iterdir()) == []


def test_missing_folder_is_a_usage_error(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="folder does not exist"):
        page_screenshot("http://127.0.0.1:9/", tmp_path / "no" / "x.png")


def test_missing_browser_names_the_apt_packages(tmp_path: Path,
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("TAMPBT_CHROMIUM", raising=False)
    monkeypatch.delenv("TAMPBT_CHROMEDRIVER", raising=False)
    with pytest.raises(UsageError) as caught:
        page_screenshot("http://127.0.0.1:9/", tmp_path / "x.png")
    assert "apt-get install chromium chromium-driver" in str(caught.value)
    assert list(tmp_path.iterdir()) == []


def test_bad_browser_override_is_a_usage_error(tmp_path: Path,
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("TAMPBT_CHROMIUM", str(tmp_path / "nothing"))
    with pytest.raises(UsageError, match="TAMPBT_CHROMIUM"):
        find_browser()
