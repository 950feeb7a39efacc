"""The FE correction of the gear surrogate does not fit the FE's own scatter, and the held-out draws whose
FE run fails are replaced (issue 22; docs/gear_surrogate.md, "The wide model on the converged FE").

* ``GearWearSurrogate(fe_noise=sd)`` keeps the GP's white-noise variance at or above (sd / std y)^2 of the
  standardised target. Shown on a smooth function plus seeded scatter of a known sd: with the floor the
  fit leaves residuals of the order of that scatter at its own training points (it does not interpolate
  them; the free GP of the first wide campaign chose a noise of 1e-5 of the variance and went through its
  runs, adding errors of 10 % and more between them) and lies nearer the smooth truth than the samples.
* ``physical_holdout(extra=...)``: the draws of a regime continue in the same seeded sequence, so the first
  ``per_regime`` draws stay the same and only the named regime gets more.
"""
from __future__ import annotations

import numpy as np
import pytest

from lifepredict.gears.surrogate_model import GearWearSurrogate
from lifepredict.gears.surrogate_wide import physical_holdout
from surrogate.gear_doe_wide import WIDE_SPACE
from surrogate.gp import fit_gp


def _noisy_sample(n=60, sd=0.005, seed=0):
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, (n, 2))
    truth = 0.1 * np.sin(3.0 * x[:, 0]) + 0.05 * x[:, 1] ** 2
    return x, truth, truth + rng.normal(0.0, sd, n)


def test_the_noise_bounds_follow_the_fe_scatter_and_default_to_before():
    y = np.array([0.0, 0.1, -0.1, 0.05])
    assert GearWearSurrogate().noise_bounds(y) == (1e-12, 1e-2)         # the bounds of every model before
    lo, hi = GearWearSurrogate(fe_noise=0.005).noise_bounds(y)
    assert lo == pytest.approx((0.005 / np.std(y)) ** 2, rel=1e-12) and hi == 1.0
    # a constant target (Winkler runs: c_FE = 0 exactly) has no scale to compare the scatter with
    assert GearWearSurrogate(fe_noise=0.005).noise_bounds(np.zeros(5))[0] == 1e-12


def test_the_floor_stops_the_gp_from_interpolating_the_scatter():
    sd = 0.005
    x, truth, y = _noisy_sample(sd=sd)
    floor = fit_gp(x, y, noise_bounds=GearWearSurrogate(fe_noise=sd).noise_bounds(y))
    assert floor.noise_level >= (sd / np.std(y)) ** 2 * (1 - 1e-9)
    # a GP whose noise is at least the scatter smooths it: its residual at its own training points is a
    # sizeable part of sd (60 points of a smooth 2-D function: few effective parameters, so the residual is
    # close to sd; half of it is a safe lower bound), where an interpolating GP leaves ~0
    res = np.sqrt(np.mean((floor.predict(x)[0] - y) ** 2))
    assert res > 0.5 * sd
    # and the smoothed fit is nearer the truth than the scattered samples are (their rms distance is sd)
    assert np.sqrt(np.mean((floor.predict(x)[0] - truth) ** 2)) < np.sqrt(np.mean((y - truth) ** 2))


def test_held_out_replacements_keep_the_first_draws_and_add_to_their_regime():
    base, tally = physical_holdout(WIDE_SPACE, 1, seed=5)
    label = base["regime"].iloc[3]
    more, tally2 = physical_holdout(WIDE_SPACE, 1, seed=5, extra={label: 2})
    cols = ["z1", "z2", "x1", "x2", "load_group", "wear_group"]
    key = lambda d: [tuple(np.round(r, 12)) for r in d[cols].to_numpy(float)]   # noqa: E731
    assert set(key(base)) <= set(key(more))
    assert (more["regime"] == label).sum() == 3 and len(more) == len(base) + 2
    assert tally2["kept"] == tally["kept"] + 2


def test_the_cli_refuses_a_scatter_that_is_no_standard_deviation(tmp_path, capsys):
    from lifepredict.cli import main

    rc = main(["surrogate", "build-gear", "--work", str(tmp_path / "w"), "--model", str(tmp_path / "m.skops"),
               "--space", "wide", "--adaptive", "--fe-noise", "-0.1"])
    assert rc == 2
    assert "--fe-noise must be >= 0" in capsys.readouterr().err
    assert not (tmp_path / "m.skops").exists()
