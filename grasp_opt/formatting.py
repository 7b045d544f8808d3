"""Numbers and angles for people: the text the commands print (never their JSON).

A solver's answer is known only as far as its certificate proves it: a residual within the
relative tolerance ``tol`` (:mod:`grasp_opt.certificate`, each residual divided by max(1, the
magnitude of the terms it compares)) leaves every component of the answer uncertain by about
``tol * max(1, |largest component|)`` in its own unit (N for forces, m/s and rad/s for a twist, W
for a power). :func:`resolution` is that amount and :func:`number` prints a value to it: the
digits below it are dropped and a value within it of zero prints as ``0`` (so ``5.56e-10 N`` of
solver noise beside ``3.27 N`` is ``0 N``, and no ``-0`` is ever printed). The JSON output keeps
every digit (it is for programs, which apply their own tolerances).

Angles are printed in one convention: directions counter-clockwise from +x in (-180°, 180°]
(radians in (-pi, pi]); a range runs counter-clockwise from its first angle to its second, so one
that crosses the -x direction reads e.g. ``161.57 .. -116.57 deg`` and says so (:func:`angle_range`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable

import numpy as np

__all__ = ["angle_range", "number", "numbers", "resolution", "significant", "wrap_angle"]


def resolution(tolerance: float, values: Iterable[float] | float) -> float:
    """The absolute uncertainty a certificate of relative ``tolerance`` leaves on ``values``
    (same unit as the values): ``tolerance * max(1, max |value|)``."""
    magnitudes = np.abs(np.asarray(values, dtype=float)).ravel()
    finite = magnitudes[np.isfinite(magnitudes)]
    largest = float(finite.max()) if finite.size else 0.0
    return float(tolerance) * max(1.0, largest)


def _trimmed(text: str) -> str:
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "0", "") else text


def number(value: float, step: float, digits: int | None = None) -> str:
    """``value`` to the decimal digit that ``step`` (an absolute uncertainty, :func:`resolution`)
    still resolves, trailing zeros dropped; ``0`` when ``|value| <= step``; never ``-0``.
    ``digits``: at most that many significant digits too (a summary or a figure label, where the
    digits the certificate supports would crowd the line)."""
    value = float(value)
    if not math.isfinite(value):
        return str(value)
    if not (math.isfinite(step) and step > 0):
        return significant(value, digits or 6)
    if abs(value) <= step:
        return "0"
    decimals = math.floor(-math.log10(step))
    if digits is not None:
        decimals = min(decimals, digits - 1 - math.floor(math.log10(abs(value))))
    return _trimmed(f"{value:.{max(0, decimals)}f}")


def numbers(values: Iterable[float], step: float, digits: int | None = None) -> str:
    """A vector, ``[a, b, c]``, each component by :func:`number` with the same ``step``."""
    return "[" + ", ".join(number(v, step, digits) for v in np.asarray(values, dtype=float).ravel()) + "]"


def significant(value: float, digits: int = 6, scale: float = 1.0) -> str:
    """``value`` to ``digits`` significant digits, for closed-form results with no certificate:
    only floating-point rounding (below 1e-12 of ``max(1, |scale|)``) is read as zero; never ``-0``."""
    value = float(value)
    if not math.isfinite(value):
        return str(value)
    if abs(value) <= 1e-12 * max(1.0, abs(float(scale))):
        return "0"
    text = f"{value:.{digits}g}"
    return "0" if text in ("-0", "0") else text


def wrap_angle(angle: float) -> float:
    """``angle`` (rad) in (-pi, pi]."""
    wrapped = math.remainder(float(angle), 2 * math.pi)  # in [-pi, pi]
    return math.pi if wrapped <= -math.pi else wrapped + 0.0


def angle_range(lo: float, hi: float | None = None, decimals: int = 4) -> str:
    """An angle (``hi`` None) or a counter-clockwise range from ``lo`` to ``hi`` (rad, ``hi >= lo``
    on the unwrapped line), both ends in (-pi, pi], in rad and degrees:
    ``angle 0.4049 .. 0.5442 rad (23.20 .. 31.18 deg)``. A range through -x (±180°) ends on a
    smaller angle than it starts and says ``through 180 deg``."""
    a = wrap_angle(lo)
    if hi is None:
        return f"angle {_fixed(a, decimals)} rad ({_fixed(math.degrees(a), 2)} deg)"
    if float(hi) - float(lo) >= 2 * math.pi - 1e-12:
        return f"angle {_fixed(a, decimals)} .. {_fixed(a, decimals)} rad (all directions)"
    b = wrap_angle(hi)
    note = ", through 180 deg" if float(hi) > float(lo) and b < a else ""
    return (f"angle {_fixed(a, decimals)} .. {_fixed(b, decimals)} rad "
            f"({_fixed(math.degrees(a), 2)} .. {_fixed(math.degrees(b), 2)} deg{note})")


def _fixed(value: float, decimals: int) -> str:
    text = f"{value:.{decimals}f}"
    return text[1:] if text.startswith("-") and not text.strip("-0.") else text  # no -0.0000
