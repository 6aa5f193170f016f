# A world's replay page from Python, and Jupyter's inline view of it: the same page `vehicles
# view` writes, with the frames recorded since record().
import html
import json
import re

import pytest
import vehicles

from conftest import config


def replay_document(page):
    """The replay document inlined in a page (as the page's loader reads it)."""
    found = re.search(r'<script type="application/json" id="vehicles-replay">\n?(.*?)</script>',
                      page, re.S)
    assert found, "no inlined replay document"
    return json.loads(found.group(1).replace("<\\/", "</"))


def test_record_then_page():
    scenario = vehicles.load_scenario(config("mobbing", "world.json"), duration_s=2)
    world = vehicles.World(scenario)
    assert not world.recording
    world.record(every=4)
    world.step(scenario.steps)
    document = replay_document(world.replay_html("a title"))
    assert document["title"] == "a title"
    panel = document["panels"][0]
    assert panel["count"] == world.robot_count
    assert panel["frames"] == scenario.steps // 4


def test_page_equals_vehicles_view(cli, tmp_path):
    scenario = vehicles.load_scenario(config("examples", "braitenberg_2a.json"), duration_s=3)
    world = vehicles.World(scenario)
    world.record()
    world.step(scenario.steps)
    mine = replay_document(world.replay_html())["panels"][0]
    out = tmp_path / "view.html"
    cli("view", config("examples", "braitenberg_2a.json"), "--duration", "3", "--out", str(out))
    theirs = replay_document(out.read_text())["panels"][0]
    # The same frames; only the panel's source (the command names its file) differs.
    for key in theirs:
        if key != "source":
            assert mine[key] == theirs[key], key


def test_repr_html():
    scenario = vehicles.load_scenario(config("examples", "braitenberg_2a.json"), duration_s=1)
    world = vehicles.World(scenario)
    assert "world.record()" in world._repr_html_()
    with pytest.raises(ValueError, match="record"):
        world.replay_html()
    world.record(every=2)
    world.step(10)
    shown = world._repr_html_()
    assert shown.startswith("<iframe") and 'srcdoc="' in shown
    inner = html.unescape(shown.split('srcdoc="', 1)[1].rsplit('"></iframe>', 1)[0])
    assert replay_document(inner)["panels"][0]["frames"] == 5
    with pytest.raises(ValueError, match="already"):
        world.record()
