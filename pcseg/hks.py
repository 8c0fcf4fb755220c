"""Heat kernel signature (paper eq. 4 and 10) and its diffusion times.

``HKS_t(x) = sum_i exp(-lambda_i t) phi_i(x)^2`` over the computed eigenpairs.
The diffusion times are tied to the spectrum (Sun, Ovsjanikov & Guibas 2009):
log-spaced from ``4 ln 10 / lambda_max`` (where the truncated sum has decayed
to 1e-4 of its first term, so truncation does not show) to
``4 ln 10 / lambda_1`` (beyond it the HKS is the constant plus the first
eigenfunction: no more shape information, the paper's Figure 2 "linear"
regime). Eigenvalues scale as 1/s^2 with units, so these times scale as s^2
and ``lambda t`` is unit-free; the normalised HKS (divided by its
area-weighted mean, the heat trace over the area) is then the same in metres
and millimetres and for any point count.
"""

from __future__ import annotations

import numpy as np

from .errors import InputError

__all__ = ["diffusion_times", "heat_kernel_signature", "normalize_hks", "heat_trace"]

_LN10x4 = 4.0 * np.log(10.0)


def _first_nonzero(evals: np.ndarray) -> float:
    positive = evals[evals > 1e-8 * evals[-1]]
    if len(positive) == 0:
        raise InputError("all eigenvalues are zero; the spectrum carries no shape")
    return float(positive[0])


def diffusion_times(
    evals: np.ndarray,
    n_times: int = 8,
    *,
    t_min: float | None = None,
    t_max: float | None = None,
) -> np.ndarray:
    """Log-spaced diffusion times over the range the spectrum resolves.

    Parameters
    ----------
    evals : (k,) float
        Ascending eigenvalues (1/unit^2); the first may be zero.
    n_times : int
        Number of times.
    t_min, t_max : float, optional
        Override the ends (unit^2); default ``4 ln10 / lambda_max`` and
        ``4 ln10 / lambda_1`` (first non-zero eigenvalue).

    Returns
    -------
    times : (n_times,) float
        Ascending, in unit^2.
    """
    evals = np.asarray(evals, dtype=float)
    if evals.ndim != 1 or len(evals) < 2 or not np.all(np.isfinite(evals)):
        raise InputError(
            f"`evals` should be a finite (k,) array with k >= 2, shape is {evals.shape}"
        )
    if n_times < 1:
        raise InputError(f"n_times should be at least 1, got {n_times}")
    if t_min is None and not evals[-1] > 0:
        raise InputError("all eigenvalues are zero; the spectrum carries no shape")
    lo = _LN10x4 / float(evals[-1]) if t_min is None else float(t_min)
    hi = _LN10x4 / _first_nonzero(evals) if t_max is None else float(t_max)
    if not 0 < lo < hi:
        raise InputError(
            f"diffusion time range should satisfy 0 < t_min < t_max, got {lo:g}, {hi:g}"
        )
    if n_times == 1:
        return np.array([np.sqrt(lo * hi)])
    return np.geomspace(lo, hi, n_times)


def heat_kernel_signature(evals: np.ndarray, evecs: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Heat kernel signature ``k_t(x, x)`` at every point and time (eq. 4, 10).

    Parameters
    ----------
    evals : (k,) float
        Eigenvalues (1/unit^2).
    evecs : (w, k) float
        M-orthonormal eigenvectors.
    times : (T,) float
        Diffusion times (unit^2).

    Returns
    -------
    hks : (w, T) float
        Positive; in 1/unit^2 (heat per area).
    """
    evals = np.asarray(evals, dtype=float)
    evecs = np.asarray(evecs, dtype=float)
    times = np.atleast_1d(np.asarray(times, dtype=float))
    if evecs.ndim != 2 or evecs.shape[1] != len(evals):
        raise InputError(f"`evecs` should have shape (w, {len(evals)}), shape is {evecs.shape}")
    if times.ndim != 1 or np.any(times <= 0) or not np.all(np.isfinite(times)):
        raise InputError("`times` should be a (T,) array of positive diffusion times")
    decay = np.exp(-np.outer(evals, times))  # (k, T)
    return (evecs * evecs) @ decay


def heat_trace(evals: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Truncated heat trace ``sum_i exp(-lambda_i t)``.

    Parameters
    ----------
    evals : (k,) float
    times : (T,) float

    Returns
    -------
    trace : (T,) float
        Equal to ``mass @ hks`` for M-orthonormal eigenvectors.
    """
    return np.exp(-np.outer(np.asarray(evals, float), np.atleast_1d(times))).sum(axis=0)


def normalize_hks(hks: np.ndarray, evals: np.ndarray, times: np.ndarray, area: float) -> np.ndarray:
    """HKS divided by its area-weighted mean: unit-free, mean 1 over the surface.

    Parameters
    ----------
    hks : (w, T) float
        From :func:`heat_kernel_signature`.
    evals : (k,) float
    times : (T,) float
    area : float
        Total surface area (sum of the mass matrix), unit^2.

    Returns
    -------
    hks_normalised : (w, T) float
        ``hks * area / heat_trace``; invariant to units and point count.
    """
    return np.asarray(hks, float) * (float(area) / heat_trace(evals, times))[None, :]
