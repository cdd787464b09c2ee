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
