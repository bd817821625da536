"""Small numeric helpers on response curves: peaks and band comparisons."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["peaks", "band_difference_db"]


def peaks(f_hz: Any, magnitude: Any, max_peaks: int = 3, min_prominence_db: float = 1.0,
          band: tuple[float, float] | None = None) -> list[tuple[float, float]]:
    """The most prominent local maxima of a magnitude curve.

    Parameters
    ----------
    f_hz, magnitude : array_like
        The curve (magnitude > 0).
    max_peaks : int
        How many to return: the highest maxima, then sorted by frequency.
    min_prominence_db : float
        Minimum prominence in dB (20·log10) for a maximum to count.
    band : (f_lo, f_hi), optional
        Only peaks inside this band [Hz].

    Returns
    -------
    list of (frequency [Hz], value)
        A maximum at the end of the grid is not a peak and is not returned.
    """
    from scipy.signal import find_peaks  # imported here: scipy.signal costs ~1 s to import

    f = np.asarray(f_hz, dtype=float)
    y = np.asarray(magnitude, dtype=float)
    db = 20 * np.log10(np.maximum(y, 1e-300))
    idx, _ = find_peaks(db, prominence=min_prominence_db)
    if band is not None:
        keep = (f[idx] >= band[0]) & (f[idx] <= band[1])
        idx = idx[keep]
    top = idx[np.argsort(y[idx])[::-1][:max_peaks]]
    return [(float(f[i]), float(y[i])) for i in sorted(top)]


def band_difference_db(f_hz: Any, a: Any, b: Any, band: tuple[float, float]) -> dict:
    """Compare two magnitude curves over a band: max and RMS of 20·log10(a/b) [dB]."""
    f = np.asarray(f_hz, dtype=float)
    sel = (f >= band[0]) & (f <= band[1])
    if not sel.any():
        raise ValueError(f"band {band} Hz holds no grid point; the grid spans "
                         f"{f.min():g}..{f.max():g} Hz.")
    d = 20 * np.log10(np.asarray(a)[sel] / np.asarray(b)[sel])
    return {"max_db": float(np.max(d)), "min_db": float(np.min(d)),
            "rms_db": float(np.sqrt(np.mean(d**2))),
            "peak_ratio": float(np.max(np.asarray(a)[sel]) / np.max(np.asarray(b)[sel]))}
