"""``ethogram view`` pages in a real headless browser, as a person would see them.

The browser is the system's Chromium (Debian: ``apt-get install chromium chromium-driver``,
which ``.ci/run`` does) driven by Selenium; no browser is downloaded. Without one, every test
here is skipped and says why.

The runs are short versions of the shipped experiments: the demo's foraging (a learning
Pioneer among three R1s) and P1's goal seeking on the navigation scene. Run as a script, this
file measures a page (open time, size) and can save a screenshot::

    python tests/test_view_browser.py runs/demo/view.html --screenshot docs/images/view-demo.png
"""

from __future__ import annotations

import contextlib
import json
import shutil
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: where Debian puts the browser and its driver (found on PATH otherwise)
BROWSERS = ("chromium", "chromium-browser", "google-chrome")
DRIVERS = ("chromedriver",)


def _which(names) -> str | None:
    for name in names:
        found = shutil.which(name) or (Path("/usr/bin") / name if Path("/usr/bin", name).is_file()
                                       else None)
        if found:
            return str(found)
    return None


def browser_missing() -> str | None:
    """Why no browser test can run here (``None``: they can)."""
    try:
        import selenium  # noqa: F401
    except ImportError:
        return "selenium is not installed (it is in the dev group: make setup)"
    if _which(BROWSERS) is None or _which(DRIVERS) is None:
        return ("no Chromium and chromedriver found; install them with "
                "'apt-get install chromium chromium-driver'")
    return None


@contextlib.contextmanager
def chromium(width: int = 1280, height: int = 1600):
    """A headless Chromium under Selenium, with the page's console log kept."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = _which(BROWSERS)
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                f"--window-size={width},{height}", "--hide-scrollbars"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(_which(DRIVERS)), options=options)
    try:
        yield driver
    finally:
        driver.quit()


def open_page(driver, page: str, timeout: float = 30.0) -> float:
    """Open ``page`` (a path or URL) and wait for the page's script; returns the milliseconds
    from navigation to the script's end (the page drawn and ready)."""
    from selenium.webdriver.support.ui import WebDriverWait

    url = page if "://" in page else Path(page).resolve().as_uri()
    driver.get(url)
    WebDriverWait(driver, timeout).until(
        lambda d: d.execute_script("return document.body && document.body.dataset.ready"))
    # performance.now() counts from the navigation's start (the time origin)
    return float(driver.execute_script("return window.ethogramReady"))


def console_errors(driver) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]


# --- the runs -----------------------------------------------------------------------------------

FORAGING = """
[experiment]
name = "forage-view"
description = "a short demo: one learning Pioneer among three R1s"
trials = 3
seeds = [0, 1]
max_cycles = 300

[scene]
type = "foraging"
arena = "pen-multi"
end_on_delivery = "pioneer_0"

[robots.pioneer]
spec = "pioneer-history"
count = 1

[robots.r1]
spec = "r1-wanderer"
count = 3

[record]
snapshots = [1, 2]
checkpoint_every = 1
"""

NAVIGATION = """
[experiment]
name = "goal-view"
trials = 3
seeds = [0]
max_cycles = 300

[scene]
type = "navigation"
arena = "khepera-goal"

[robots.khepera]
spec = "avoider.toml"
count = 1

[record]
snapshots = "all"
checkpoint_every = 1
"""

#: the foraging Pioneer with P3's Q-learning at its decision point (asked whenever none of its
#: alternative behaviors runs, so a short run makes many choices); alone in the pen it delivers
#: a block within the two trials, so some values are not zero
Q_LEARNING = """
[experiment]
name = "q-view"
trials = 2
seeds = [0]
max_cycles = 1500

[scene]
type = "foraging"
arena = "pen-multi"

[robots.pioneer]
spec = "pioneer-q-learning"
count = 1

[record]
snapshots = [1]
checkpoint_every = 1
"""

#: P1's obstacle-avoidance agent A2 (Fig. 6) on its own: its constraint reads only the scene's
#: bump, so the runner drives it as it is (the whole hierarchy needs P1Signals applied)
AVOIDER = """
body.type = "khepera"
behaviors.forward.type = "khepera_move_forward"
behaviors.move_right.type = "khepera_move_right"
behaviors.turn_right.type = "khepera_turn_right"

[robot]
name = "avoider"
control_period = 0.1

[arbiter]
type = "hierarchy"
root = "a2"

[arbiter.tasks.a2]
choices = ["forward", "move_right", "turn_right"]
constraint = ["!bump"]
learner = { type = "perceptive_graph", inputs = ["d_left", "d_forward", "d_right"] }
"""


