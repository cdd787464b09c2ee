"""A cheap synthetic recover/fail oracle with the signature of adapter.simulate (tests)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from wbc.sweep.adapter import Job


@dataclass(frozen=True)
class SyntheticOracle:
    """Recovered iff the impulse <= threshold(variant, direction); clean iff it is at
    most clean_share of the threshold (a recovered run that is not clean broke the slide's
    bound, `clean_failures`).

    threshold = base[variant] * (1 + 0.5 cos(direction)) [N s]; `holes` lists
    (variant, direction_deg, low, high) intervals that fail anyway (non-monotone).
    """

    base: dict[str, float] = field(default_factory=dict)
    default: float = 40.0
    holes: tuple[tuple[str, float, float, float], ...] = ()
    clean_share: float = 1.0

    @property
    def cache_tag(self) -> str:
        return (
            f"synthetic {sorted(self.base.items())} {self.default} {self.holes} {self.clean_share}"
        )

    def threshold(self, variant: str, direction_deg: float) -> float:
        scale = self.base.get(variant, self.default)
        return scale * (1.0 + 0.5 * math.cos(math.radians(direction_deg)))

    def __call__(self, job: Job) -> dict:
        ok = job.impulse <= self.threshold(job.variant, job.direction_deg)
        for variant, direction, low, high in self.holes:
            if (
                job.variant == variant
                and job.direction_deg == direction
                and low <= job.impulse <= high
            ):
                ok = False
        clean = ok and job.impulse <= self.clean_share * self.threshold(
            job.variant, job.direction_deg
        )
        broken = ["foot_slide"] if ok and not clean else []
        return {
            "recovered": ok,
            "clean": clean,
            "clean_failures": broken,
            "fallen": not ok,
            "steps": 0,
            "error": None,
        }
