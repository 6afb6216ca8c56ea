"""``ethogram view``: the per-cycle trace of recorded trials, the page's data, its panels hook,
the command and the live server (the page in a real browser: ``tests/test_view_browser.py``)."""

from __future__ import annotations

import json
import re
import urllib.error
import urllib.request

import pytest

from ethogram import hookimpl
from ethogram.cli import main
from ethogram.errors import UserError
from ethogram.runner import commands, run_experiment
from ethogram.runner.serve import ViewServer
from ethogram.runner.sweep import PluginFile
from ethogram.runner.view import check_panel, page_html, run_data, stamp, write_view
from ethogram.spec import ExperimentSpec

from .conftest import TOY_FILE, load_toy

toy = load_toy()


def recorded(every: int = 1) -> str:
    return f"""
[record]
snapshots = [0, 2]
snapshot_every = {every}
checkpoint_every = 1
"""


@pytest.fixture
def pm(ethogram_pm):
    ethogram_pm.add_plugin(toy.PLUGIN, "toy", distribution="toy-tests", version="1.0")
    return ethogram_pm


def make_run(tmp_path, pm, every=1, name="run"):
    spec = ExperimentSpec.from_toml(toy.write_specs(tmp_path, trials=3, extra=recorded(every)), pm)
    run_experiment(spec, pm, tmp_path / name)
    return tmp_path / name


@pytest.fixture
def run(tmp_path, pm):
    return make_run(tmp_path, pm)


def lines_of(run_dir, trial, seed=0):
    text = (run_dir / "snapshots" / f"seed-{seed}" / f"trial-{trial}.jsonl").read_text()
    return [json.loads(line) for line in text.splitlines()]


def test_every_recorded_cycle_carries_the_trace_of_every_robot(run):
    header, *lines = lines_of(run, 0)
    decisions, actives = header["decisions"], header["actives"]
    assert {d["winner"] for d in decisions} <= {"forward", "back", "dash", "wait"}
    assert all(set(a) <= {"forward", "back", "dash", "wait"} for a in actives)
    assert lines[0]["trace"] == {} and lines[0]["cycle"] == 0
    for line in lines[1:]:
        assert set(line["trace"]) == set(line["labels"])
        for agent, entries in line["trace"].items():
            assert len(entries) == 1  # snapshot_every = 1: one cycle per line
            d, a = entries[0][:2]
            # the label of a snapshot is the behavior in control of the cycle that led to it
            assert decisions[d]["winner"] == line["labels"][agent]
            assert decisions[d]["winner"] in actives[a]
    # a subsumption arbiter says who was suppressed, and by whom
    suppressed = [s for d in decisions for s in d["suppressed"]]
    assert suppressed and all(len(s) == 3 and s[2] in ("suppressed", "inhibited", "priority")
                              for s in suppressed)


def test_the_traced_choices_are_the_logged_choices(run):
    _header, *lines = lines_of(run, 0)
    traced = []
    for line in lines:
        for agent, entries in line["trace"].items():
            for entry in entries:
                for learner, option, criterion, values in entry[2] if len(entry) > 2 else ():
                    assert isinstance(values, dict)
                    traced.append((line["cycle"] - 1, agent, learner, option, criterion))
    logged = [(e["cycle"], e["agent"], e["learner"], e["option"], e["criterion"])
              for e in map(json.loads, (run / "events.jsonl").read_text().splitlines())
              if e.get("trial") == 0 and e.get("seed") == 0 and "learner" in e]
    assert traced and sorted(traced) == sorted(logged)


def test_snapshot_every_keeps_the_trace_of_the_cycles_between_snapshots(tmp_path, pm):
    every = make_run(tmp_path / "a", pm, every=7) if (tmp_path / "a").mkdir() is None else None
    full = make_run(tmp_path / "b", pm, every=1) if (tmp_path / "b").mkdir() is None else None
    h7, *l7 = lines_of(every, 2)
    h1, *l1 = lines_of(full, 2)
    cycles = l1[-1]["cycle"]
    assert cycles % 7 != 0 and l7[-1]["cycle"] == cycles  # the last cycles get a line too
    assert [line["cycle"] for line in l7[:-1]] == list(range(0, cycles, 7))

    def winners(header, lines):
        out = {}
        for line in lines:
            for agent, entries in line["trace"].items():
                out.setdefault(agent, []).extend(header["decisions"][e[0]]["winner"]
                                                 for e in entries)
        return out

    assert winners(h7, l7) == winners(h1, l1)
    assert len(winners(h1, l1)["walker_0"]) == cycles


