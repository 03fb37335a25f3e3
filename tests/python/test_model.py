# PDM models through pdmkit: the paper's coefficients, predictions against the closed form
# d = b + D . (P - defaults) / half_ranges, dominance clamping, parameters by name, bad input.
import json

import numpy as np
import pdmkit
import pytest

PAPER_D = [0.01, -0.07, -0.41, 0.05, 0.14]
DEFAULTS = [15.0, 10.0, 24.0, 0.8, 1.4]
HALF_RANGES = [13.5, 19.5, 11.5, 0.85, 0.5]


def test_paper_model_and_closed_form():
    model = pdmkit.paper_model()
    assert model.name == "paper"
    np.testing.assert_array_equal(model.coefficients, PAPER_D)
    np.testing.assert_array_equal(model.defaults, DEFAULTS)
    np.testing.assert_array_equal(model.half_ranges, HALF_RANGES)
    rng = np.random.default_rng(3)
    p = rng.uniform([3, 1, 1, 0.3, 1.2], [30, 40, 24, 2.0, 2.2], size=(50, 5))
    expected = ((p - DEFAULTS) / HALF_RANGES) @ np.array(PAPER_D)
    np.testing.assert_allclose(model.predict(p), expected, rtol=0, atol=1e-14)
    assert model.predict(np.array(DEFAULTS)) == 0.0
    assert isinstance(model.predict(p[0]), float)


def test_dominance_is_clamped_and_follows_the_model():
    model = pdmkit.paper_model()
    # Short horizon and fast: d = (0.41 * 23/11.5 ... ) > 1 raw; clamped to 1.
    dominant = np.array([15.0, 10.0, 1.0, 0.8, 2.2])
    assert model.predict(dominant) > 1.0
    assert pdmkit.dominance(model, dominant) == 1.0
    # Outside the study box (horizon 40 s) the parameters are clamped to the box first.
    assert pdmkit.dominance(model, np.array([15.0, 10.0, 40.0, 0.8, 1.4])) == pytest.approx(0.0)
    inside = np.array([20.0, 5.0, 12.0, 1.0, 1.6])
    assert pdmkit.dominance(model, inside) == pytest.approx(model.predict(inside), abs=1e-15)
    d = pdmkit.dominance(model, np.stack([dominant, inside]))
    assert d.shape == (2,)


def test_model_file_round_trip(tmp_path):
    text = pdmkit.paper_model().describe()
    assert "0.41" in text or "-0.41" in text
    bad = tmp_path / "model.json"
    bad.write_text(json.dumps({"format": "something-else"}))
    with pytest.raises(pdmkit.InputError, match="model.json"):
        pdmkit.load_model(str(bad))
    with pytest.raises(ValueError):
        pdmkit.load_model(str(tmp_path / "missing.json"))
    with pytest.raises(ValueError, match=r"\(5,\) or \(n, 5\)"):
        pdmkit.paper_model().predict(np.zeros((2, 4)))


def test_parameters_by_name():
    assert pdmkit.PARAMETER_NAMES == ["neighbor_dist", "max_neighbors", "planning_horizon",
                                      "radius", "pref_speed"]
    assert pdmkit.parameter_index("planning_horizon") == 2
    assert pdmkit.parameter_index("timeHorizon") == 2
    assert pdmkit.parameter_index("Pref Speed") == 4
    with pytest.raises(ValueError, match="unknown motion parameter 'speed'"):
        pdmkit.parameter_index("speed")
