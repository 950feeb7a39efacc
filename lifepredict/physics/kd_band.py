"""The kD band: quantiles of the effective wear coefficient and the life quantiles they give
(docs/theory.md eqs. 8.26-8.27).

kD is log-normal with median ``kd`` and the 95 % interval ``kd_ci95``:
sigma_ln = ln(hi / lo) / (2 z_0.975). A friction scatter (mu ~ N(friction, friction_std),
clipped at 0) multiplies it by the Sarkar factor ratio sqrt(1 + 3 mu^2) / sqrt(1 + 3 friction^2)
(eq. 2.36; the calibration already holds the mean friction).

The wear law is linear in kD and nothing else ages, h(N; kD) = H(kD N) (eq. 8.26), so the life
for another kD is life_at_kd * kd / kD, and a life quantile belongs to the complementary kD
quantile (``KD_OF_LIFE``: the P10 life, 10 % of the gears failing earlier, is the life at the
90th percentile of kD).

Pure functions; imports only numpy and ``physics.sarkar`` (no scipy: the physics layer stays
cheap to import, see ``hermite``).
"""
from __future__ import annotations

import math

import numpy as np

from lifepredict.physics.sarkar import sarkar_factor

__all__ = ["KD_OF_LIFE", "Z_CI95", "Z_OF_QUANTILE", "kd_sigma_ln", "kd_quantiles", "life_quantiles"]

#: the standard normal quantile of a two-sided 95 % interval, as the calibration's ``kd_ci95`` was
#: made with (kept at 7 digits: the recorded results and the theory use this value)
Z_CI95 = 1.959964

#: standard normal quantile z_q of each reported level: scipy.stats.norm.ppf(q) to the last bit
#: (tests/test_kd_quantiles.py checks them; written out so the physics layer needs no scipy)
Z_OF_QUANTILE = {"p10": -1.2815515655446004, "p50": 0.0, "p90": 1.2815515655446004}

#: the kD quantile a life quantile belongs to (life ~ 1 / kD reverses the order)
KD_OF_LIFE = {"p10": "p90", "p50": "p50", "p90": "p10"}

#: percentiles of the sampled path (numpy.percentile units), in the order of Z_OF_QUANTILE
_PERCENTILES = {"p10": 10, "p50": 50, "p90": 90}


def kd_sigma_ln(kd_ci95) -> float:
    """sigma of ln kD from the 95 % interval (eq. 8.27); 0 for a point value (lo >= hi)."""
    lo, hi = kd_ci95
    return math.log(hi / lo) / (2.0 * Z_CI95) if hi > lo else 0.0


def kd_quantiles(kd: float, kd_ci95, friction: float | None = None, friction_std: float = 0.0,
                 n_samples: int = 40000, seed: int = 12345) -> dict:
    """P10/P50/P90 of the effective kD: {"p10", "p50", "p90"}.

    Without friction scatter (``friction`` None or ``friction_std`` 0) kD is log-normal and its
    quantiles are exact: kd exp(sigma_ln z_q) (``n_samples``/``seed`` unused).

    With friction scatter (``friction_std`` > 0) the Sarkar factor of a normal friction clipped
    at 0 has no closed-form distribution, nor has its product with the log-normal, so the
    quantiles are sampled: ``n_samples`` draws with a fixed ``seed`` (the same figures on every
    run and machine; the log-normal draws first, then the friction, as the recorded results were
    made). The standard error of a sampled quantile is sqrt(p (1 - p) / n) / f(x_p): 5e-4 relative
    at P10/P90 for the default 40 000 draws on the shipped example (kD +-8.6 %, mu 0.5 +- 0.05;
    tests/test_kd_quantiles.py checks it against the exact mixture by quadrature).
    """
    sigma = kd_sigma_ln(kd_ci95)
    if friction is None or not friction_std > 0:
        return {q: kd * math.exp(sigma * z) for q, z in Z_OF_QUANTILE.items()}
    rng = np.random.default_rng(seed)
    k = kd * np.exp(sigma * rng.standard_normal(n_samples))
    mu = np.clip(friction + friction_std * rng.standard_normal(n_samples), 0.0, None)
    k = k * sarkar_factor(mu) / sarkar_factor(friction)
    q = np.percentile(k, list(_PERCENTILES.values()))
    return {name: float(v) for name, v in zip(_PERCENTILES, q)}


def life_quantiles(life_at_kd: float, kd: float, kd_q: dict) -> dict:
    """Life quantiles {"p10", "p50", "p90"} from the life ``life_at_kd`` simulated at ``kd``.

    life_q = life_at_kd * kd / kD_{KD_OF_LIFE[q]} (eq. 8.26; ``kd_q`` from ``kd_quantiles``).
    Any quantity proportional to the life scales the same (e.g. the ends of a model band of
    the life at ``kd``).
    """
    return {q: life_at_kd * kd / kd_q[KD_OF_LIFE[q]] for q in KD_OF_LIFE}
