"""Bisection of the largest recoverable impulse, one (variant, direction) at a time.

Assumption: recover/fail is monotone in the impulse (every impulse below a recovered one
recovers). Under it the sequence of probes depends only on the outcomes of the earlier
probes of the same (variant, direction), never on timing, worker count or backend.

Sequence: the upper bound; the lower bound (only if > 0; 0 is taken as recovered); then
midpoints of [largest recovered, smallest failing] until their gap is <= resolution; then
the optional monotonicity checks, evenly spaced below the largest recovered impulse.
Any failing impulse below a recovered one is reported as non-monotone evidence.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

DIGITS = 9
"""Probed impulses are rounded to this many decimals [N s] (stable cache keys)."""

RESOLUTION_FLOOR = 10.0 ** (1 - DIGITS)
"""Finest resolution a sweep may ask for [N s]: ten roundings of a probe. A gap between
the largest recovered and the first failing impulse wider than it has a rounded midpoint
strictly inside (a gap below two roundings would repeat a probe, for ever)."""


@dataclass
class Bisection:
    """The bisection state of one (variant, direction)."""

    lower: float
    upper: float
    resolution: float
    checks: int = 0
    runs: list[tuple[float, bool]] = field(default_factory=list)
    """(impulse [N s], recovered) in the order probed."""
    recovered: float | None = None
    """Largest recovered impulse so far (None: none yet, or the lower bound failed)."""
    failing: float | None = None
    """Smallest failing impulse so far."""
    _pending: list[float] = field(default_factory=list)
    _checks_planned: bool = False

    def __post_init__(self) -> None:
        self._pending = [round(self.upper, DIGITS)]
        if self.lower > 0.0:
            self._pending.append(round(self.lower, DIGITS))
        else:
            self.recovered = 0.0

    def next_impulse(self) -> float | None:
        """The next impulse to run, or None when done. Call `record` before asking again."""
        if self._pending:
            return self._pending[0]
        if self.failing is None or self.recovered is None:
            return None  # censored at a bound
        if self.failing - self.recovered > self.resolution:
            midpoint = round(0.5 * (self.recovered + self.failing), DIGITS)
            if self.recovered < midpoint < self.failing:
                return midpoint
            # Finer than the rounding (a resolution below RESOLUTION_FLOOR): the gap is
            # as narrow as the probes can be; go on to the checks.
        if not self._checks_planned:
            self._checks_planned = True
            top = self.recovered
            probed = {j for j, _ in self.runs}
            self._pending = [
                j
                for k in range(1, self.checks + 1)
                if (j := round(top * k / (self.checks + 1), DIGITS)) > 0.0 and j not in probed
            ]
            return self._pending[0] if self._pending else None
        return None

    def record(self, impulse: float, recovered: bool) -> None:
        """The outcome of the run at `impulse` (the one `next_impulse` returned)."""
        if self._pending and impulse == self._pending[0]:
            self._pending.pop(0)
            if impulse == round(self.upper, DIGITS) and recovered:
                self._pending = []  # envelope at least the upper bound: censored
            elif impulse == round(self.lower, DIGITS) and self.lower > 0.0 and not recovered:
                self._pending = []  # even the lower bound fails
        self.runs.append((impulse, recovered))
        if self._checks_planned:
            return  # a monotonicity check: evidence only, the bracket stays
        if recovered:
            if self.recovered is None or impulse > self.recovered:
                self.recovered = impulse
        elif self.failing is None or impulse < self.failing:
            self.failing = impulse

    @property
    def done(self) -> bool:
        return self.next_impulse() is None

    @property
    def non_monotone(self) -> list[tuple[float, float]]:
        """(failing, recovered) pairs with the failing impulse below the recovered one."""
        fails = sorted(j for j, ok in self.runs if not ok)
        oks = sorted(j for j, ok in self.runs if ok)
        return [(f, r) for f in fails for r in oks if f < r]

    @property
    def largest_recovered(self) -> float | None:
        """Largest recovered impulse of the bisection (monotone reading)."""
        return self.recovered

    @property
    def censored(self) -> str | None:
        """'upper': recovered at the upper bound; 'lower': failed at the lower bound."""
        if self.failing is None:
            return "upper"
        if self.largest_recovered is None:
            return "lower"
        return None


def smallest_probe(lower: float, upper: float, resolution: float, checks: int) -> float:
    """A lower bound on every positive impulse a bisection of these settings probes [N s].

    The bounds are probed as given; a midpoint of [recovered, failing] with a gap above
    `resolution` exceeds resolution / 2 (recovered >= 0); a monotonicity check is a
    fraction k / (checks + 1) of a recovered impulse, itself a bound or a midpoint.
    """
    least = min(resolution / 2.0, upper, lower if lower > 0.0 else math.inf)
    return round(least / (checks + 1), DIGITS)


def expected_runs(lower: float, upper: float, resolution: float, checks: int) -> int:
    """Runs of a bisection that neither bound ends early (for progress totals)."""
    width = upper - lower
    halvings = max(0, math.ceil(math.log2(width / resolution) - 1e-12)) if width > 0 else 0
    return 1 + (1 if lower > 0.0 else 0) + halvings + checks