def _run(tmp_path_factory, name: str, text: str) -> Path:
    from ethogram import get_plugin_manager
    from ethogram.runner import run_experiment
    from ethogram.runner.view import write_view
    from ethogram.spec import ExperimentSpec

    folder = tmp_path_factory.mktemp(name)
    spec_file = folder / f"{name}.toml"
    spec_file.write_text(text)
    (folder / "avoider.toml").write_text(AVOIDER)
    pm = get_plugin_manager()
    run_experiment(ExperimentSpec.from_toml(spec_file, pm), pm, folder / "run")
    write_view(folder / "run", None, pm)
    return folder / "run"


@pytest.fixture(scope="module")
def driver():
    reason = browser_missing()
    if reason:
        pytest.skip(reason)
    with chromium() as d:
        yield d


@pytest.fixture(scope="module")
def foraging(tmp_path_factory):
    pytest.importorskip("ethogram_foraging")
    pytest.importorskip("ethogram_behavior_history")
    return _run(tmp_path_factory, "foraging", FORAGING)


@pytest.fixture(scope="module")
def navigation(tmp_path_factory):
    pytest.importorskip("ethogram_navigation")
    pytest.importorskip("ethogram_perceptive_graph")
    return _run(tmp_path_factory, "navigation", NAVIGATION)


@pytest.fixture(scope="module")
def q_learning(tmp_path_factory):
    pytest.importorskip("ethogram_foraging")
    pytest.importorskip("ethogram_reinforcement")
    return _run(tmp_path_factory, "q_learning", Q_LEARNING)


def snapshot_lines(run: Path, seed: int, trial: int) -> list[dict]:
    text = (run / "snapshots" / f"seed-{seed}" / f"trial-{trial}.jsonl").read_text()
    return [json.loads(line) for line in text.splitlines()][1:]


def scrub_to(driver, frame: int) -> None:
    """Move the playback slider as a keyboard user does: Home, then the arrow key."""
    from selenium.webdriver.common.keys import Keys

    scrub = driver.find_element("id", "scrub")
    scrub.send_keys(Keys.HOME)
    # arrow presses for the last few frames; the rest set as a drag would (one input event)
    driver.execute_script("const s = arguments[0]; s.value = String(arguments[1]);"
                          "s.dispatchEvent(new Event('input'));", scrub, max(0, frame - 3))
    for _ in range(min(3, frame)):
        scrub.send_keys(Keys.ARROW_RIGHT)


def shown_in_control(driver) -> dict[str, str]:
    rows = driver.find_elements("css selector", "#robots tbody tr")
    return {r.get_attribute("data-agent"):
            r.find_element("css selector", "td.in-control").get_attribute("data-behavior")
            for r in rows}


# --- the tests ----------------------------------------------------------------------------------


def test_the_page_opens_without_console_errors(driver, foraging):
    open_page(driver, str(foraging / "view.html"))
    assert console_errors(driver) == []
    assert driver.find_element("id", "run-name").text == "forage-view"
    options = [o.text for o in driver.find_elements("css selector", "#trial-select option")]
    assert options[0].startswith("seed 0, trial 1") and len(options) == 4
    # the arena is drawn: the canvas is not one flat colour
    distinct = driver.execute_script("""
        const c = document.getElementById('arena'), x = c.getContext('2d');
        const d = x.getImageData(0, 0, c.width, c.height).data, seen = new Set();
        for (let i = 0; i < d.length; i += 4 * 97) seen.add(d[i] << 16 | d[i+1] << 8 | d[i+2]);
        return seen.size;""")
    assert distinct > 5
    assert driver.find_elements("css selector", "#curves svg path")


def test_playback_advances_the_cursor(driver, foraging):
    open_page(driver, str(foraging / "view.html"))
    start = driver.find_element("id", "cycle").text
    assert start.startswith("cycle 0 of ")
    from selenium.webdriver.support.ui import Select

    # 2x real time: 20 cycles per second, 15 s for the trial's 300 cycles, so that a slow
    # machine pauses it before its end
    Select(driver.find_element("id", "speed")).select_by_value("2")
    driver.find_element("id", "play").click()
    assert driver.find_element("id", "play").text == "❚❚ pause"
    time.sleep(1.0)
    driver.find_element("id", "play").click()  # pause
    assert driver.find_element("id", "play").text == "▶ play"
    frame = driver.execute_script("return window.ethogramView.frame")
    assert 5 < frame < driver.execute_script("return window.ethogramView.trial.frames.length - 1")
    assert driver.find_element("id", "cycle").text != start
    assert int(driver.find_element("id", "scrub").get_attribute("value")) == frame
    time.sleep(0.3)
    assert driver.execute_script("return window.ethogramView.frame") == frame  # paused


