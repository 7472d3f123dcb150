"""benchmarks/grains_size_cost.py: its work count is pymunk's, and it runs end to end."""

import os

import pytest

from .conftest import DATA, load_benchmark

SMALL_RUN = os.path.join(DATA, "iter30_layers_a4_w30", "a4_w30_s0.npz")


@pytest.fixture(scope="module")
def bench():
    return load_benchmark("grains_size_cost")


def test_contact_count_matches_the_arbiters_seen_from_the_bodies(bench):
    scene, settings = bench.build(SMALL_RUN, "stored")
    assert settings["iterations"] == 30 and len(scene.radius) == 1821
    seen = {}

    def note(arbiter):
        seen[id(arbiter.shapes[0]), id(arbiter.shapes[1])] = len(arbiter.contact_point_set.points)

    for body in scene.bodies:
        body.each_arbiter(note)
    # pymunk hands out a fresh wrapper per call, so pairs are keyed by shapes;
    # each grain-grain arbiter is seen from both of its bodies.
    pairs = {}
    for (a, b), n in seen.items():
        pairs[frozenset((a, b))] = n
    assert bench.contact_count(scene.space) == sum(pairs.values()) > len(scene.radius)


def test_shuffled_order_keeps_the_grains(bench):
    stored, _ = bench.build(SMALL_RUN, "stored")
    shuffled, _ = bench.build(SMALL_RUN, "shuffled")
    assert sorted(stored.radius) == sorted(shuffled.radius)
    assert list(stored.radius) != list(shuffled.radius)


def test_main_writes_a_table_and_refuses_bad_input(bench, tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(bench, "RESULTS", str(tmp_path))
    assert bench.main(["--runs", SMALL_RUN, "--steps", "1", "--repeats", "1",
                       "--orders", "stored", "--copies", "1,2"]) == 0
    text = (tmp_path / "grains_size_cost.txt").read_text()
    assert text.count("1821") == 2 and "ns / contact-iteration" in text
    for bad in (["--orders", "sideways"], ["--copies", "x"], ["--copies", "3"]):
        assert bench.main(["--runs", SMALL_RUN, *bad]) == 2
        assert "--orders" in capsys.readouterr().err
