<!--
  CB-like biped: the SARCOS CB humanoid without arms and head, 93 kg, 21 DOF
  (free-floating pelvis, 3-DOF torso, two 6-DOF legs).

  Frames and signs (all hinge axes are body-frame axes; x forward, y left, z up):
    * Positive rotation about +y moves a downward-pointing link backwards, so
      hip_pitch < 0 is flexion (thigh forward), knee > 0 is flexion (shank back),
      ankle_pitch > 0 is plantarflexion (toes down), torso_pitch > 0 leans forward.
    * Positive rotation about +x moves a downward-pointing link to +y, so hip_roll > 0
      is abduction for the left leg and adduction for the right leg. The hip-roll
      ranges are therefore mirrored: left [-30, +45] deg, right [-45, +30] deg
      (45 deg abduction, 30 deg adduction on both sides).
  The three hip axes meet at the hip joint centre, the two ankle axes at the ankle joint
  centre (zero-length links between them). With all joints at zero and the pelvis origin
  at z = 0.82 the legs are straight and the soles lie flat on z = 0:
  0.82 = thigh 0.37 + shank 0.37 + ankle height 0.08.

  Every body has an explicit <inertial>; geoms carry no mass (inertiafromgeom="false").
  Angles are in radians (degrees in the comments). No damping or friction loss: the
  controller applies joint damping itself. The floor is added by the plant.
  Integrator semi-implicit Euler: nothing here depends on velocity (no joint damping or
  friction loss, motors without velocity gain), so implicitfast's (M - h D) would be M and
  take the same step, at the cost of a derivative pass and a factorisation. MuJoCo's Euler
  still integrates joint damping implicitly (eulerdamp) should a model add it; actuators
  with velocity gains would want implicitfast. Island discovery and the mid-phase are off:
  the robot and the floor form one constraint island, and a dozen primitive geoms need no
  bounding-volume hierarchy, so both are work that changes no contact (docs/plant.md).
  Keyframe "stand": the nominal double-support stance of robot.yaml (soles flat at
  y = +-0.09 on z = 0, pelvis and torso upright, knees bent 42.7 deg, CoM at
  (0, 0, 0.85) over the sole centres). Free-joint quaternion in MuJoCo order (w, x, y, z).