def test_scrubbing_shows_the_behavior_in_control_of_that_cycle(driver, foraging):
    open_page(driver, str(foraging / "view.html"))
    lines = snapshot_lines(foraging, 0, 1)
    events = [json.loads(x) for x in (foraging / "events.jsonl").read_text().splitlines()]
    choices = [e for e in events if e.get("seed") == 0 and e.get("trial") == 1 and "learner" in e]
    checked = 0
    for frame in (1, 7, len(lines) // 3, len(lines) // 2, len(lines) - 1):
        scrub_to(driver, frame)
        assert driver.execute_script("return window.ethogramView.frame") == frame
        line = lines[frame]
        assert driver.find_element("id", "cycle").text.startswith(f"cycle {line['cycle']} of ")
        assert shown_in_control(driver) == line["labels"]
        # the last learner choice shown is the event log's last choice up to that cycle
        before = [c for c in choices if c["cycle"] < line["cycle"]]
        cell = driver.find_element("css selector",
                                   "#robots tr[data-agent='pioneer_0'] td.choice").text
        if before:
            last = before[-1]
            assert cell.startswith(f"cycle {last['cycle']}: {last['learner']}: {last['option']}")
            checked += 1
        else:
            assert cell == "–"
    assert checked  # the Pioneer chose something in the trial


def test_hovering_the_ethogram_shows_active_and_suppressed_behaviors(driver, foraging):
    from selenium.webdriver.common.action_chains import ActionChains

    open_page(driver, str(foraging / "view.html"))
    canvas = driver.find_element("id", "ribbons")
    width = canvas.size["width"]
    # the Pioneer's ribbon (first row), at a third of the trial
    ActionChains(driver).move_to_element_with_offset(canvas, -width // 2 + 92 + (width - 98) // 3,
                                                     -canvas.size["height"] // 2 + 18 + 12
                                                     ).perform()
    tip = driver.find_element("id", "tooltip")
    assert tip.is_displayed()
    text = tip.text
    assert text.startswith("pioneer_0, cycle ") and "in control: " in text
    assert "active: " in text and "suppressed: " in text
    cycle = int(text.split("cycle ")[1].split()[0])
    line = next(x for x in snapshot_lines(foraging, 0, 1) if x["cycle"] == cycle + 1)
    assert f"in control: {line['labels']['pioneer_0']}" in text


def test_the_learner_panel_renders_for_a_behavior_history_run(driver, foraging):
    open_page(driver, str(foraging / "view.html"))
    trees = driver.find_elements("css selector", ".panel[data-kind='tree']")
    assert trees, "no history-tree panel"
    first = trees[0]
    assert "task tree: seed 0, pioneer_0" in first.find_element("tag name", "h3").text
    summary = first.find_element("css selector", ".tree summary").text
    assert summary.startswith("(S ") or summary.startswith("(H ")
    assert "E(eval)" in first.text or "(E " in first.text
    slider = first.find_element("css selector", "input.version")
    label = first.find_element("css selector", ".readout")
    last = label.text
    assert last.startswith("after trial 2: ")
    driver.execute_script("arguments[0].value = '0'; arguments[0].dispatchEvent(new Event('input'))",
                          slider)
    assert label.text.startswith("after trial 0: ") and label.text != last
    series = driver.find_elements("css selector", ".panel[data-kind='series'] svg path")
    assert series


def test_the_q_table_panel_renders_for_a_reinforcement_learner_run(driver, q_learning):
    open_page(driver, str(q_learning / "view.html"))
    assert console_errors(driver) == []
    maps = driver.find_elements("css selector", ".panel[data-kind='heatmap']")
    assert maps, "no Q-table panel"
    panel = maps[0]
    assert panel.find_element("tag name", "h3").text.startswith("Q of seed 0 pioneer_0 q")
    columns = [th.text for th in panel.find_elements("css selector", "thead th")][1:]
    assert columns == ["observe", "follow_side", "rest", "turn_randomly"]
    rows = panel.find_elements("css selector", "tbody tr")
    assert rows and all(r.find_element("tag name", "th").text for r in rows)
    # each cell is coloured by its value and says it; the greedy actions are outlined
    cell = rows[0].find_elements("tag name", "td")[0]
    assert cell.get_attribute("title").startswith(rows[0].find_element("tag name", "th").text)
    state = json.loads((q_learning / "checkpoints" / "seed-0-trial-1.json").read_text())
    q = state["learners"]["pioneer_0"]["q"]["q"]
    assert len(rows) == len(q)
    greedy = {(i, j) for i, (_s, values) in enumerate(q) for j, v in enumerate(values)
              if v == max(values) > min(values)}
    marked = {(i, j) for i, r in enumerate(rows)
              for j, td in enumerate(r.find_elements("tag name", "td"))
              if "mark" in (td.get_attribute("class") or "")}
    assert greedy and marked == greedy
    label = panel.find_element("css selector", ".readout")
    assert label.text == f"seed 0, trial 1: {len(q)} states"
    slider = panel.find_element("css selector", "input.version")
    driver.execute_script("arguments[0].value = '0'; arguments[0].dispatchEvent(new Event('input'))",
                          slider)
    assert label.text.startswith("seed 0, trial 0: ")
    assert console_errors(driver) == []


def test_a_navigation_run_with_perceptive_graphs(driver, navigation):
    open_page(driver, str(navigation / "view.html"))
    assert console_errors(driver) == []
    lines = snapshot_lines(navigation, 0, 0)  # "all": the first trial shown is trial 0
    scrub_to(driver, len(lines) // 2)
    shown = shown_in_control(driver)
    assert shown == lines[len(lines) // 2]["labels"]
    robots = driver.find_element("id", "robots").text
    assert "khepera_0" in robots
    # the hierarchy's task a2 chose (Arbiter.choices): its last choice is in the table, and
    # the ribbon has a mark for each choice
    cell = driver.find_element("css selector", "#robots tr[data-agent='khepera_0'] td.choice")
    assert cell.text.startswith("cycle ") and ": a2: " in cell.text
    choices = driver.execute_script("return window.ethogramView.trial.choices")
    assert choices and {c[2] for c in choices} == {"a2"}
    titles = [h.text for h in driver.find_elements("css selector", ".panel h3")]
    assert any(t.startswith("Perceptive graph nodes per agent") for t in titles)
    assert any(t.startswith("Constraint failures blamed on each agent") for t in titles)
    driver.find_element("id", "show-rays").click()
    assert console_errors(driver) == []


def test_a_served_page_follows_the_run(driver, foraging):
    from ethogram import get_plugin_manager
    from ethogram.runner.serve import ViewServer
    from selenium.webdriver.support.ui import WebDriverWait

    server = ViewServer(foraging, get_plugin_manager(), port=0)
    server.start()
    try:
        open_page(driver, server.url)
        assert driver.find_element("id", "live").is_displayed()
        info = driver.find_element("id", "run-info").text
        assert "6 trials" in info
        metrics = foraging / "metrics.jsonl"
        saved = metrics.read_text()
        lines = saved.splitlines()
        metrics.write_text("\n".join(lines[:-1]) + "\n")  # as if the last trial were running
        WebDriverWait(driver, 60).until(  # polled every 2 s; generous for a loaded machine
            lambda d: "5 of 6 trials done" in d.find_element("id", "run-info").text)
        metrics.write_text(saved)
        WebDriverWait(driver, 60).until(
            lambda d: "5 of 6" not in d.find_element("id", "run-info").text)
        assert console_errors(driver) == []
    finally:
        server.close()


# --- measuring a page (not a test) ---------------------------------------------------------------


def measure(page: str, screenshot: str | None = None, repeat: int = 3) -> None:
    """Print a page's size and open time (the best of ``repeat``); save a screenshot."""
    reason = browser_missing()
    if reason:
        raise SystemExit(f"error: {reason}")
    size = Path(page).stat().st_size
    with chromium(1280, 1250) as d:  # the screenshot: playback and the ethogram
        times = [open_page(d, page) for _ in range(repeat)]
        errors = console_errors(d)
        if screenshot:
            d.execute_script("window.ethogramView && document.getElementById('scrub') && ("
                             "document.getElementById('scrub').value = String(Math.floor("
                             "window.ethogramView.trial.frames.length * 0.45)),"
                             "document.getElementById('scrub').dispatchEvent(new Event('input')))")
            d.save_screenshot(screenshot)
    print(f"{page}: {size / 1e6:.2f} MB, opened in {min(times):.0f} ms "
          f"(best of {repeat}: {', '.join(f'{t:.0f}' for t in times)}), "
          f"{len(errors)} console errors")


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description="measure an ethogram view page")
    parser.add_argument("page")
    parser.add_argument("--screenshot", metavar="PNG")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    measure(args.page, args.screenshot, args.repeat)
    sys.exit(0)
