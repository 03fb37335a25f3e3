# pdmkit.World against the C++ pdm::sim::World and against RVO2 itself: RVO2's Blocks example
# (../shared/data/rvo2/blocks.scenario.md), driven through set_pref_velocities with the scenario's
# float32 rule and LCG nudge, must give the same float32 trajectories bit for bit.
import gzip
import itertools
import subprocess

import numpy as np
import pdmkit
import pytest

from conftest import required_path

STEPS = 150
AGENTS = 100


def blocks_world():
    world = pdmkit.World(time_step_s=0.25, threads=1)
    settings = pdmkit.AgentSettings(neighbor_dist_m=15, max_neighbors=10, time_horizon_s=5,
                                    time_horizon_obst_s=5, radius_m=2, max_speed_mps=2)
    starts, goals = [], []
    for i, j in itertools.product(range(5), range(5)):
        u, w = 55 + 10 * i, 55 + 10 * j
        starts += [(u, w), (-u, w), (u, -w), (-u, -w)]
        goals += [(-75, -75), (75, -75), (-75, 75), (75, 75)]
    ids = world.add_agents(np.array(starts, dtype=np.float32), settings)
    assert list(ids) == list(range(AGENTS))
    for block in ([(-10, 40), (-40, 40), (-40, 10), (-10, 10)],
                  [(10, 40), (10, 10), (40, 10), (40, 40)],
                  [(10, -40), (40, -40), (40, -10), (10, -10)],
                  [(-10, -40), (-10, -10), (-40, -10), (-40, -40)]):
        world.add_obstacle(np.array(block, dtype=np.float32))
    return world, np.array(goals, dtype=np.float32)


def lcg_draws(count):
    state, out = 12345, np.empty(count, dtype=np.float32)
    for k in range(count):
        state = (state * 1664525 + 1013904223) & 0xFFFFFFFF
        out[k] = np.float32(state >> 8) * np.float32(2.0 ** -24)
    return out


def rows(world, step):
    p, v = world.positions(), world.velocities()
    assert p.dtype == np.float32 and p.shape == (AGENTS, 2)
    return [f"{step},{i},{p[i, 0]:.9g},{p[i, 1]:.9g},{v[i, 0]:.9g},{v[i, 1]:.9g}"
            for i in range(AGENTS)]


def blocks_in_python(steps):
    world, goals = blocks_world()
    draws = lcg_draws(2 * AGENTS * steps).reshape(steps, AGENTS, 2)
    lines = ["step,agent,x,y,vx,vy"] + rows(world, 0)
    for step in range(1, steps + 1):
        d = goals - world.positions()
        s = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        far = s > np.float32(1)
        inv = np.float32(1) / np.sqrt(s)
        d[far] = d[far] * inv[far, None]
        d = d + (draws[step - 1] - np.float32(0.5)) * np.float32(0.0002)
        world.set_pref_velocities(d)
        world.step()
        lines += rows(world, step)
    assert world.step_count == steps
    return lines


def test_blocks_equals_the_cpp_world_bit_for_bit():
    reference = required_path("PDM_SIM_REFERENCE")
    cpp = subprocess.run([str(reference), str(STEPS)], check=True, capture_output=True,
                         text=True).stdout.splitlines()
    assert len(cpp) == 1 + AGENTS * (STEPS + 1)
    python = blocks_in_python(STEPS)
    mismatches = [(a, b) for a, b in zip(cpp, python) if a != b]
    assert not mismatches[:3]
    assert len(python) == len(cpp)


def test_blocks_equals_rvo2_bit_for_bit():
    shared = required_path("PDM_SHARED_DIR")
    with gzip.open(shared / "data/rvo2/blocks.csv.gz", "rt") as f:
        rvo2 = [line.rstrip("\n") for line in itertools.islice(f, 1 + AGENTS * (STEPS + 1))]
    python = blocks_in_python(STEPS)
    assert python == rvo2


def test_goals_and_bad_input():
    world = pdmkit.World(time_step_s=0.1)
    # Two walkers 100 m apart (beyond the 15 m neighbour distance): each walks freely.
    world.add_agents(np.array([[0.0, 0.0], [100.0, 0.0]]), pdmkit.AgentSettings(pref_speed_mps=1.0))
    world.set_goals(np.array([[5.0, 0.0], [100.0, 5.0]]))
    world.step(20)
    p = world.positions()
    # Free walkers at 1 m/s for 2 s, goals farther than that: 2 m along each line.
    np.testing.assert_allclose(p, [[2.0, 0.0], [100.0, 2.0]], atol=1e-4)
    assert world.time_s == pytest.approx(2.0)
    with pytest.raises(ValueError, match=r"shape \(n, 2\)"):
        world.set_goals(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="one row per agent"):
        world.set_goals(np.zeros((3, 2)))
    with pytest.raises(IndexError, match="agent 7 does not exist"):
        world.set_pref_velocities(np.zeros((1, 2)), ids=np.array([7]))
    with pytest.raises(ValueError, match="radius"):
        world.add_agents(np.zeros((1, 2)), pdmkit.AgentSettings(radius_m=-1))
