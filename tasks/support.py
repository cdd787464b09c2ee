"""Support layouts: what differs between the phases of a tick (tasks/tick.py), as data:
which feet support (their contact points, the support centre that is the origin of
Sigma_W, Section III-A), which columns of J_S the distribution may not use (the swing leg
is not part of the supporting chain, eq. 16), and which foot swings (its PD, III-B).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from tasks.stepping import Phase
from wbc.model.robot_model import RobotModel


class SupportLayout(NamedTuple):
    """One support configuration of the robot.

    Attributes:
        index: its row in the tick's layout tables.
        supporting: names of the supporting feet, in config order.
        phase: the stepping phase it belongs to (a released foot: still double support).
        feet: (F_s,) indices of the supporting feet.
        points: (k,) rows of every contact point (config order) that support.
        foot_of_point: (k,) index into `supporting` of each point's foot.
        centre_weights: (F,) 1 / F_s on the supporting feet: the support centre is
            centre_weights @ soles.
        zero_v: (nv,) bool, the coordinates whose J_S columns are zeroed (the swing leg's).
        swing: index of the swinging foot, -1 if none swings.
        stance: index of the one supporting foot while another swings, else -1.
    """

    index: int
    supporting: tuple[str, ...]
    phase: Phase
    feet: np.ndarray
    points: np.ndarray
    foot_of_point: np.ndarray
    centre_weights: np.ndarray
    zero_v: np.ndarray
    swing: int
    stance: int


def support_layouts(robot: RobotModel, stepping: bool) -> tuple[SupportLayout, ...]:
    """Every layout a controller's ticks can use: all feet first; with stepping (a biped),
    then each foot kept while the other is released, then each foot standing while the
    other swings (LEFT_SUPPORT: the first foot stands)."""
    names = robot.foot_names
    cases: list[tuple[tuple[int, ...], Phase, int]] = [
        (tuple(range(len(names))), Phase.DOUBLE_SUPPORT, -1)
    ]
    if stepping:
        cases += [((0,), Phase.DOUBLE_SUPPORT, -1), ((1,), Phase.DOUBLE_SUPPORT, -1)]
        cases += [((0,), Phase.LEFT_SUPPORT, 1), ((1,), Phase.RIGHT_SUPPORT, 0)]
    layouts = []
    for index, (feet, phase, swing) in enumerate(cases):
        supporting = tuple(names[f] for f in feet)
        rows = robot.support_rows(supporting)
        zero_v = np.zeros(robot.nv, dtype=np.bool_)
        if swing >= 0:
            zero_v[robot.actuated_v[robot.leg_rows[swing]]] = True
        layouts.append(
            SupportLayout(
                index=index,
                supporting=supporting,
                phase=phase,
                feet=np.array(feet, dtype=np.int64),
                points=rows.points.astype(np.int64),
                foot_of_point=rows.foot_of_point.copy(),  # writable, as the QP binds it
                centre_weights=rows.centre_weights,
                zero_v=zero_v,
                swing=swing,
                stance=feet[0] if swing >= 0 else -1,
            )
        )
    return tuple(layouts)
