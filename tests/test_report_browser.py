"""report.html in a real headless browser: the 3-D view and the pictures render (not blank).

Needs a Chromium binary (Debian: ``apt-get install chromium``; .ci/run installs it);
skipped with the reason where there is none.
"""

from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from splinecad.cli import main

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "chrome")
WIDTH = 1200


def _browser() -> str:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    pytest.skip("no headless browser installed (apt-get install chromium)")


def _chromium(browser: str, *args: str, height: int = 1000) -> subprocess.CompletedProcess:  # type: ignore[type-arg]
    cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           "--no-first-run", "--disable-extensions", "--force-device-scale-factor=1",
           "--virtual-time-budget=5000", f"--window-size={WIDTH},{height}", *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=180, check=False)


@pytest.fixture(scope="module")
def report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    pytest.importorskip("matplotlib")
    out = tmp_path_factory.mktemp("browser") / "report"
    code = main(["validate", "--cases", "1", "--category", "clamped,c2-periodic",
                 "--jobs", "1", "--no-progress", "--report", str(out)])
    assert code == 0
    return out / "report.html"


def test_report_renders_in_a_headless_browser(report: Path, tmp_path: Path) -> None:
    browser = _browser()
    url = report.resolve().as_uri()
    dom = _chromium(browser, "--dump-dom", url)
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert re.search(r"<canvas[^>]*data-drawn=\"[1-9]", dom.stdout), "the 3-D view never drew"
    m = re.search(r"data-layout=\"([^\"]*)\"", dom.stdout)
    assert m, "the layout script did not run"
    layout = json.loads(html.unescape(m.group(1)))
    boxes = layout["boxes"]
    assert [b["kind"] for b in boxes].count("canvas") == 1
    pictures = [b for b in boxes if b["kind"] == "img"]
    assert len(pictures) >= 4 and all(b["ok"] for b in pictures), pictures  # decoded
    shot = tmp_path / "report.png"
    height = int(layout["height"]) + 20
    res = _chromium(browser, f"--screenshot={shot}", url, height=height)
    assert res.returncode == 0 and shot.is_file(), res.stderr[-2000:]
    from PIL import Image

    with Image.open(shot) as im:
        rgb = np.asarray(im.convert("RGB"), dtype=np.float64)
    assert rgb.shape[1] == WIDTH and rgb.shape[0] >= height - 40
    for b in boxes:
        x0, y0 = int(b["x"]) + 2, int(b["y"]) + 2
        x1, y1 = int(b["x"] + b["w"]) - 2, int(b["y"] + b["h"]) - 2
        assert x1 - x0 > 50 and y1 - y0 > 50, b
        region = rgb[y0:y1, x0:x1]
        colours = len(np.unique(region.reshape(-1, 3), axis=0))
        dark = float((region.sum(axis=-1) < 300).mean())  # lines and text drawn
        assert region.std() > 10 and colours > 8 and dark > 0.002, (b, region.std(), colours)
    # the 3-D view shows the curve (the darkest strokes), not only its frame
    c = next(b for b in boxes if b["kind"] == "canvas")
    view = rgb[int(c["y"]) + 30: int(c["y"] + c["h"]) - 30, int(c["x"]) + 10:
               int(c["x"] + c["w"]) - 160]
    assert float((view.sum(axis=-1) < 120).mean()) > 0.002
