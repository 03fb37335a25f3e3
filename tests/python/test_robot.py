# The complementary robot through pdmkit: d_des = mean(1 - d_i); the solution meets D . x = d_des
# (checked with the closed-form normalisation), stays inside the limits, and no other feasible
# point with the same Max Neighbors costs less (random feasible moves along the constraint).
import numpy as np
import pdmkit
import pytest

DEFAULTS = np.array([15.0, 10.0, 24.0, 0.8, 1.4])
HALF_RANGES = np.array([13.5, 19.5, 11.5, 0.85, 0.5])
TABLE_MIN = np.array([3.0, 1.0, 1.0, 0.3, 1.2])  # the paper's parameter table
TABLE_MAX = np.array([30.0, 40.0, 24.0, 2.0, 2.2])


def test_desired_dominance():
    assert pdmkit.desired_dominance(np.array([0.2, 0.4])) == pytest.approx(0.7, abs=1e-15)
    assert pdmkit.desired_dominance(np.array([])) is None
    assert pdmkit.desired_dominance(np.array([1.5, -1.0])) == pytest.approx(0.5)  # clamped
    w = pdmkit.DesiredDominanceWeighting()
    w.distance_scale_m = 1.0
    near_far = pdmkit.desired_dominance(np.array([0.0, 1.0]), distances_m=np.array([0.0, 10.0]),
                                        weighting=w)
    assert near_far == pytest.approx(1.0 / (1.0 + np.exp(-10.0)), abs=1e-12)


def cost(x, x0, weights):
    return float(np.sum(weights * (x - x0) ** 2))


def test_solution_meets_the_equality_and_is_optimal():
    model = pdmkit.paper_model()
    robot = pdmkit.default_robot_profile()
    d = model.coefficients
    x0 = (robot.nominal - DEFAULTS) / HALF_RANGES
    for d_des in (0.3, 0.5, 0.7):
        s = pdmkit.solve_complementary(model, robot, d_des)
        assert s.reachable, s.note
        x = (s.parameters - DEFAULTS) / HALF_RANGES
        assert float(d @ x) == pytest.approx(d_des, abs=1e-9)
        assert s.achieved_dominance == pytest.approx(d_des, abs=1e-9)
        lower = np.maximum(robot.lower, TABLE_MIN)
        upper = np.minimum(robot.upper, TABLE_MAX)
        assert np.all(s.parameters >= lower - 1e-9) and np.all(s.parameters <= upper + 1e-9)
        assert s.parameters[1] == round(s.parameters[1])  # integer Max Neighbors
        lo, hi = (lower - DEFAULTS) / HALF_RANGES, (upper - DEFAULTS) / HALF_RANGES
        best = cost(x, x0, robot.weights)
        rng = np.random.default_rng(1)
        free = [0, 2, 3, 4]  # Max Neighbors stays at the solution's integer
        for _ in range(2000):
            step = np.zeros(5)
            step[free] = rng.normal(size=4) * 0.05
            step[free] -= d[free] * (d[free] @ step[free]) / (d[free] @ d[free])  # keep D . x
            y = x + step
            if np.all(y >= lo) and np.all(y <= hi):
                assert cost(y, x0, robot.weights) >= best - 1e-12


def test_unreachable_and_bad_profiles():
    model = pdmkit.paper_model()
    robot = pdmkit.default_robot_profile()
    s = pdmkit.solve_complementary(model, robot, 5.0)
    assert not s.reachable and "outside the reachable range" in s.note
    assert s.achieved_dominance == pytest.approx(s.reachable_max)
    robot.weights = [1, 1, 0, 1, 1]
    with pytest.raises(pdmkit.InputError, match="weights.planning_horizon"):
        pdmkit.solve_complementary(model, robot, 0.5)
    with pytest.raises(ValueError, match="expected 5 values"):
        robot.nominal = [1, 2, 3]