def test_page_data_has_every_cycle_of_every_recorded_trial(run, pm):
    data = run_data(run, pm)
    assert data["format"] == "ethogram-view/1" and data["run"]["name"] == "toy"
    assert [(t["seed"], t["trial"]) for t in data["trials"]] == [(0, 0), (0, 2), (1, 0), (1, 2)]
    trial = data["trials"][0]
    _header, *lines = lines_of(run, 0)
    assert trial["frames"] == [line["cycle"] for line in lines]
    assert trial["traced"] and trial["layout"] is None  # the toy scene has no drawing()
    for k, line in enumerate(lines[1:], start=1):
        for agent, label in line["labels"].items():
            d = trial["control"][agent][line["cycle"] - 1]
            assert trial["decisions"][d]["winner"] == label, (k, agent)
    logged = [e for e in map(json.loads, (run / "events.jsonl").read_text().splitlines())
              if e.get("trial") == 0 and e.get("seed") == 0]
    assert logged and sorted(tuple(e) for e in trial["events"]) == sorted(
        (e["cycle"], e["agent"], e["event"]) for e in logged if "event" in e)
    names = data["metrics"]["names"]
    assert "reward" in names and "sim_time" not in names
    assert len(data["metrics"]["rows"]) == 6 and data["panels"] == []


def test_a_run_recorded_before_traces_is_shown_from_its_labels(run, pm):
    path = run / "snapshots" / "seed-0" / "trial-0.jsonl"
    lines = [json.loads(x) for x in path.read_text().splitlines()]
    for key in ("decisions", "actives"):
        del lines[0][key]
    for line in lines[1:]:
        del line["trace"]
    path.write_text("".join(json.dumps(x) + "\n" for x in lines))
    trial = run_data(run, pm)["trials"][0]
    assert not trial["traced"]
    for line in lines[1:]:
        for agent, label in line["labels"].items():
            assert trial["decisions"][trial["control"][agent][line["cycle"] - 1]]["winner"] == label
    logged = [e for e in map(json.loads, (run / "events.jsonl").read_text().splitlines())
              if e.get("trial") == 0 and e.get("seed") == 0 and "learner" in e]
    assert len(trial["choices"]) == len(logged) > 0  # choices from the event log instead


class Panels:
    @hookimpl
    def ethogram_view_panels(self, run_dir, metadata):
        checkpoint = json.loads((run_dir / "checkpoints" / "seed-0-trial-2.json").read_text())
        counts = checkpoint["learners"]["walker_0"]["pick"]
        return [{"kind": "table", "title": f"{metadata['name']} choices", "columns": ["learner"],
                 "rows": [[str(sorted(counts))]]},
                {"kind": "tree", "title": "a tree", "versions": [
                    {"label": "v1", "roots": [{"label": "root", "children": [{"label": "leaf"}]}]}]}]


class Silent:
    @hookimpl
    def ethogram_view_panels(self, metadata):  # a subset of the arguments is enough
        return None


def test_plugins_contribute_panels_in_registration_order(run, pm):
    pm.add_plugin(Panels(), "panels")
    pm.add_plugin(Silent(), "silent")
    panels = run_data(run, pm)["panels"]
    assert [(p["title"], p["plugin"]) for p in panels] == [("toy choices", "panels"),
                                                           ("a tree", "panels")]


