"""What configures the QP distribution: its blocks' parameters, the cost weights, the
solver. Frozen and checked at construction (each block checks its own arguments)."""

from __future__ import annotations

from dataclasses import dataclass, field

from wbc.distribution.blocks.base import Block
from wbc.distribution.blocks.cop import SoleCop, SupportCop
from wbc.distribution.blocks.limits import EffortLimits, FrictionPyramid, Unilateral
from wbc.distribution.blocks.tracking import TrackingMode, WrenchTracking, check_weight

# The solvers reached without qpsolvers (wbc/distribution/solvers.py).
DAQP_DIRECT, PROXSUITE = "daqp_direct", "proxsuite"


@dataclass(frozen=True)
class QPWeights:
    """Cost weights, only their ratios matter: the tracking's w_F [1/N^2], w_m
    [1/(N m)^2] and eps (blocks.tracking), the linear penalties of relaxing f_min [1/N]
    and an effort limit [1/(N m)], the quadratic one of every slack (blocks.limits)."""

    force: tuple[float, float, float] = (1.0, 1.0, 1.0)
    moment: float = 1.0
    regularisation: float = 1e-4
    fmin_slack: float = 1e3
    torque_slack: float = 1e4
    slack_quadratic: float = 1.0

    def __post_init__(self) -> None:
        self.tracking(TrackingMode.COST)  # checks the tracking's weights
        for name in ("fmin_slack", "torque_slack", "slack_quadratic"):
            check_weight(name, getattr(self, name), name == "slack_quadratic")

    def tracking(self, mode: TrackingMode) -> WrenchTracking:
        return WrenchTracking(mode, self.force, self.moment, self.regularisation)


@dataclass(frozen=True)
class ContactConstraints:
    """The hard constraints (the default blocks' parameters): f_min [N] on each normal
    force, the friction pyramid's faces and share of the floor's mu, and how far inside
    the support polygon the total CoP stays, inside its sole each foot's [m]."""

    f_min: float = 0.0
    n_faces: int = 4
    friction_share: float = 1.0
    cop_margin: float = 0.01
    sole_margin: float = 0.005

    def __post_init__(self) -> None:
        self.blocks(QPWeights())  # each block checks its arguments

    def blocks(self, weights: QPWeights) -> tuple[Block, ...]:
        """f_min, the CoPs, the pyramid and the effort limits, in the QP's order."""
        return (
            Unilateral(self.f_min, (weights.fmin_slack, weights.slack_quadratic)),
            SupportCop(self.cop_margin, self.sole_margin),
            SoleCop(self.sole_margin),
            FrictionPyramid(self.n_faces, self.friction_share),
            EffortLimits((weights.torque_slack, weights.slack_quadratic)),
        )


@dataclass(frozen=True)
class QPSettings:
    """Everything that configures the QP distribution: the solver (:func:`available_solvers`),
    the tracking mode, the default blocks' parameters and the weights, `extra_blocks` stacked
    after those, the iterative solvers' tolerance (eps_abs [N, N m]; 1e-9 is near round-off on
    gradients of ~1e3), iteration limits (the inner one proxsuite's), post-check residual_tol."""

    solver: str = DAQP_DIRECT
    mode: TrackingMode = TrackingMode.COST
    constraints: ContactConstraints = field(default_factory=ContactConstraints)
    weights: QPWeights = field(default_factory=QPWeights)
    extra_blocks: tuple[Block, ...] = ()
    eps_abs: float = 1e-8
    max_iter: int = 100
    max_iter_in: int = 50
    residual_tol: float = 1e-6

    def __post_init__(self) -> None:
        if not (self.eps_abs > 0.0 and self.residual_tol > 0.0):
            raise ValueError("eps_abs and residual_tol must be > 0")
        if not (isinstance(self.max_iter, int) and self.max_iter >= 1):
            raise ValueError(f"max_iter must be an integer >= 1, got {self.max_iter!r}")
        if not all(isinstance(b, Block) for b in self.extra_blocks):
            raise ValueError(f"extra_blocks must be Block instances, got {self.extra_blocks!r}")
        names = [b.name for b in self.blocks()]
        if len(set(names)) != len(names):
            raise ValueError(f"block names must be unique, got {names}")

    def blocks(self) -> tuple[Block, ...]:
        """The QP's blocks, in the order of their variables and rows."""
        tracking = self.weights.tracking(self.mode)
        return (tracking, *self.constraints.blocks(self.weights), *self.extra_blocks)
