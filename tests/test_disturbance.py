"""Load disturbances: exact values, composition and seeded reproducibility."""

import numpy as np
import pytest

from lfc.sim import disturbance as ld


def test_step_values():
    d = ld.step([0.1, 0.2], t0=1.0)
    np.testing.assert_array_equal(d.sample([0.0, 0.99, 1.0, 5.0]),
                                  [[0, 0], [0, 0], [0.1, 0.2], [0.1, 0.2]])


def test_sequence_table_3_6():
    table = np.array([[0.01, 0, -0.02, 0, -0.03], [0, 0.02, 0, 0, 0.03], [0, 0, 0, 0.02, 0]])
    d = ld.sequence(table.T, period=60.0)
    t = np.array([0.0, 59.99, 60.0, 130.0, 185.0, 299.0, 400.0])
    np.testing.assert_allclose(d.sample(t), table.T[[0, 0, 1, 2, 3, 4, 4]])


def test_noise_bounded_seeded_and_grid_independent():
    d = ld.noise(0.1, seed=42, n_areas=3, hold_time=0.1)
    fine = d.sample(np.arange(0, 50, 0.01))
    coarse = ld.noise(0.1, seed=42, n_areas=3, hold_time=0.1).sample(np.arange(0, 50, 0.1))
    assert np.max(np.abs(fine)) <= 0.1
    np.testing.assert_array_equal(fine[::10], coarse)  # depends on the seed, not the grid
    # Uniform on [-0.1, 0.1]: mean 0, variance a²/3.
    draws = coarse.ravel()
    assert abs(draws.mean()) < 0.01
    assert draws.var() == pytest.approx(0.01 / 3, rel=0.1)
    other = ld.noise(0.1, seed=43, n_areas=3).sample(np.arange(0, 50, 0.1))
    assert not np.allclose(other, coarse)


def test_noise_prefix_stable_when_horizon_grows():
    d = ld.noise(0.5, seed=1, n_areas=2)
    short = d.sample(np.arange(0, 10, 0.1))
    long = ld.noise(0.5, seed=1, n_areas=2).sample(np.arange(0, 100, 0.1))
    np.testing.assert_array_equal(short, long[:100])


def test_composition_adds():
    d = ld.step([0.2] * 3) + ld.noise(0.1, seed=0, n_areas=3)
    t = np.arange(0, 3, 0.01)
    np.testing.assert_allclose(d.sample(t), 0.2 + ld.noise(0.1, seed=0, n_areas=3).sample(t))
    assert d.seeds == [0]
    assert "step" in d.describe() and "noise" in d.describe()


@pytest.mark.parametrize("factory,message", [
    (lambda: ld.noise(-0.1, seed=0, n_areas=3), "max_amplitude"),
    (lambda: ld.noise(0.1, seed=-1, n_areas=3), "seed"),
    (lambda: ld.noise(0.1, seed=0, n_areas=3, hold_time=0), "hold_time"),
    (lambda: ld.noise(0.1, seed=0, n_areas=3, distribution="pink"), "distribution"),
    (lambda: ld.sequence([[0.1]], period=-1), "period"),
    (lambda: ld.step([np.nan]), "NaN"),
    (lambda: ld.step([0.1, 0.1]) + ld.step([0.1]), "cannot add"),
])
def test_validation(factory, message):
    with pytest.raises((ValueError, TypeError), match=message):
        factory()
