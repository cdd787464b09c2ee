name: cb_biped
model: cb.xml                 # path relative to this file
base_body: pelvis
torso_body: torso             # body held upright by the superimposed attitude PD
torso_joints: [torso_yaw, torso_roll, torso_pitch]
feet:
  left:
    body: left_foot
    sole_site: left_sole
    contact_sites: [left_toe_outer, left_toe_inner, left_heel_inner, left_heel_outer]
  right:
    body: right_foot
    sole_site: right_sole
    contact_sites: [right_toe_outer, right_toe_inner, right_heel_inner, right_heel_outer]
joint_groups:                 # damping of eq. (10), D [N m s/rad]
  legs:
    joints: [left_hip_yaw, left_hip_roll, left_hip_pitch, left_knee, left_ankle_pitch,
             left_ankle_roll, right_hip_yaw, right_hip_roll, right_hip_pitch, right_knee,
             right_ankle_pitch, right_ankle_roll]
    damping: 2.0
  torso:
    joints: [torso_yaw, torso_roll, torso_pitch]
    damping: 8.0
effort_limits:                # [N m], equal to the actuators' ctrlrange
  torso_yaw: 200.0
  torso_roll: 200.0
  torso_pitch: 200.0
  left_hip_yaw: 150.0
  left_hip_roll: 250.0
  left_hip_pitch: 250.0
  left_knee: 300.0
  left_ankle_pitch: 200.0
  left_ankle_roll: 150.0
  right_hip_yaw: 150.0
  right_hip_roll: 250.0
  right_hip_pitch: 250.0
  right_knee: 300.0
  right_ankle_pitch: 200.0
  right_ankle_roll: 150.0
sizes:                        # robot-sized numbers (derived when left out: docs/robots.md)
  trunk_kp: 2000.0            # [N m/rad] single support: torso joints held (derived 2000)
  trunk_kd: 150.0             # [N m s/rad] (derived 151.6)
  pelvis_kp: 150.0            # [N m/rad] single support: pelvis yaw hold (derived 152.1)
  pelvis_kd: 20.0             # [N m s/rad] (derived 22.8)
  min_lateral_gap: 0.2        # [m] least lateral distance of the soles (derived 0.198)
  max_step_from_com: 0.4      # [m] touchdown from the predicted CoM (derived 0.448)
  max_reach: 0.8              # [m] largest distance of the soles (derived 0.896)
  f_min: 10.0                 # [N] QP's least normal force per point (derived 10.26)
nominal_stance:
  left_foot: [0.0, 0.09, 0.0]   # sole centre x, y [m], yaw [deg], world
  right_foot: [0.0, -0.09, 0.0]
  com_height: 0.85            # [m]
stance_seed:                  # [rad] where the stance IK starts: knees bent forward
  left_hip_pitch: -0.4
  left_knee: 0.8
  left_ankle_pitch: -0.4
  right_hip_pitch: -0.4
  right_knee: 0.8
  right_ankle_pitch: -0.4
