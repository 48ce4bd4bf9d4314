"""Shared fixtures."""

from pathlib import Path

import numpy as np
import pytest

import lfc

ROOT = Path(__file__).resolve().parents[1]
THREE_AREA = ROOT / "data" / "systems" / "three_area.toml"


@pytest.fixture
def three_area():
    return lfc.load_system(THREE_AREA)


def random_system(rng, n_areas):
    """A random, physically plausible N-area system with a random connected tie graph."""
    areas = [
        lfc.Area(damping=rng.uniform(0.005, 0.03), inertia_2h=rng.uniform(0.1, 0.3),
                 droop=rng.uniform(2.0, 3.5), governor_time_constant=rng.uniform(0.05, 0.1),
                 turbine_time_constant=rng.uniform(0.2, 0.5))
        for _ in range(n_areas)
    ]
    ties = np.zeros((n_areas, n_areas))
    for i in range(1, n_areas):  # a spanning tree keeps the network connected
        j = rng.integers(0, i)
        ties[i, j] = ties[j, i] = rng.uniform(0.05, 0.3)
    extra = rng.uniform(size=(n_areas, n_areas)) < 0.3
    extra = np.triu(extra, 1)
    ties[extra] = ties.T[extra] = rng.uniform(0.05, 0.3, size=extra.sum())
    return lfc.PowerSystem.from_areas(areas, ties, ace_bias="natural", name=f"random{n_areas}")