@pytest.mark.parametrize(("panel", "message"), [
    ("text", "str 'text', not a panel dict"),
    ({"kind": "pie", "title": "x"}, "a panel of kind 'pie'; kinds: tree, heatmap, series, table, text"),
    ({"kind": "series", "title": "x"}, "a 'series' panel without lines"),
    ({"kind": "text", "title": "x", "text": float("nan")}, "not plain data"),
])
def test_a_malformed_panel_is_an_error_naming_the_plugin(panel, message):
    with pytest.raises(UserError, match=re.escape(f"plugin 'mine': ethogram_view_panels "
                                                  f"returned") + ".*" + re.escape(message)):
        check_panel(panel, "mine")


def test_the_page_is_one_file_with_its_data_and_no_network(run, pm, tmp_path):
    pm.add_plugin(Panels(), "panels")
    data = run_data(run, pm)
    data["run"]["description"] = "</script><script>alert(1)</script>"
    html = page_html(data)
    assert html.count("</script>") == 2  # the data block and the script: nothing escapes
    payload = re.search(r'<script id="view-data" type="application/json">(.*?)</script>', html,
                        re.S).group(1)
    assert json.loads(payload) == json.loads(json.dumps(data))
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", html)  # nothing fetched
    assert "function lineChart" in html and "class Ribbons" in html
    out = write_view(run, tmp_path / "page.html", pm)
    assert out.read_text() == page_html(run_data(run, pm))


def test_view_command_writes_the_page_and_says_where(run, monkeypatch, capsys):
    monkeypatch.setattr(commands, "PM_FACTORY", PluginFile((str(TOY_FILE),), load_entrypoints=False))
    assert main(["view", str(run)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{run / 'view.html'} (") and "MB): open it in a browser" in out
    assert (run / "view.html").read_text().startswith("<!DOCTYPE html>")


@pytest.mark.parametrize(("argv", "message"), [
    (["--out", "page.png"], "--out .*page.png: the page is HTML; give a file ending in .html"),
    (["--port", "9"], "--port: only with --serve"),
    (["--serve", "--out", "x.html"], "--out: not with --serve"),
    (["--serve", "--port", "70000"], "--port 70000: a port is 0 to 65535"),
])
def test_view_bad_input_is_one_line_exit_2(run, monkeypatch, capsys, argv, message):
    monkeypatch.setattr(commands, "PM_FACTORY", PluginFile((str(TOY_FILE),), load_entrypoints=False))
    assert main(["view", str(run), *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and re.search(message, err), err


def test_view_of_a_directory_that_is_not_a_run(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(commands, "PM_FACTORY", PluginFile((str(TOY_FILE),), load_entrypoints=False))
    assert main(["view", str(tmp_path / "nope")]) == 2
    assert "no such directory" in capsys.readouterr().err
    assert main(["view", str(tmp_path)]) == 2
    assert "not a run directory" in capsys.readouterr().err


def get(url):
    with urllib.request.urlopen(url, timeout=10) as response:
        return response.status, response.read().decode()


def test_the_server_follows_the_run_on_localhost_only(run, pm):
    server = ViewServer(run, pm, port=0)
    server.start()
    try:
        assert server.url.startswith("http://127.0.0.1:")
        assert server.httpd.server_address[0] == "127.0.0.1"
        status, page = get(server.url)
        assert status == 200 and '"live":true' in page
        before = json.loads(get(server.url + "data.json")[1])
        assert before["run"]["done"] == 6 and get(server.url + "stamp")[1] == stamp(run)
        metrics = run / "metrics.jsonl"
        lines = metrics.read_text().splitlines()
        extra = {**json.loads(lines[-1]), "trial": 3}  # one more trial appears
        metrics.write_text("\n".join([*lines, json.dumps(extra)]) + "\n")
        assert get(server.url + "stamp")[1] != before["stamp"]
        assert json.loads(get(server.url + "data.json")[1])["run"]["done"] == 7
        with metrics.open("a") as f:  # a line half written: try again later, keep serving
            f.write('{"seed": 0, "tri')
        with pytest.raises(urllib.error.HTTPError) as err:
            get(server.url + "data.json")
        assert err.value.code == 503
        with pytest.raises(urllib.error.HTTPError) as err:
            get(server.url + "nothing")
        assert err.value.code == 404
    finally:
        server.close()
