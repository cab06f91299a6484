"""The live app in a real browser: apps/live.py on a short walk, its Meshcat page in headless
Chromium (Debian's chromium and chromium-driver, driven by Selenium), a click on "Push
forward", and the saved record must show one push of the set impulse and the walk going on
(or a recorded fall). Skips with a message where Chromium or Selenium is missing (.ci/run
installs them)."""

import os
import re
import shutil
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from drake_biped.analysis.records import load_log
from drake_biped.live.controls import PAUSE, PUSH_FORWARD, default_push
from drake_biped.model_params import AMBER3

ROOT = Path(__file__).resolve().parent.parent
CHROMIUM_FLAGS = (
    "--headless --no-sandbox --disable-gpu --disable-quic --no-first-run "
    "--disable-background-networking --disable-component-update --disable-sync "
    "--window-size=1280,800"
).split()
DURATION = 2.5  # [s] simulated


def _browser_tools():
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if chromium is None or driver is None:
        pytest.skip("no chromium/chromedriver (apt-get install chromium chromium-driver)")
    try:
        from selenium import webdriver  # noqa: F401
    except ImportError:
        pytest.skip("selenium is not installed (the test extra: pip install -e '.[test]')")
    return chromium, driver


def _short_walk(tmp_path: Path) -> Path:
    text = (ROOT / "diagrams/zmp_walking.yaml").read_text()
    text = text.replace("num_steps: 10", "num_steps: 1").replace(
        "name: zmp_walking", "name: live_browser"
    )
    path = tmp_path / "short.yaml"
    path.write_text(text)
    return path


class _App:
    """apps/live.py in a subprocess; its output lines collected by a thread."""

    def __init__(self, *args: str):
        self.process = subprocess.Popen(
            [sys.executable, str(ROOT / "apps/live.py"), *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            cwd=ROOT,
        )
        self.lines: list[str] = []
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.process.stdout:
            self.lines.append(line)

    def url(self, timeout: float = 300) -> str:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            for line in self.lines:
                found = re.search(r"live: Meshcat at (\S+)", line)
                if found:
                    return found.group(1)
            if self.process.poll() is not None:
                break
            time.sleep(0.2)
        raise AssertionError("the app printed no Meshcat URL:\n" + "".join(self.lines))

    def output(self) -> str:
        return "".join(self.lines)


def _click(driver, label: str, timeout: float = 120) -> None:
    """Clicks a Meshcat control-panel button (a dat.GUI function row, `li.cr.function`) by its
    label. Found and clicked in one script: the app replaces its status row now and then,
    which redraws the panel, so an element found in one call may be gone by the next."""
    script = """
        for (const li of document.querySelectorAll("li.cr.function")) {
            const name = li.querySelector(".property-name");
            if (name && name.textContent.trim() === arguments[0]) { li.click(); return true; }
        }
        return false;"""
    end = time.monotonic() + timeout
    while not driver.execute_script(script, label):
        assert time.monotonic() < end, f"no button {label!r} in the page"
        time.sleep(0.2)


def _open_controls(driver, timeout: float = 60) -> None:
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    xpath = "//div[contains(@class, 'close-button')]"
    button = WebDriverWait(driver, timeout).until(lambda d: d.find_element(By.XPATH, xpath))
    if button.text.strip() == "Open Controls":
        button.click()


@pytest.mark.slow
def test_push_forward_in_a_real_browser(tmp_path):
    chromium, chromedriver = _browser_tools()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    output = tmp_path / "record"
    app = _App(
        "--scenario", str(_short_walk(tmp_path)), "--duration", str(DURATION),
        "--output", str(output), "--start-paused",
    )  # fmt: skip
    driver = None
    try:
        url = app.url()
        options = webdriver.ChromeOptions()
        options.binary_location = chromium
        for flag in [*CHROMIUM_FLAGS, f"--user-data-dir={tmp_path / 'chromium'}"]:
            options.add_argument(flag)
        driver = webdriver.Chrome(service=Service(chromedriver), options=options)
        driver.get(url)
        _open_controls(driver)
        _click(driver, PAUSE)  # the walk starts
        _click(driver, PUSH_FORWARD)
        screenshot = os.environ.get("LIVE_SCREENSHOT")  # the README's picture
        if screenshot:
            time.sleep(float(os.environ.get("LIVE_SCREENSHOT_DELAY", "1")))
            driver.save_screenshot(screenshot)
        app.process.wait(timeout=900)
    finally:
        if driver is not None:
            driver.quit()
        if app.process.poll() is None:
            app.process.kill()
    assert app.process.returncode == 0, app.output()

    force, duration = default_push(AMBER3.total_mass)  # the sliders' defaults on set A
    force = round(force, 1)  # 247.3 N: the force slider's step is 0.1 N
    log = load_log(output / "log.npz")
    given = log.extra["live_pushes"]
    assert given.shape == (1, 3), app.output()  # one click, one push
    assert given[0, 1:] == pytest.approx([force, duration])
    fx = log.extra["push_force"][:, 0]
    values = np.unique(fx)
    assert len(values) == 2 and values[0] == 0.0 and values[1] == pytest.approx(force)
    pushed = np.flatnonzero(fx)
    assert np.all(np.diff(pushed) == 1)  # one push, never a second
    period = float(np.median(np.diff(log.t)))
    assert np.sum(fx) * period == pytest.approx(force * duration, rel=1e-6)  # the set impulse

    import json

    summary = json.loads((output / "summary.json").read_text())
    assert summary["live"]["pushes"][0]["force_n"] == pytest.approx(force)
    if summary["fell"]:  # recorded as such
        assert summary["fall"]["time"] > log.t[pushed[-1]]
    else:  # the walk went on after the push, to the end
        assert summary["sim_time_s"] == pytest.approx(DURATION)
        assert log.t[-1] > log.t[pushed[-1]] + 1.0
    assert (output / "meshcat.html").is_file()
