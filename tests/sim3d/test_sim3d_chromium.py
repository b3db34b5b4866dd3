"""Rendered clips play in Chromium (H.264, yuv420p): the browser decodes and advances them."""

from __future__ import annotations

import shutil

import numpy as np
import pytest

from lfo.sim3d.render import Renderer, caption, write_clip
from lfo.sim3d.scene import Scene


@pytest.mark.slow
def test_clip_plays_in_chromium(tmp_path):
    sync_api = pytest.importorskip("playwright.sync_api")
    browser_path = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser_path is None:
        pytest.skip("no chromium on PATH")
    scene = Scene.build()
    scene.reset([[0.2, 0.1, 0.3], [-0.3, -0.1, -0.5]])
    with Renderer(scene, 320, 240) as r:
        frame = r.rgb()
    clip = tmp_path / "clip.mp4"
    n = write_clip(clip, (caption(np.roll(frame, 4 * i, axis=1), "Slide A past B") for i in range(45)))
    (tmp_path / "play.html").write_text('<video id="v" src="clip.mp4" muted></video>')
    with sync_api.sync_playwright() as p:
        browser = p.chromium.launch(executable_path=browser_path, args=["--autoplay-policy=no-user-gesture-required"])
        try:
            page = browser.new_page()
            page.goto((tmp_path / "play.html").as_uri())
            page.wait_for_function("document.getElementById('v').readyState >= 2", timeout=20000)
            state = page.evaluate("""async () => { const v = document.getElementById('v'); await v.play();
                await new Promise(r => setTimeout(r, 500));
                return {duration: v.duration, t: v.currentTime, w: v.videoWidth, h: v.videoHeight,
                        err: v.error && v.error.code}; }""")
        finally:
            browser.close()
    assert state["err"] is None and (state["w"], state["h"]) == (320, 240)
    assert state["duration"] == pytest.approx(n / 30, abs=0.05)
    assert state["t"] > 0, "the browser did not advance the clip"
