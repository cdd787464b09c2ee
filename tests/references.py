"""Plain numpy references of what the compiled tick computes, for the kernel tests.

Each function states one piece of the paper's controller the obvious way: pinocchio's own
frame calls instead of the tick's in-kernel kinematics, matrix algebra instead of loops,
the pseudo-inverse of eq. (14) instead of its centroid form, half-plane clipping for the
shrunk polygon. They are slow and independent of tasks/ and of the kernels they check.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
GRAVITY = 9.81


def hull(points_xy: np.ndarray, tolerance: float = 1e-12) -> np.ndarray:
    """Convex hull vertices (m, 2), counter-clockwise (Andrew's monotone chain)."""
    pts = sorted({(round(x, 15), round(y, 15)) for x, y in np.asarray(points_xy)[:, :2]})
    if len(pts) <= 2:
        return np.array(pts)

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    chain = []
    for sequence in (pts, pts[::-1]):
        part: list = []
        for p in sequence:
            while len(part) >= 2 and cross(part[-2], part[-1], p) <= tolerance:
                part.pop()
            part.append(p)
        chain += part[:-1]
    return np.array(chain)


def shrunk(vertices: np.ndarray, margin: float) -> np.ndarray:
    """The convex polygon shrunk by `margin`: every edge's half-plane moved inward, then
    intersected (clipping); (0, 2) when empty."""
    m = len(vertices)
    ring = vertices.copy()
    for i in range(m):
        a, b = vertices[i], vertices[(i + 1) % m]
        edge = b - a
        normal = np.array([edge[1], -edge[0]]) / np.hypot(*edge)  # outward
        offset = normal @ a - margin
        out = []
        for j in range(len(ring)):
            p, q = ring[j], ring[(j + 1) % len(ring)]
            sp, sq = normal @ p - offset, normal @ q - offset
            if sp <= 0:
                out.append(p)
            if sp * sq < 0:
                out.append(p + (q - p) * sp / (sp - sq))
        ring = np.array(out).reshape(-1, 2)
        if not len(ring):
            break
    return ring


def nearest_on_boundary(ring: np.ndarray, p: np.ndarray) -> np.ndarray:
    """The point of the closed polyline `ring` (or segment, or point) nearest p."""
    if len(ring) == 1:
        return ring[0].copy()
    best, point = np.inf, p
    for i in range(len(ring) if len(ring) > 2 else 1):
        a, b = ring[i], ring[(i + 1) % len(ring)]
        length2 = (b - a) @ (b - a)
        t = 0.0 if length2 == 0.0 else np.clip((p - a) @ (b - a) / length2, 0.0, 1.0)
        q = a + t * (b - a)
        if np.sum((p - q) ** 2) < best:
            best, point = np.sum((p - q) ** 2), q
    return point


def inside(ring: np.ndarray, p: np.ndarray) -> bool:
    """p inside the counter-clockwise convex polygon `ring` (m >= 3)."""
    for i in range(len(ring)):
        a, b = ring[i], ring[(i + 1) % len(ring)]
        if (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) < -1e-15:
            return False
    return True


def project_polygon(points_xy: np.ndarray, p: np.ndarray, margin: float) -> np.ndarray:
    """The nearest point to p in the hull of the points shrunk by `margin` (the hull
    itself if the margin empties it; a degenerate hull's segment or point)."""
    vertices = hull(points_xy)
    if len(vertices) < 3:
        return nearest_on_boundary(vertices, p)
    ring = shrunk(vertices, margin)
    if len(ring) < 3:
        ring = vertices
    return p.copy() if inside(ring, p) else nearest_on_boundary(ring, p)


def eq14_weights(points_xy: np.ndarray, cop: np.ndarray) -> np.ndarray:
    """Eq. (14)'s normal forces per unit f_zP: A_z^# [x_P, y_P, 1], by the pseudo-inverse."""
    a_z = np.vstack([points_xy[:, 0], points_xy[:, 1], np.ones(len(points_xy))])
    return np.linalg.pinv(a_z) @ np.array([cop[0], cop[1], 1.0])


def project_closed_form(points_xy: np.ndarray, p: np.ndarray) -> np.ndarray:
    """p moved towards the points' centroid until eq. (14) pulls at no point."""
    centroid = points_xy.mean(axis=0)
    w0, w1 = eq14_weights(points_xy, centroid), eq14_weights(points_xy, p)
    pulling = w1 < 0.0
    if not pulling.any():
        return p.copy()
    s = np.min(w0[pulling] / (w0[pulling] - w1[pulling]))
    return centroid + min(s, 1.0) * (p - centroid)


def project_cop(points_xy, p, closed_form: bool, margin: float) -> np.ndarray:
    """The CoP region's projection (tasks/cop_region.py), by the references above."""
    if closed_form:
        return project_closed_form(points_xy, p)
    return project_polygon(points_xy, p, margin)


def frame_jacobian(robot, frame: int) -> np.ndarray:
    """(6, nv) pinocchio's world-aligned frame Jacobian (after a pass)."""
    return pin.getFrameJacobian(robot.model, robot.data, frame, LWA)


def contact_kinematics(robot, q: np.ndarray, v: np.ndarray):
    """Every contact point (K, 3), J_S (3 K, nv) = J_point - J_C, the soles (F, 3), the CoM
    and its velocity, by pinocchio's per-frame calls."""
    model, data = robot.model, robot.data
    pin.computeJointJacobians(model, data, q)
    pin.updateFramePlacements(model, data)
    jcom = pin.jacobianCenterOfMass(model, data, q, False)
    frames = [f for foot in robot.contact_frames for f in foot]
    points = np.array([data.oMf[f].translation for f in frames])
    jacobian = np.vstack([frame_jacobian(robot, f)[:3] - jcom for f in frames])
    soles = np.array([data.oMf[f].translation for f in robot.sole_frames])
    return points, jacobian, soles, data.com[0].copy(), jcom @ v


def assert_contact_kinematics(buffers, robot, q: np.ndarray, v: np.ndarray):
    """The tick's buffers (points, J_S, soles, CoM, its velocity) equal `contact_kinematics`
    at (q, v) to 1e-12; returns that reference."""
    reference = contact_kinematics(robot, q, v)
    for name, expected in zip(
        ("points", "contact_jacobian", "soles", "com", "com_vel"), reference, strict=True
    ):
        np.testing.assert_allclose(buffers[name], expected, atol=1e-12, err_msg=name)
    return reference


def balance_law(com, com_vel, com_des, mass, kp, kd, points_xy, closed_form, margin, rate=0.0):
    """Eqs. (17)-(19), the CoP limited to its region and the force line through the CoM; the
    target moving up at `rate` [m/s] (the crouch's)."""
    f_u = -kp * (com - com_des) - kd * (com_vel - np.array([0.0, 0.0, rate]))  # (17)
    f_z = mass * GRAVITY + f_u[2]
    cop = com[:2] - com[2] * f_u[:2] / f_z  # (19), z_P = -z_C
    limited = project_cop(points_xy, cop, closed_form, margin)
    gaf = np.array([*f_u[:2], f_z])
    if np.any(limited != cop):
        gaf[:2] = (com[:2] - limited) * f_z / com[2]  # (18) inverted
    return f_u, gaf, cop, limited


def upright(heading: float) -> np.ndarray:
    c, s = np.cos(heading), np.sin(heading)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def attitude_torques(robot, v, heading, kp, kd, added=None) -> np.ndarray:
    """Torso joint torques J_torso^T (added - kp log(R R_des^T) - kd omega) (Section
    III-A)."""
    rotation = robot.data.oMf[robot.torso_frame].rotation
    angular = frame_jacobian(robot, robot.torso_frame)[3:]
    moment = -kp * pin.log3(rotation @ upright(heading).T) - kd * angular @ v
    if added is not None:
        moment += added
    torso_v = robot.actuated_v[robot.torso_joint_rows]
    return angular[:, torso_v].T @ moment


def posture_moments(robot, v, heading, gains) -> tuple[np.ndarray, np.ndarray]:
    """The posture objective's world moments on the pelvis (Q_p + Q_t) and on the torso
    (Q_t), Q = -K theta - C theta' on the heading frame's attitudes of (pelvis, torso)."""
    frames = (robot.base_frame, robot.torso_frame)
    desired = upright(heading)
    theta = np.array([pin.log3(robot.data.oMf[f].rotation @ desired.T) for f in frames])
    rates = np.array([frame_jacobian(robot, f)[3:] @ v for f in frames])
    theta, rates = theta @ desired, rates @ desired  # heading frame, rows per body
    force = -gains.stiffness @ theta.T.ravel() - gains.damping @ rates.T.ravel()
    on_pelvis, on_torso = force[0::2], force[1::2]  # per axis
    return desired @ (on_pelvis + on_torso), desired @ on_torso


def swing_pd(robot, q, v, foot: int, target, gains) -> np.ndarray:
    """The swing leg's PD torques J_leg^T [force; moment] (plain) or J_leg^T Lambda a
    (inertia-shaped, Lambda with the capped apparent mass), before gravity and saturation."""
    data = robot.data
    frame = robot.sole_frames[foot]
    jacobian = frame_jacobian(robot, frame)
    leg_v = robot.actuated_v[robot.leg_rows[foot]]
    twist = jacobian @ v
    e_pos = target.position - data.oMf[frame].translation
    e_vel = target.velocity - twist[:3]
    rot_error = pin.log3(data.oMf[frame].rotation @ target.rotation.T)
    j_leg = jacobian[:, leg_v]
    if gains.frequency is None:
        force = gains.kp * e_pos + gains.kd * e_vel
        moment = -gains.kp_rot * rot_error - gains.kd_rot * twist[3:]
        return j_leg.T @ np.concatenate([force, moment])
    w, z = gains.frequency, gains.damping_ratio
    acc = np.concatenate(
        [
            target.acceleration + w * w * e_pos + 2 * z * w * e_vel,
            -w * w * rot_error - 2 * z * w * twist[3:],
        ]
    )
    mass = pin.crba(robot.model, robot.model.createData(), q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    leg_mass = mass[np.ix_(leg_v, leg_v)]
    cap = np.diag(np.r_[np.full(3, 1 / gains.max_mass), np.full(3, 1 / (0.01 * gains.max_mass))])
    inertia = np.linalg.inv(j_leg @ np.linalg.solve(leg_mass, j_leg.T) + cap)
    return j_leg.T @ inertia @ acc


def pelvis_yaw_hold(robot, v, heading: float, kp: float, kd: float) -> np.ndarray:
    """The single-support hold's world moment (0, 0, -kp yaw error - kd yaw rate)."""
    rotation = robot.data.oMf[robot.base_frame].rotation
    yaw_error = pin.log3(rotation @ upright(heading).T)[2]
    return np.array([0.0, 0.0, -kp * yaw_error - kd * (rotation @ v[3:6])[2]])


def pelvis_couple(robot, weights, moment) -> np.ndarray:
    """(n_a,) the supporting legs' torques -J_fl^T J_fb^-T [0, R^T w_f m] that put the
    world couple m on the pelvis, foot f's share w_f (weights, (F,))."""
    rotation = robot.data.oMf[robot.base_frame].rotation
    out = np.zeros(len(robot.actuated_v))
    for foot, weight in enumerate(weights):
        if weight == 0.0:
            continue
        jacobian = frame_jacobian(robot, robot.sole_frames[foot])
        wrench = np.concatenate([np.zeros(3), rotation.T @ (weight * moment)])
        leg_v = robot.actuated_v[robot.leg_rows[foot]]
        out[robot.leg_rows[foot]] = -jacobian[:, leg_v].T @ np.linalg.solve(
            jacobian[:, :6].T, wrench
        )
    return out


def stop_torques(robot, q, v, feet, gains, zone: float) -> np.ndarray:
    """The posture objective's hold of the supporting legs' joints off their stops: each
    joint of a leg in `feet` within `zone` [rad] of an end of its range, K (zone - gap)
    back into it and -D q' on the approach (gains (n_a, 2), (K, D))."""
    out = np.zeros(len(robot.actuated_v))
    for foot in feet:
        for a in robot.leg_rows[foot]:
            q_a, v_a = q[robot.actuated_q[a]], v[robot.actuated_v[a]]
            below, above = q_a - robot.lower_limit[a], robot.upper_limit[a] - q_a
            stiffness, damping = gains[a]
            if below < zone and below <= above:
                out[a] = stiffness * (zone - below) - (damping * v_a if v_a < 0.0 else 0.0)
            elif above < zone:
                out[a] = -stiffness * (zone - above) - (damping * v_a if v_a > 0.0 else 0.0)
    return out


def pelvis_hold(robot, q, v, heading, gains, stop_gains) -> np.ndarray:
    """At the CoP limit, the torso joints' hold of the pelvis: J_torso^T (-Q_pelvis) (x, y),
    each joint's torque kept where it can still stop inside its range, braking at
    a = tau / (2 I), the rate bound sqrt(2 a d) (d the gap to its end less 2 deg) reached
    within h = sqrt(2 deg / (2 a)), at most tau / 2 but a lagging brake, I = D^2 / (4 K)
    of its stop's gains."""
    on_pelvis, on_torso = posture_moments(robot, v, heading, gains)
    wanted = attitude_torques(robot, v, heading, 0.0, 0.0, (on_torso - on_pelvis) * [1, 1, 0])
    margin = np.radians(2.0)
    out = np.zeros(len(robot.torso_joint_rows))
    for n, a in enumerate(robot.torso_joint_rows):
        stiffness, damping = stop_gains[a]
        inertia, effort = damping**2 / (4.0 * stiffness), robot.effort_limit[a]
        brake = 0.5 * effort / inertia
        horizon = np.sqrt(margin / (2.0 * brake))
        q_a, v_a = q[robot.actuated_q[a]], v[robot.actuated_v[a]]
        up, down = robot.upper_limit[a] - margin - q_a, q_a - robot.lower_limit[a] - margin
        fastest = np.sqrt(2.0 * brake * up) if up > 0 else up / horizon
        slowest = -np.sqrt(2.0 * brake * down) if down > 0 else -down / horizon
        low, high = inertia * (slowest - v_a) / horizon, inertia * (fastest - v_a) / horizon
        if high < -effort / 2:
            low = high = max(high, -effort)
        elif low > effort / 2:
            low = high = min(low, effort)
        else:
            low, high = max(low, -effort / 2), min(high, effort / 2)
        out[n] = min(max(wanted[n], low), high)
    return out
