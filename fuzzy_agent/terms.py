r"""Trapezoidal membership functions, equation (1) of Gu & Hu (2002).

A fuzzy set is a trapezoid given by the quadruple :math:`(a, b, c, d)` with
:math:`a \le b \le c \le d`:

.. math::

    \mu(s) = \begin{cases}
        \max\left(0, \dfrac{d - s}{d - c}\right) & s > c \\
        \max\left(0, \dfrac{s - a}{b - a}\right) & s < b \\
        1 & b \le s \le c
    \end{cases}

It is a triangle when :math:`b = c`. A vertical edge (:math:`a = b` or
:math:`c = d`) is allowed: the set is then 0 strictly outside :math:`[a, d]`
and 1 on :math:`[b, c]`. Shoulders (a set that stays at 1 beyond the end of an
input's range) come from the input variable, which clamps every input into
its range before evaluating its sets (see :mod:`fuzzy_agent.variables`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]


def check_quadruple(a: float, b: float, c: float, d: float, *, where: str = "quadruple") -> None:
    r"""Raise if ``(a, b, c, d)`` is not a finite, ordered trapezoid.

    Args:
        a: Left foot.
        b: Left shoulder (start of the core).
        c: Right shoulder (end of the core).
        d: Right foot.
        where: Name used in the error message (e.g. ``"theta.Left"``).

    Raises:
        ValueError: If a value is not finite or :math:`a \le b \le c \le d` fails.
    """
    values = (a, b, c, d)
    if not all(math.isfinite(v) for v in values):
        raise ValueError(f"{where}: quadruple {values} must be finite numbers")
    if not a <= b <= c <= d:
        raise ValueError(f"{where}: quadruple {values} must satisfy a <= b <= c <= d")


def trapezoid(x: ArrayLike, a: ArrayLike, b: ArrayLike, c: ArrayLike, d: ArrayLike) -> FloatArray:
    """Evaluate equation (1), vectorised with numpy broadcasting.

    ``x`` and the four vertices broadcast against each other, so
    ``trapezoid(x[:, None], *quads.T)`` gives all sets of a variable at once,
    shape ``(n, l)``. No clamping is done here; vertices are not validated.

    Args:
        x: Input value(s).
        a: Left foot(s).
        b: Left shoulder(s).
        c: Right shoulder(s).
        d: Right foot(s).

    Returns:
        Membership degrees in :math:`[0, 1]`, float64, broadcast shape.
    """
    x, a, b, c, d = (np.asarray(v, dtype=np.float64) for v in (x, a, b, c, d))
    # A vertical edge has no slope: any positive denominator gives 0 beyond it.
    rise = np.where(b > a, b - a, 1.0)
    fall = np.where(d > c, d - c, 1.0)
    mu = np.where(x > c, (d - x) / fall, np.where(x < b, (x - a) / rise, 1.0))
    return np.maximum(mu, 0.0)


@dataclass(frozen=True)
class Trapezoid:
    """One trapezoidal fuzzy set :math:`(a, b, c, d)`, a triangle when ``b == c``.

    Attributes:
        a: Left foot.
        b: Left shoulder.
        c: Right shoulder.
        d: Right foot.
    """

    a: float
    b: float
    c: float
    d: float

    def __post_init__(self) -> None:
        check_quadruple(self.a, self.b, self.c, self.d, where="Trapezoid")

    @property
    def is_triangle(self) -> bool:
        """Whether the core is a single point (``b == c``)."""
        return self.b == self.c

    def membership(self, x: ArrayLike) -> FloatArray:
        """Membership degree(s) of ``x`` by equation (1).

        Args:
            x: Scalar or array of inputs (not clamped).

        Returns:
            Array of the shape of ``x``.
        """
        return trapezoid(x, self.a, self.b, self.c, self.d)