-->
<mujoco model="cb_biped">
  <compiler angle="radian" inertiafromgeom="false"/>
  <option timestep="0.001" integrator="Euler">
    <flag island="disable" midphase="disable"/>
  </option>

  <default>
    <geom friction="1 0.005 0.0001" rgba="0.7 0.7 0.75 1"/>
    <site size="0.01" rgba="1 0.2 0.2 1"/>
  </default>

  <worldbody>
    <!-- Pelvis origin at the height of the hip joint centres. -->
    <body name="pelvis" pos="0 0 0.82">
      <freejoint name="root"/>
      <inertial pos="0 0 0.04" mass="15" diaginertia="0.14 0.08 0.16"/>
      <geom name="pelvis_col" type="capsule" fromto="0 -0.09 0.05 0 0.09 0.05" size="0.07"/>
      <site name="pelvis_imu" pos="0 0 0"/>

      <!-- Torso: yaw (z), roll (x), pitch (y), axes meet 0.10 m above the hips. -->
      <body name="torso_yaw_link" pos="0 0 0.10">
        <joint name="torso_yaw" type="hinge" axis="0 0 1" limited="true"
               range="-0.5235987756 0.5235987756" armature="0.05"/> <!-- +-30 deg -->
        <inertial pos="0 0 0" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
        <body name="torso_roll_link" pos="0 0 0">
          <joint name="torso_roll" type="hinge" axis="1 0 0" limited="true"
                 range="-0.3490658504 0.3490658504" armature="0.05"/> <!-- +-20 deg -->
          <inertial pos="0 0 0" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
          <body name="torso" pos="0 0 0">
            <joint name="torso_pitch" type="hinge" axis="0 1 0" limited="true"
                   range="-0.3490658504 0.7853981634" armature="0.05"/> <!-- -20..+45 deg -->
            <inertial pos="0 0 0.30" mass="42" diaginertia="1.49 1.28 0.65"/>
            <geom name="torso_col" type="capsule" fromto="0 0 0.17 0 0 0.45" size="0.12"/>
            <site name="torso_push" pos="0.12 0 0.10"/>
          </body>
        </body>
      </body>

      <!-- Left leg: hip yaw (z), roll (x), pitch (y) at one point; knee (y);
           ankle pitch (y), roll (x) at one point. -->
      <body name="left_hip_yaw_link" pos="0 0.09 0">
        <joint name="left_hip_yaw" type="hinge" axis="0 0 1" limited="true"
               range="-0.7853981634 0.7853981634" armature="0.05"/> <!-- +-45 deg -->
        <inertial pos="0 0 0.04" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
        <body name="left_hip_roll_link" pos="0 0 0">
          <joint name="left_hip_roll" type="hinge" axis="1 0 0" limited="true"
                 range="-0.5235987756 0.7853981634" armature="0.05"/> <!-- -30..+45 deg -->
          <inertial pos="0 0 0" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
          <body name="left_thigh" pos="0 0 0">
            <joint name="left_hip_pitch" type="hinge" axis="0 1 0" limited="true"
                   range="-2.0943951024 0.7853981634" armature="0.05"/> <!-- -120..+45 deg (HRP-2-like extension) -->
            <inertial pos="0 0 -0.15" mass="8" diaginertia="0.10 0.10 0.02"/>
            <geom name="left_thigh_col" type="capsule" fromto="0 0 -0.10 0 0 -0.30" size="0.06"/>
            <body name="left_shank" pos="0 0 -0.37">
              <joint name="left_knee" type="hinge" axis="0 1 0" limited="true"
                     range="0 2.4434609528" armature="0.05"/> <!-- 0..140 deg -->
              <inertial pos="0 0 -0.15" mass="4.5" diaginertia="0.054 0.054 0.006"/>
              <geom name="left_shank_col" type="capsule" fromto="0 0 -0.06 0 0 -0.30" size="0.045"/>
              <body name="left_ankle_link" pos="0 0 -0.37">
                <joint name="left_ankle_pitch" type="hinge" axis="0 1 0" limited="true"
                       range="-1.0471975512 0.7853981634" armature="0.05"/> <!-- -60..+45 deg -->
                <inertial pos="0 0 0" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
                <body name="left_foot" pos="0 0 0">
                  <joint name="left_ankle_roll" type="hinge" axis="1 0 0" limited="true"
                         range="-0.5235987756 0.5235987756" armature="0.05"/> <!-- +-30 deg -->
                  <inertial pos="0.02 0 -0.05" mass="1.5" diaginertia="0.0023 0.0069 0.0076"/>
                  <!-- Sole plane z = -0.08, 0.15 x 0.10, centred under the ankle. -->
                  <geom name="left_sole_visual" type="box" pos="0 0 -0.06" size="0.075 0.05 0.02"
                        contype="0" conaffinity="0" group="1" rgba="0.3 0.3 0.35 1"/>
                  <geom name="left_toe_outer_col" type="sphere" pos="0.075 0.05 -0.075" size="0.005"/>
                  <geom name="left_toe_inner_col" type="sphere" pos="0.075 -0.05 -0.075" size="0.005"/>
                  <geom name="left_heel_inner_col" type="sphere" pos="-0.075 -0.05 -0.075" size="0.005"/>
                  <geom name="left_heel_outer_col" type="sphere" pos="-0.075 0.05 -0.075" size="0.005"/>
                  <site name="left_sole" pos="0 0 -0.08"/>
                  <site name="left_toe_outer" pos="0.075 0.05 -0.08"/>
                  <site name="left_toe_inner" pos="0.075 -0.05 -0.08"/>
                  <site name="left_heel_inner" pos="-0.075 -0.05 -0.08"/>
                  <site name="left_heel_outer" pos="-0.075 0.05 -0.08"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- Right leg: mirror image of the left one (outer = -y). -->
      <body name="right_hip_yaw_link" pos="0 -0.09 0">
        <joint name="right_hip_yaw" type="hinge" axis="0 0 1" limited="true"
               range="-0.7853981634 0.7853981634" armature="0.05"/> <!-- +-45 deg -->
        <inertial pos="0 0 0.04" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
        <body name="right_hip_roll_link" pos="0 0 0">
          <joint name="right_hip_roll" type="hinge" axis="1 0 0" limited="true"
                 range="-0.7853981634 0.5235987756" armature="0.05"/> <!-- -45..+30 deg -->
          <inertial pos="0 0 0" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
          <body name="right_thigh" pos="0 0 0">
            <joint name="right_hip_pitch" type="hinge" axis="0 1 0" limited="true"
                   range="-2.0943951024 0.7853981634" armature="0.05"/> <!-- -120..+45 deg (HRP-2-like extension) -->
            <inertial pos="0 0 -0.15" mass="8" diaginertia="0.10 0.10 0.02"/>
            <geom name="right_thigh_col" type="capsule" fromto="0 0 -0.10 0 0 -0.30" size="0.06"/>
            <body name="right_shank" pos="0 0 -0.37">
              <joint name="right_knee" type="hinge" axis="0 1 0" limited="true"
                     range="0 2.4434609528" armature="0.05"/> <!-- 0..140 deg -->
              <inertial pos="0 0 -0.15" mass="4.5" diaginertia="0.054 0.054 0.006"/>
              <geom name="right_shank_col" type="capsule" fromto="0 0 -0.06 0 0 -0.30" size="0.045"/>
              <body name="right_ankle_link" pos="0 0 -0.37">
                <joint name="right_ankle_pitch" type="hinge" axis="0 1 0" limited="true"
                       range="-1.0471975512 0.7853981634" armature="0.05"/> <!-- -60..+45 deg -->
                <inertial pos="0 0 0" mass="1" diaginertia="0.0015 0.0015 0.0013"/>
                <body name="right_foot" pos="0 0 0">
                  <joint name="right_ankle_roll" type="hinge" axis="1 0 0" limited="true"
                         range="-0.5235987756 0.5235987756" armature="0.05"/> <!-- +-30 deg -->
                  <inertial pos="0.02 0 -0.05" mass="1.5" diaginertia="0.0023 0.0069 0.0076"/>
                  <geom name="right_sole_visual" type="box" pos="0 0 -0.06" size="0.075 0.05 0.02"
                        contype="0" conaffinity="0" group="1" rgba="0.3 0.3 0.35 1"/>
                  <geom name="right_toe_outer_col" type="sphere" pos="0.075 -0.05 -0.075" size="0.005"/>
                  <geom name="right_toe_inner_col" type="sphere" pos="0.075 0.05 -0.075" size="0.005"/>
                  <geom name="right_heel_inner_col" type="sphere" pos="-0.075 0.05 -0.075" size="0.005"/>
                  <geom name="right_heel_outer_col" type="sphere" pos="-0.075 -0.05 -0.075" size="0.005"/>
                  <site name="right_sole" pos="0 0 -0.08"/>
                  <site name="right_toe_outer" pos="0.075 -0.05 -0.08"/>
                  <site name="right_toe_inner" pos="0.075 0.05 -0.08"/>
                  <site name="right_heel_inner" pos="-0.075 0.05 -0.08"/>
                  <site name="right_heel_outer" pos="-0.075 -0.05 -0.08"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- The pelvis touches the thighs only through the zero-length hip links and the torso
       only through the zero-length torso links; a contact there would be an artefact of
       the capsule shapes (deep hip flexion, torso lean), not a fall or a leg crossing. -->
  <contact>
    <exclude body1="pelvis" body2="torso"/>
    <exclude body1="pelvis" body2="left_thigh"/>
    <exclude body1="pelvis" body2="right_thigh"/>
  </contact>

  <keyframe>
    <!-- qpos: base xyz, base quat (w x y z), torso yaw roll pitch,
         left hip yaw roll pitch knee ankle_pitch ankle_roll, then right. -->
    <key name="stand"
         qpos="-0.021087261 0 0.768888554 1 0 0 0
               0 0 0
               0 0 -0.403249 0.745296 -0.342047 0
               0 0 -0.403249 0.745296 -0.342047 0"/>
  </keyframe>

  <!-- One torque motor per hinge, named as its joint; ctrlrange = +- effort limit [N m]. -->
  <actuator>
    <motor name="torso_yaw" joint="torso_yaw" gear="1" ctrllimited="true" ctrlrange="-200 200"/>
    <motor name="torso_roll" joint="torso_roll" gear="1" ctrllimited="true" ctrlrange="-200 200"/>
    <motor name="torso_pitch" joint="torso_pitch" gear="1" ctrllimited="true" ctrlrange="-200 200"/>
    <motor name="left_hip_yaw" joint="left_hip_yaw" gear="1" ctrllimited="true" ctrlrange="-150 150"/>
    <motor name="left_hip_roll" joint="left_hip_roll" gear="1" ctrllimited="true" ctrlrange="-250 250"/>
    <motor name="left_hip_pitch" joint="left_hip_pitch" gear="1" ctrllimited="true" ctrlrange="-250 250"/>
    <motor name="left_knee" joint="left_knee" gear="1" ctrllimited="true" ctrlrange="-300 300"/>
    <motor name="left_ankle_pitch" joint="left_ankle_pitch" gear="1" ctrllimited="true" ctrlrange="-200 200"/>
    <motor name="left_ankle_roll" joint="left_ankle_roll" gear="1" ctrllimited="true" ctrlrange="-150 150"/>
    <motor name="right_hip_yaw" joint="right_hip_yaw" gear="1" ctrllimited="true" ctrlrange="-150 150"/>
    <motor name="right_hip_roll" joint="right_hip_roll" gear="1" ctrllimited="true" ctrlrange="-250 250"/>
    <motor name="right_hip_pitch" joint="right_hip_pitch" gear="1" ctrllimited="true" ctrlrange="-250 250"/>
    <motor name="right_knee" joint="right_knee" gear="1" ctrllimited="true" ctrlrange="-300 300"/>
    <motor name="right_ankle_pitch" joint="right_ankle_pitch" gear="1" ctrllimited="true" ctrlrange="-200 200"/>
    <motor name="right_ankle_roll" joint="right_ankle_roll" gear="1" ctrllimited="true" ctrlrange="-150 150"/>
  </actuator>
</mujoco>
