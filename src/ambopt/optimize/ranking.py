"""What a search ranks by: objectives and constraint violations rounded to a stated number
of significant digits, so that round-off does not choose its path.

A genetic search compares designs by their objectives and constraint violations: domination,
crowding distances, tournaments.  Two designs whose values differ only in round-off (or
tie exactly, as designs that share the geometry share the actuator mass) are then ordered
by round-off, and round-off depends on the BLAS kernel, the processor and the library
versions.  One swapped pair changes the survivors, every later generation follows another
path, and the same seed gives another front on another machine.

``round_significant`` rounds each value to ``digits`` significant decimal digits before the
search sees it; the store keeps the full values.  The rounding is decimal and correctly
rounded (Python's float formatting, David Gay's algorithm), so it is the same on every
platform; it keeps signs, zeros, infinities and NaN, and so feasibility (a violation > 0
stays > 0).

The digits (``[algorithm] rank_digits``, default 6): far above round-off and far below a
difference an engineer acts on.  The objectives and violations of the shipped studies
differ between two OpenBLAS kernels by at most 3e-7 relative (an amplification factor from
the eigenvalues of a stiff closed loop) and typically by 1e-11 to 1e-9
(docs/optimization.md, "Reproducibility"); six digits resolve 1e-6 to 1e-5 relative: a
gram of a 1 kg actuator, a milliwatt of a watt of loss, a picometre of a micrometre of
vibration.  The guarantee is statistical, and docs/optimization.md states its limit: a value
whose round-off straddles a rounding boundary still rounds two ways, with a probability of
about 2 δ / q for a relative round-off δ and a relative quantum q (10⁻⁵ to 10⁻⁶ at six
digits).  ``rank_digits = 17`` keeps every double as it is (the search of ambopt 0.x before
this setting).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["DEFAULT_DIGITS", "round_significant"]

#: significant digits of the values a search ranks by (``[algorithm] rank_digits``)
DEFAULT_DIGITS = 6


def round_significant(values: ArrayLike, digits: int) -> NDArray[np.float64]:
    """Round every value to ``digits`` significant decimal digits.

    Parameters
    ----------
    values : array_like
        Values of any shape and unit (the rounding is relative).
    digits : int
        Significant digits, 1 to 17; 17 returns every double unchanged.

    Returns
    -------
    ndarray
        The rounded values (float64, the input's shape); NaN, ±inf and 0 as given.
    """
    a = np.asarray(values, dtype=float)
    d = int(digits)
    if not 1 <= d <= 17:
        raise ValueError(f"digits must be 1 to 17, got {digits}")
    if d == 17 or a.size == 0:
        return a.copy()
    fmt = f"{{:.{d - 1}e}}"
    flat = [float(fmt.format(v)) if math.isfinite(v) else v for v in a.ravel().tolist()]
    return np.array(flat, dtype=float).reshape(a.shape)
