# Written by `wbc robot import` from g1_29dof_rev_1_0.urdf; check what is marked guessed
# (docs/robots.md says how each guess is made and what to edit). Source and licence
# (BSD-3-Clause, Unitree Robotics): LICENSE beside this file.
name: g1
model: g1.xml
base_body: pelvis  # the URDF's root link: the floating base
torso_body: torso_link  # guessed: the heaviest jointed branch above the base that is not a leg
torso_joints: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]
feet:  # guessed: the lowest jointed leaf link on each side (y > 0: left)
  left:
    body: left_ankle_roll_link
    sole_site: left_sole
    # contact points: the contact spheres, 0.170 x 0.060 m
    contact_sites: [left_contact_0, left_contact_1, left_contact_2, left_contact_3]
  right:
    body: right_ankle_roll_link
    sole_site: right_sole
    # contact points: the contact spheres, 0.170 x 0.060 m
    contact_sites: [right_contact_0, right_contact_1, right_contact_2, right_contact_3]
joint_groups:  # D of eq. (10) [N m s/rad]: the paper's values for CB, to tune
  legs:
    joints: [left_hip_pitch_joint, left_hip_roll_joint, left_hip_yaw_joint, left_knee_joint,
             left_ankle_pitch_joint, left_ankle_roll_joint, right_hip_pitch_joint,
             right_hip_roll_joint, right_hip_yaw_joint, right_knee_joint,
             right_ankle_pitch_joint, right_ankle_roll_joint]
    damping: 2.0
  torso:
    joints: [waist_yaw_joint, waist_roll_joint, waist_pitch_joint]
    damping: 8.0
effort_limits:  # [N m] the URDF's <limit effort>, the motors' ctrlrange
  left_hip_pitch_joint: 88.0
  left_hip_roll_joint: 139.0
  left_hip_yaw_joint: 88.0
  left_knee_joint: 139.0
  left_ankle_pitch_joint: 35.0
  left_ankle_roll_joint: 35.0
  right_hip_pitch_joint: 88.0
  right_hip_roll_joint: 139.0
  right_hip_yaw_joint: 88.0
  right_knee_joint: 139.0
  right_ankle_pitch_joint: 35.0
  right_ankle_roll_joint: 35.0
  waist_yaw_joint: 88.0
  waist_roll_joint: 35.0
  waist_pitch_joint: 35.0
nominal_stance:  # guessed: the soles as at the zero pose, the CoM as high as in the seed
  left_foot: [0.0, 0.119, 0.0]  # sole centre x, y [m], yaw [deg]
  right_foot: [0.0, -0.119, 0.0]
  com_height: 0.682  # [m] above the soles
stance_seed:  # guessed: knees bent 0.6 rad forward, soles flat [rad]
  left_hip_pitch_joint: -0.3
  left_knee_joint: 0.6
  left_ankle_pitch_joint: -0.3
  right_hip_pitch_joint: -0.3
  right_knee_joint: 0.6
  right_ankle_pitch_joint: -0.3
held_joints:  # [rad] held by the MJCF's position servos (--hold), zero clipped into range
  left_shoulder_pitch_joint: 0.0
  left_shoulder_roll_joint: 0.0
  left_shoulder_yaw_joint: 0.0
  left_elbow_joint: 0.0
  left_wrist_roll_joint: 0.0
  left_wrist_pitch_joint: 0.0
  left_wrist_yaw_joint: 0.0
  right_shoulder_pitch_joint: 0.0
  right_shoulder_roll_joint: 0.0
  right_shoulder_yaw_joint: 0.0
  right_elbow_joint: 0.0
  right_wrist_roll_joint: 0.0
  right_wrist_pitch_joint: 0.0
  right_wrist_yaw_joint: 0.0
