"""Tests of the Python package: numpy in and out, errors as exceptions, the GIL released, and
the same numbers as the `hstmm` command line (its binary is $HSTMM_BIN; `.ci/test.sh` sets it).
Tests that need ../shared/data skip without it, and fail when CI=true."""

import json
import os
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import hstmm

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "data"
WALKS = SHARED / "bandai-walk" / "data"


def shared_data():
    if SHARED.is_dir():
        return SHARED
    if os.environ.get("CI") == "true":
        pytest.fail(f"../shared/data is missing beside the checkout ({SHARED}), and CI=true")
    pytest.skip("../shared/data is not beside the checkout")


def cli(*args):
    binary = os.environ.get("HSTMM_BIN", str(ROOT / "target" / "debug" / "hstmm"))
    done = subprocess.run([binary, *map(str, args)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    return done.stdout


@pytest.fixture(scope="session")
def demo(tmp_path_factory):
    """The project's generated demo files (`hstmm demo`) and their true cuts."""
    folder = tmp_path_factory.mktemp("demo")
    cli("demo", "--out", folder)
    cuts = {}
    for line in (folder / "cuts.tsv").read_text().splitlines():
        if line.startswith("#"):
            continue
        path, _, ranges = line.split("\t")
        cuts[pathlib.Path(path).name] = [tuple(map(int, r.split(","))) for r in ranges.split(";")]
    return folder, cuts


def test_motion_from_numpy_keeps_values_gaps_and_names(tmp_path):
    rng = np.random.default_rng(7)
    positions = rng.normal(size=(50, 3, 3))
    positions[10:13, 1] = np.nan
    m = hstmm.Motion(positions, ["a", "b", "c"], 100.0, name="gen", up="z")
    assert (len(m), m.names, m.rate, m.name, m.up) == (50, ["a", "b", "c"], 100.0, "gen", "z")
    assert m.joints is None
    np.testing.assert_array_equal(m.positions, positions)  # NaN where missing, both sides
    assert m.present.sum() == 150 - 3
    assert m.write(tmp_path / "gen.csv") == "CSV"
    back = hstmm.read(tmp_path / "gen.csv", up="z")
    np.testing.assert_array_equal(back.positions, positions)  # CSV keeps every digit
    assert back.rate == pytest.approx(100.0)


def test_bad_input_raises_the_readers_message_and_the_interpreter_goes_on(tmp_path):
    bad = tmp_path / "broken.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 6 Xposition\n")
    with pytest.raises(hstmm.HstmmError, match=r"broken\.bvh.*line"):
        hstmm.read(bad)
    with pytest.raises(hstmm.HstmmError, match="No such file"):
        hstmm.read(tmp_path / "missing.trc")
    with pytest.raises(hstmm.HstmmError, match="needs 3"):
        hstmm.Motion(np.zeros((5, 2, 2)), ["a", "b"], 30.0)
    with pytest.raises(hstmm.HstmmError, match="2 points but 1 names"):
        hstmm.Motion(np.zeros((5, 2, 3)), ["a"], 30.0)
    with pytest.raises(hstmm.HstmmError, match="rate"):
        hstmm.Motion(np.zeros((5, 1, 3)), ["a"], float("nan"))
    m = hstmm.Motion(np.zeros((5, 1, 3)), ["a"], 30.0)
    with pytest.raises(hstmm.HstmmError, match="sum to 0"):
        hstmm.morph([m, m], [1.0, -1.0])
    with pytest.raises(TypeError):
        hstmm.morph([m, 3], [0.5, 0.5])
    # Still alive, and working.
    assert hstmm.Motion(np.zeros((2, 1, 3)), ["a"], 30.0).rate == 30.0


def test_morph_of_two_shared_walks_equals_the_command_line(tmp_path):
    shared_data()
    happy, sad = WALKS / "dataset-1_walk_happy_001.bvh", WALKS / "dataset-1_walk_sad_001.bvh"
    summary = json.loads(cli("morph", happy, sad, "--weights", "0.3,0.7", "--out", tmp_path / "cli.csv", "--json"))
    from_files = hstmm.morph([happy, sad], [0.3, 0.7])
    from_arrays = hstmm.morph([hstmm.read(happy), hstmm.read(sad)], [0.3, 0.7], out=tmp_path / "py.bvh")
    ours = hstmm.read(tmp_path / "cli.csv").positions
    for result in (from_files, from_arrays):
        positions = result["motion"].positions
        assert positions.shape == ours.shape
        assert np.nanmax(np.abs(positions - ours)) < 1e-9
        for key in ("frames", "boundaries", "quality", "low_feet", "cycles", "effective_lambda"):
            assert result[key] == summary[key], key
    assert from_arrays["format"] == "bvh" and from_files["format"] is None
    assert hstmm.read(tmp_path / "py.bvh").joints == hstmm.read(happy).joints


def test_segment_and_estimate_on_files_and_arrays_equal_the_command_line(demo):
    folder, cuts = demo
    template, take = folder / "walk_sad.trc", folder / "walk_happy.trc"
    points = ["RFIN-RSHO", "LFIN-LSHO", "RTOE-LASI", "LTOE-LASI"]
    cut_text = ";".join(f"{s},{e}" for s, e in cuts["walk_sad.trc"])
    line = cli("segment", template, "--cuts", cut_text, "--points", ",".join(points), take, "--jsonl")
    expected = json.loads(line)
    got = hstmm.segment(template, cuts["walk_sad.trc"], points, [hstmm.read(take)])
    assert [s["start"] for s in got[0]["segments"]] == [s["start"] for s in expected["segments"]]
    assert got[0]["boundaries"] == expected["boundaries"]
    # The true cuts are found within 5 % of each primitive.
    for (s, e), found in zip(cuts["walk_happy.trc"], got[0]["segments"]):
        assert abs(found["start"] - s) <= 0.05 * (e - s) + 1

    prototypes = [folder / "walk_sad.trc", folder / "walk_neutral.trc", folder / "walk_happy.trc"]
    morph = hstmm.morph(prototypes, [0.0, 0.5, 0.5])
    results = hstmm.estimate(prototypes, [morph["motion"]], labels=["sad", "neutral", "happy"])
    assert len(results) == 1
    weights = results[0]["weights"]
    assert sum(weights) == pytest.approx(1.0, abs=1e-6)
    assert weights[0] < 0.15 and weights[1] > 0.3 and weights[2] > 0.3, weights


def test_long_work_releases_the_gil(demo):
    folder, _ = demo
    prototypes = [hstmm.read(folder / f"kata_L{k}_{b}.trc") for k, b in [(1, "white"), (7, "black")]]
    done = threading.Event()
    worker = threading.Thread(target=lambda: (hstmm.morph(prototypes, [0.5, 0.5], cycles="off"), done.set()))
    worker.start()
    ticks = 0
    while not done.is_set() and worker.is_alive():
        ticks += 1
    worker.join()
    assert done.is_set()
    # Held for the morph (about a second), the GIL would leave this thread a handful of ticks.
    assert ticks > 10000, ticks
