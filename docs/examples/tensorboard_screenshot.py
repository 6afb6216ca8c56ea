"""The TensorBoard screenshot of docs/experiments.md: the real TensorBoard page, headless.

Starts ``tensorboard --logdir LOGDIR`` on a free port of 127.0.0.1, opens its time-series page
in the system's Chromium (``apt-get install chromium chromium-driver``, driven by Selenium, as
the view's browser tests do), waits until the scalar cards are drawn and saves a screenshot::

    ethogram run docs/examples/demo.toml --out runs/demo-tb --jobs 3 --log tensorboard
    python docs/examples/tensorboard_screenshot.py runs/demo-tb/tensorboard docs/images/tensorboard.png

TensorBoard itself is not a dependency of anything here (``pip install
'ethogram-tensorboard[view]'``); ``--tensorboard`` names its executable when it is not on PATH.
"""

from __future__ import annotations

import argparse
import shutil
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

#: where Debian puts the browser and its driver (found on PATH otherwise)
BROWSERS = ("chromium", "chromium-browser", "google-chrome")
DRIVER = "chromedriver"


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_for(url: str, seconds: float) -> None:
    deadline = time.monotonic() + seconds
    while True:
        try:
            with urllib.request.urlopen(url, timeout=2):
                return
        except OSError:
            if time.monotonic() > deadline:
                raise SystemExit(f"error: TensorBoard did not answer at {url} within "
                                 f"{seconds:.0f} s") from None
            time.sleep(0.3)


def screenshot(logdir: Path, out: Path, *, tensorboard: str = "tensorboard", width: int = 1400,
               height: int = 1000, timeout: float = 60.0) -> None:
    """Save TensorBoard's time-series page for ``logdir`` to ``out`` (PNG)."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    from selenium.webdriver.support.ui import WebDriverWait

    if not Path(logdir).is_dir():
        raise SystemExit(f"error: {logdir}: no such directory; run with --log tensorboard first")
    exe = shutil.which(tensorboard) or tensorboard
    browser = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)
    driver_exe = shutil.which(DRIVER)
    if browser is None or driver_exe is None:
        raise SystemExit("error: no Chromium and chromedriver found; install them with "
                         "'apt-get install chromium chromium-driver'")
    port = _free_port()
    server = subprocess.Popen([exe, "--logdir", str(logdir), "--host", "127.0.0.1",
                               "--port", str(port)], stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)
    try:
        url = f"http://127.0.0.1:{port}/"
        _wait_for(url, timeout)
        options = webdriver.ChromeOptions()
        options.binary_location = browser
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu",
                    "--disable-dev-shm-usage", f"--window-size={width},{height}",
                    "--hide-scrollbars"):
            options.add_argument(arg)
        driver = webdriver.Chrome(service=Service(driver_exe), options=options)
        try:
            driver.get(url + "#timeseries")
            # the scalar cards are drawn as line charts once the runs' data has loaded
            WebDriverWait(driver, timeout).until(lambda d: d.execute_script(
                "return document.querySelectorAll('scalar-card line-chart canvas, "
                "scalar-card line-chart svg').length > 0"))
            time.sleep(2.0)  # the charts' first draw settles
            out.parent.mkdir(parents=True, exist_ok=True)
            driver.save_screenshot(str(out))
        finally:
            driver.quit()
    finally:
        server.terminate()
        try:
            server.wait(timeout=10)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("logdir", type=Path, help="RUN_DIR/tensorboard of a run with "
                        "--log tensorboard")
    parser.add_argument("out", type=Path, help="the PNG to write")
    parser.add_argument("--tensorboard", default="tensorboard", metavar="EXE",
                        help="the tensorboard executable (default: on PATH)")
    args = parser.parse_args(argv)
    screenshot(args.logdir, args.out, tensorboard=args.tensorboard)
    print(args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
