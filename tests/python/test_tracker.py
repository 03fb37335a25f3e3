# pdmkit.Tracker: frame by frame it gives `pdm identify`'s per-pedestrian table (the same input
# written as CSV and run through the pdm binary), recovers free walkers' preferred speeds, thins
# 30 fps input to the annotation step, and answers hostile calls with errors.
import csv
import subprocess

import numpy as np
import pdmkit
import pytest

from conftest import required_path


def crossing_walkers(fps, duration_s=12.0):
    """Six walkers on crossing straight lines at known speeds: (times, ids, positions per frame)."""
    speeds = np.array([1.1, 1.3, 1.5, 1.2, 1.4, 1.6])
    starts = np.array([[-8, -3], [-8, 0], [-8, 3], [-3, -8], [0, -8], [3, -8]], dtype=float)
    directions = np.array([[1, 0]] * 3 + [[0, 1]] * 3, dtype=float)
    frames = []
    for f in range(int(round(duration_s * fps)) + 1):
        t = f / fps
        frames.append((t, np.array([12, 3, 40, 7, 21, 5]), starts + directions * (speeds * t)[:, None]))
    return speeds, frames


def write_csv(path, frames):
    with open(path, "w", newline="") as out:
        w = csv.writer(out)
        w.writerow(["frame", "time", "agent", "x", "y"])
        for f, (t, ids, xy) in enumerate(frames):
            for i, p in zip(ids, xy):
                w.writerow([f, repr(t), int(i), repr(float(p[0])), repr(float(p[1]))])


def run_tracker(frames):
    tracker = pdmkit.Tracker(pdmkit.paper_model())
    for t, ids, xy in frames:
        tracker.observe(t, ids, xy)
    return tracker


def test_frame_by_frame_equals_pdm_identify(tmp_path):
    pdm = required_path("PDM_BINARY")
    _, frames = crossing_walkers(fps=2.5)
    write_csv(tmp_path / "walkers.csv", frames)
    subprocess.run([str(pdm), "identify", str(tmp_path / "walkers.csv"), "-o", str(tmp_path / "out"),
                    "--quiet"], check=True, capture_output=True)
    with open(tmp_path / "out" / "pedestrians.csv") as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    table = run_tracker(frames).table()
    assert [int(r["id"]) for r in rows] == list(table["id"])
    for i, row in enumerate(rows):
        assert int(row["frames_seen"]) == table["frames_seen"][i]
        for k, name in enumerate(pdmkit.PARAMETER_NAMES):
            assert float(row[name]) == pytest.approx(table["parameters"][i, k], abs=6e-7)
            assert float(row[name + "_sd"]) == pytest.approx(table["parameters_sd"][i, k], abs=6e-7)
        assert float(row["dominance"]) == pytest.approx(table["dominance"][i], abs=6e-7)
        assert float(row["dominance_p95"]) == pytest.approx(table["dominance_p95"][i], abs=6e-7)


def test_free_walkers_speeds_and_thinning_of_30_fps():
    speeds, frames = crossing_walkers(fps=30.0)
    tracker = run_tracker(frames)
    assert tracker.frames_observed == len(frames)
    assert tracker.frames_used == 31  # 12 s at one frame per 0.4 s, the first included
    by_id = {e.id: e for e in tracker.estimates()}
    for i, speed in zip([12, 3, 40, 7, 21, 5], speeds):
        assert by_id[i].parameters[4] == pytest.approx(speed, abs=0.1)
        assert 0.0 <= by_id[i].dominance <= 1.0
    assert [e.id for e in tracker.estimates()] == sorted(by_id)


def test_hostile_calls_are_errors_and_keep_the_state():
    tracker = pdmkit.Tracker(pdmkit.paper_model())
    tracker.observe(0.0, np.array([1, 2]), np.array([[0.0, 0.0], [5.0, 0.0]]))
    tracker.observe(0.4, np.array([1, 2]), np.array([[0.5, 0.0], [4.5, 0.0]]))
    before = tracker.estimate(1).parameters
    with pytest.raises(pdmkit.InputError):
        tracker.observe(0.2, np.array([1]), np.array([[1.0, 0.0]]))  # time going back
    with pytest.raises(pdmkit.InputError):
        tracker.observe(0.8, np.array([1]), np.array([[np.nan, 0.0]]))
    with pytest.raises(pdmkit.InputError):
        tracker.observe(0.8, np.array([1, 1]), np.array([[1.0, 0.0], [1.0, 0.1]]))
    with pytest.raises(pdmkit.InputError):
        tracker.estimate(99)
    with pytest.raises(ValueError, match="one row per id"):
        tracker.observe(0.8, np.array([1, 2]), np.array([[1.0, 0.0]]))
    np.testing.assert_array_equal(tracker.estimate(1).parameters, before)
    assert tracker.frames_used == 2 and tracker.knows(2) and not tracker.knows(3)
