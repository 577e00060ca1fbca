"""How the chain's drilling rates are judged (issue 13): a protocol that cannot be tuned.

Two yardsticks sit beside the chain's rates on the paper's six rocks (Fig. 13):

- a prediction band per rock: the rate's 5th and 95th percentiles over rocks drawn within
  the published ranges of their properties (``rock.ranges``), the constants held fixed.
  A measured rate outside its band is one the model cannot reach with that rock's data;
- a baseline: the one-line power law rate = A sigma_c^-b in the compressive strength,
  fitted to the same measured rates, and checked like the chain by leave-one-out. A chain
  that does not beat it on rocks it has not seen has learnt nothing the strength alone does
  not say.

docs/calibration.md, "Judging protocol: bands and baseline", gives the rules. Pure functions:
no files, no terminal; the band's runs go through ``parallel.map_calls``, the pool of
``udrill sweep``.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence

import numpy as np

from .config import DrillConfig, validate
from .parallel import map_calls

#: a strictly positive range wider than this ratio (high / low) is sampled uniformly in log
LOG_RATIO = 3.0
#: the band: these percentiles of the sampled rates (numpy's linear interpolation)
BAND_PERCENTILES = (5.0, 95.0)
#: the baseline's unit convention, stored beside A and b
BASELINE_UNIT = ("rate_mm_min = A * sigma_c**(-b): A in mm/min at sigma_c = 1 Pa, sigma_c "
                 "the rock's compressive strength in Pa, b dimensionless")


# --------------------------------------------------------------------------- the baseline

def rms_log_error(pred, meas) -> float:
    """Root mean square of ln(pred / meas) over the rocks.

    Parameters
    ----------
    pred, meas : array_like
        Predicted and measured rates, same unit, same length; ``meas`` > 0.

    Returns
    -------
    float
        sqrt(mean(ln(pred_i / meas_i)^2)); ``inf`` when a prediction is 0 or negative (a
        zero rate is infinitely far from a measured one on a log scale), ``nan`` for no rocks.
    """
    pred, meas = np.asarray(pred, float), np.asarray(meas, float)
    if pred.shape != meas.shape:
        raise ValueError(f"pred and meas differ in shape: {pred.shape} and {meas.shape}")
    if pred.size == 0:
        return float("nan")
    if np.any(pred <= 0):
        return float("inf")
    return float(np.sqrt(np.mean(np.log(pred / meas) ** 2)))


def baseline_fit(sigma_c, rates) -> tuple[float, float]:
    """The power law rate = A sigma_c^-b through the points, least squares in log space.

    Closed form: ln rate = ln A - b ln sigma_c is a straight line in (ln sigma_c, ln rate);
    its slope and intercept are those of ordinary least squares.

    Parameters
    ----------
    sigma_c : array_like
        Compressive strengths (Pa), strictly positive, not all equal.
    rates : array_like
        Measured rates (mm/min, or any unit: A takes it), strictly positive.

    Returns
    -------
    A, b : float
        The prefactor (rate at sigma_c = 1 Pa) and the exponent.
    """
    x, y = _logs(sigma_c, rates)
    if x.size < 2:
        raise ValueError("the baseline needs at least 2 rocks")
    dx = x - x.mean()
    sxx = float(np.sum(dx * dx))
    if sxx == 0.0:
        raise ValueError("the baseline needs rocks of different compressive strengths")
    slope = float(np.sum(dx * (y - y.mean()))) / sxx
    return math.exp(float(y.mean()) - slope * float(x.mean())), -slope


def baseline_rate(a: float, b: float, sigma_c):
    """A sigma_c^-b (same unit as the rates A was fitted to)."""
    return a * np.asarray(sigma_c, float) ** (-b)


def baseline_leave_one_out(sigma_c, rates) -> dict:
    """Each rock predicted by the baseline fitted on the other rocks.

    Parameters
    ----------
    sigma_c, rates : array_like
        As for :func:`baseline_fit`; at least 3 rocks (each fit then has 2).

    Returns
    -------
    dict
        ``predicted``: the leave-one-out prediction of each rock (array, unit of
        ``rates``); ``fits``: the (A, b) of each fit; ``baseline_loo_rms_log_error``:
        :func:`rms_log_error` of the predictions against ``rates``.
    """
    sigma_c, rates = np.asarray(sigma_c, float), np.asarray(rates, float)
    if sigma_c.size < 3:
        raise ValueError("leave-one-out needs at least 3 rocks")
    preds, fits = np.empty(sigma_c.size), []
    for i in range(sigma_c.size):
        keep = np.arange(sigma_c.size) != i
        a, b = baseline_fit(sigma_c[keep], rates[keep])
        fits.append((a, b))
        preds[i] = baseline_rate(a, b, sigma_c[i])
    return {"predicted": preds, "fits": fits,
            "baseline_loo_rms_log_error": rms_log_error(preds, rates)}


def _logs(sigma_c, rates) -> tuple[np.ndarray, np.ndarray]:
    s, r = np.asarray(sigma_c, float), np.asarray(rates, float)
    if s.shape != r.shape or s.ndim != 1:
        raise ValueError("sigma_c and rates must be 1-d arrays of the same length")
    if np.any(~(s > 0)) or np.any(~(r > 0)):
        raise ValueError("the baseline needs strictly positive strengths and rates")
    return np.log(s), np.log(r)


# --------------------------------------------------------------------------- the bands

def log_uniform(low: float, high: float) -> bool:
    """Whether a range is sampled uniformly in log: strictly positive and wider than
    ``LOG_RATIO`` (high / low > 3); otherwise uniformly."""
    return low > 0 and high > LOG_RATIO * low


def band_configs(cfg: DrillConfig, n: int, seed: int) -> list[DrillConfig]:
    """n rocks drawn within the published ranges of the config's rock.

    Every property of ``cfg.rock.ranges`` is drawn independently, uniformly within
    [low, high], or uniformly in log when the range is strictly positive and spans more
    than a factor ``LOG_RATIO`` (3): a strength quoted as 20-200 MPa is then as likely to
    lie in 20-63 as in 63-200 MPa. The draws are ``numpy.random.default_rng(seed)``'s, an
    (n, k) matrix of uniforms over the k ranged properties in alphabetical order, so the
    samples depend on the seed and the ranges only. Properties without a range keep their
    value, and so does everything else of the config, except that each sample runs the one
    rock: ``simulation.drill`` gets ``rocks: null``, ``calibrate: false``, no
    ``rock_edits`` and ``band_samples: 0`` (a sample has no band of its own).

    Parameters
    ----------
    cfg : DrillConfig
        The config of one rock, with its ``rock.ranges`` (SI, property -> (low, high)).
    n : int
        Number of samples (0: none).
    seed : int
        Seed of the draws.

    Returns
    -------
    list of DrillConfig
        The n validated configs, in the order drawn.
    """
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    ranges = cfg.rock.ranges
    props = sorted(ranges)
    for p in props:
        lo, hi = ranges[p]
        value = getattr(cfg.rock, p, None)
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f"rock.ranges.{p}: not a numeric property of the rock")
        if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
            raise ValueError(f"rock.ranges.{p}: [low, high] with low <= high, got [{lo}, {hi}]")
    u = np.random.default_rng(seed).random((n, len(props)))
    raw = cfg.model_dump(mode="json")
    raw["simulation"]["drill"].update(rocks=None, calibrate=False, rock_edits=[],
                                      band_samples=0)
    out = []
    for row in u:
        rock = dict(raw["rock"])
        for p, x in zip(props, row):
            lo, hi = ranges[p]
            v = lo * (hi / lo) ** x if log_uniform(lo, hi) else lo + (hi - lo) * x
            rock[p] = float(min(max(v, lo), hi))  # rounding never leaves the range
        out.append(validate({**raw, "rock": rock}))
    return out


def band(rates) -> tuple[float, float]:
    """(p05, p95) of the finite rates: ``numpy.percentile``, linear interpolation between
    the order statistics; (nan, nan) when no rate is finite."""
    r = np.asarray(rates, float)
    r = r[np.isfinite(r)]
    if r.size == 0:
        return float("nan"), float("nan")
    lo, hi = np.percentile(r, BAND_PERCENTILES, method="linear")
    return float(lo), float(hi)


def _rate_or_nan(rate_fn: Callable[[DrillConfig], float], cfg: DrillConfig) -> float:
    """rate_fn(cfg); a sample whose run fails (or gives no rate) is NaN: data, not a crash."""
    try:
        rate = rate_fn(cfg)
    except (ValueError, ArithmeticError, RuntimeError):
        return float("nan")
    return float("nan") if rate is None else float(rate)


def rate_band(cfg: DrillConfig, n: int, seed: int, rate_fn: Callable[[DrillConfig], float],
              n_jobs: int = 1) -> tuple[float, float, np.ndarray]:
    """The prediction band of one rock: the rate's p05 and p95 over :func:`band_configs`.

    Parameters
    ----------
    cfg : DrillConfig
        The config of the rock, with its ``rock.ranges``.
    n, seed : int
        Number of samples and their seed (:func:`band_configs`).
    rate_fn : callable
        DrillConfig -> rate (mm/min); picklable (loky pickles with cloudpickle, so a
        lambda will do). The chain's: ``lambda c: drilling.analyze(c).rows[0]["rate_mm_min"]``
        (this module sits below ``drilling`` in the layers, so the caller passes it). A
        sample whose ``rate_fn`` raises ValueError, ArithmeticError or RuntimeError is NaN
        and left out of the percentiles.
    n_jobs : int
        joblib's n_jobs for ``parallel.map_calls``: 1 in this process. The result does not
        depend on it.

    Returns
    -------
    p05, p95 : float
        :func:`band` of the sampled rates (nan, nan for n = 0).
    rates : ndarray
        The rate of each sample, in the order of :func:`band_configs`.
    """
    rates = _rates(band_configs(cfg, n, seed), rate_fn, n_jobs)
    p05, p95 = band(rates)
    return p05, p95, rates


def _rates(cfgs: list[DrillConfig], rate_fn, n_jobs: int, progress=None) -> np.ndarray:
    if progress is not None:
        progress(0, len(cfgs))
    done = None if progress is None else (lambda k: progress(k, len(cfgs)))
    return np.asarray(map_calls(functools.partial(_rate_or_nan, rate_fn), cfgs, jobs=n_jobs,
                                on_progress=done), float).reshape(len(cfgs))


# --------------------------------------------------------------------------- the protocol

def judge(rows: Sequence[dict], cfgs: Sequence[DrillConfig],
          rate_fn: Callable[[DrillConfig], float], n: int, seed: int,
          n_jobs: int = 1, progress: Callable[[int, int], None] | None = None) -> dict:
    """Bands and baseline for the rocks of a drill run.

    Parameters
    ----------
    rows : sequence of dict
        The run's rows (``DrillResult.rows``): ``rock``, ``rate_mm_min``,
        ``measured_rate_mm_min`` (None or 0 when the rock has none), and, when the chain was
        checked by leave-one-out, ``loo_rate_mm_min`` (or ``leave_one_out_rate_mm_min``).
    cfgs : sequence of DrillConfig
        The config of each row's rock, in the same order; ``rock.compressive_strength`` (Pa)
        is the baseline's variable, ``rock.ranges`` the band's.
    rate_fn : callable
        DrillConfig -> rate (mm/min), as for :func:`rate_band`.
    n, seed : int
        Band samples per rock (0: no bands) and their seed. Every rock uses the same seed,
        so that a rock's band does not depend on which other rocks run; a rock without
        ``rock.ranges`` gets no band (None).
    n_jobs : int
        joblib's n_jobs for the band runs.
    progress : callable, optional
        Called as ``progress(done, total)`` as the band runs finish (``done`` 0 before the
        first). It only reports; the result does not depend on it.

    Returns
    -------
    dict
        ``rocks``: rock -> the figures to add to its row: with n > 0,
        ``rate_band_mm_min`` [p05, p95], ``measured_in_band`` and ``band_failed_samples``
        (NaN samples left out);
        ``baseline_rate_mm_min`` (the fit on every rock with a measured rate; 2 or more) and
        ``baseline_loo_rate_mm_min`` (the fit on the others; 3 or more), None where there is
        none. Top level: ``baseline`` {``A``, ``b``, ``unit``, ``rocks_fitted``} or None,
        ``baseline_loo_rms_log_error`` and ``chain_loo_rms_log_error`` (the chain's
        leave-one-out rates on the same rocks) or None, and ``band`` {``samples``, ``seed``,
        ``percentiles``, ``log_ratio``}.
    """
    if len(rows) != len(cfgs):
        raise ValueError(f"{len(rows)} rows but {len(cfgs)} configs")
    names = [r["rock"] for r in rows]
    per = {name: {"baseline_rate_mm_min": None, "baseline_loo_rate_mm_min": None}
           for name in names}
    sigma = np.array([c.rock.compressive_strength for c in cfgs], float)
    meas = np.array([r.get("measured_rate_mm_min") or np.nan for r in rows], float)
    have = np.flatnonzero(meas > 0)
    out: dict = {"rocks": per, "baseline": None, "baseline_loo_rms_log_error": None,
                 "chain_loo_rms_log_error": None,
                 "band": {"samples": n, "seed": seed, "percentiles": list(BAND_PERCENTILES),
                          "log_ratio": LOG_RATIO}}
    if have.size >= 2 and np.unique(sigma[have]).size >= 2:
        a, b = baseline_fit(sigma[have], meas[have])
        out["baseline"] = {"A": a, "b": b, "unit": BASELINE_UNIT,
                           "rocks_fitted": [names[i] for i in have]}
        for name, s in zip(names, sigma):
            per[name]["baseline_rate_mm_min"] = float(baseline_rate(a, b, s))
    if have.size >= 3 and all(np.unique(np.delete(sigma[have], k)).size >= 2
                              for k in range(have.size)):
        loo = baseline_leave_one_out(sigma[have], meas[have])
        for i, pred in zip(have, loo["predicted"]):
            per[names[i]]["baseline_loo_rate_mm_min"] = float(pred)
        out["baseline_loo_rms_log_error"] = loo["baseline_loo_rms_log_error"]
        chain = [rows[i].get("loo_rate_mm_min", rows[i].get("leave_one_out_rate_mm_min"))
                 for i in have]
        if all(c is not None for c in chain):
            out["chain_loo_rms_log_error"] = rms_log_error(chain, meas[have])
    if n > 0:
        for name in names:
            per[name].update(rate_band_mm_min=None, band_failed_samples=None,
                             measured_in_band=None)
        ranged = [i for i, c in enumerate(cfgs) if c.rock.ranges]
        samples = [band_configs(cfgs[i], n, seed) for i in ranged]
        # one pool for every rock's samples: the workers stay busy across rocks
        rates = _rates([c for s in samples for c in s], rate_fn, n_jobs,
                       progress).reshape(len(ranged), n)
        for i, r in zip(ranged, rates):
            lo, hi = band(r)
            m = meas[i]
            per[names[i]].update(
                rate_band_mm_min=[lo, hi], band_failed_samples=int(np.sum(~np.isfinite(r))),
                measured_in_band=bool(lo <= m <= hi) if m > 0 and math.isfinite(lo) else None)
    return out
