<mujoco model="g1">
  <!-- Written by wbc robot import from g1_29dof_rev_1_0.urdf: see robot.yaml -->
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.001">
    <flag island="disable"/>
  </option>

  <size nkey="1"/>

  <worldbody>
    <body name="pelvis">
      <inertial pos="0 0 -0.0760301" quat="1 0 -0.000398273 0" mass="3.814" diaginertia="0.0105549 0.00931478 0.0079185"/>
      <joint name="root" type="free"/>
      <body name="left_hip_pitch_link" pos="0 0.064452 -0.1027">
        <inertial pos="0.002741 0.047791 -0.02606" quat="0.954862 0.293964 0.0302556 0.0301222" mass="1.35" diaginertia="0.00181517 0.00153422 0.00116212"/>
        <joint name="left_hip_pitch_joint" range="-2.5307 2.8798" armature="0.0101775" axis="0 1 0" actuatorfrclimited="false"/>
        <geom name="left_hip_pitch_link_geom0" size="0.0349335 0.0298816" pos="-0.000866559 0.047111 -0.0262961" quat="0.945633 0.315493 -0.0450094 0.0649421" type="capsule" rgba="0.2 0.2 0.2 1"/>
        <body name="left_hip_roll_link" pos="0 0.052 -0.030465" quat="0.996179 0 -0.0873386 0">
          <inertial pos="0.029812 -0.001045 -0.087934" quat="0.977808 -1.97102e-05 0.205576 -0.0403793" mass="1.52" diaginertia="0.00254986 0.00241169 0.00148755"/>
          <joint name="left_hip_roll_joint" range="-0.5236 2.9671" armature="0.0251019" axis="1 0 0" actuatorfrclimited="false"/>
          <geom name="left_hip_roll_link_geom0" size="0.0392561 0.0553905" pos="0.035674 -0.00036362 -0.0677137" quat="0.984423 -0.0038236 0.175642 -0.00685285" type="capsule" rgba="0.7 0.7 0.7 1"/>
          <body name="left_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 -0.010981 -0.15078" quat="0.600598 0.15832 0.223482 0.751181" mass="1.702" diaginertia="0.00776166 0.00717575 0.00160139"/>
            <joint name="left_hip_yaw_joint" range="-2.7576 2.7576" armature="0.0101775" actuatorfrclimited="false"/>
            <geom name="left_hip_yaw_link_geom0" size="0.0359048 0.107127" pos="-0.0306982 -0.00315751 -0.0926392" quat="0.667927 0.152344 0.173167 0.707586" type="capsule" rgba="0.7 0.7 0.7 1"/>
            <body name="left_knee_link" pos="-0.078273 0.0021489 -0.17734" quat="0.996179 0 0.0873386 0">
              <inertial pos="0.005457 0.003964 -0.12074" quat="0.923418 -0.0327699 0.0158246 0.382067" mass="1.932" diaginertia="0.0113804 0.0112778 0.00146458"/>
              <joint name="left_knee_joint" range="-0.087267 2.8798" armature="0.0251019" axis="0 1 0" actuatorfrclimited="false"/>
              <geom name="left_knee_link_geom0" size="0.0340804 0.104799" pos="0.0122904 0.00272944 -0.122752" quat="0.758488 -0.0138235 0.0293891 0.650877" type="capsule" rgba="0.7 0.7 0.7 1"/>
              <body name="left_ankle_pitch_link" pos="0 -9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" quat="0.603053 0.369225 0.369225 0.603053" mass="0.074" diaginertia="1.89e-05 1.40805e-05 6.9195e-06"/>
                <joint name="left_ankle_pitch_joint" range="-0.87267 0.5236" armature="0.00721945" axis="0 1 0" actuatorfrclimited="false"/>
                <geom name="left_ankle_pitch_link_geom0" size="0.0093877 0.013576" pos="-0.0041062 5.88773e-05 -0.00857351" quat="0.676662 0.205202 0.205248 0.676679" type="capsule" rgba="0.7 0.7 0.7 1"/>
                <body name="left_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.026505 0 -0.016425" quat="-0.000481092 0.728482 -0.000618967 0.685065" mass="0.608" diaginertia="0.00167218 0.0016161 0.000217621"/>
                  <joint name="left_ankle_roll_joint" range="-0.2618 0.2618" armature="0.00721945" axis="1 0 0" actuatorfrclimited="false"/>
                  <geom name="left_ankle_roll_link_geom0" size="0.005" pos="-0.05 0.025 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="left_ankle_roll_link_geom1" size="0.005" pos="-0.05 -0.025 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="left_ankle_roll_link_geom2" size="0.005" pos="0.12 0.03 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="left_ankle_roll_link_geom3" size="0.005" pos="0.12 -0.03 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="left_contact_0_col" size="0.005" pos="-0.05 -0.025 -0.03"/>
                  <geom name="left_contact_1_col" size="0.005" pos="0.12 -0.03 -0.03"/>
                  <geom name="left_contact_2_col" size="0.005" pos="0.12 0.03 -0.03"/>
                  <geom name="left_contact_3_col" size="0.005" pos="-0.05 0.025 -0.03"/>
                  <site name="left_sole" size="0.01" pos="0.035 0 -0.035"/>
                  <site name="left_contact_0" size="0.01" pos="-0.05 -0.025 -0.035"/>
                  <site name="left_contact_1" size="0.01" pos="0.12 -0.03 -0.035"/>
                  <site name="left_contact_2" size="0.01" pos="0.12 0.03 -0.035"/>
                  <site name="left_contact_3" size="0.01" pos="-0.05 0.025 -0.035"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_pitch_link" pos="0 -0.064452 -0.1027">
        <inertial pos="0.002741 -0.047791 -0.02606" quat="0.954862 -0.293964 0.0302556 -0.0301222" mass="1.35" diaginertia="0.00181517 0.00153422 0.00116212"/>
        <joint name="right_hip_pitch_joint" range="-2.5307 2.8798" armature="0.0101775" axis="0 1 0" actuatorfrclimited="false"/>
        <geom name="right_hip_pitch_link_geom0" size="0.0349336 0.0298812" pos="-0.00086647 -0.0471101 -0.0262966" quat="0.945624 -0.315513 -0.0450203 -0.0649694" type="capsule" rgba="0.2 0.2 0.2 1"/>
        <body name="right_hip_roll_link" pos="0 -0.052 -0.030465" quat="0.996179 0 -0.0873386 0">
          <inertial pos="0.029812 0.001045 -0.087934" quat="0.977808 1.97102e-05 0.205576 0.0403793" mass="1.52" diaginertia="0.00254986 0.00241169 0.00148755"/>
          <joint name="right_hip_roll_joint" range="-2.9671 0.5236" armature="0.0251019" axis="1 0 0" actuatorfrclimited="false"/>
          <geom name="right_hip_roll_link_geom0" size="0.039256 0.0553906" pos="0.0356738 0.000361697 -0.067713" quat="0.984424 0.00379079 0.175644 0.00665538" type="capsule" rgba="0.7 0.7 0.7 1"/>
          <body name="right_hip_yaw_link" pos="0.025001 0 -0.12412">
            <inertial pos="-0.057709 0.010981 -0.15078" quat="0.751181 0.223482 0.15832 0.600598" mass="1.702" diaginertia="0.00776166 0.00717575 0.00160139"/>
            <joint name="right_hip_yaw_joint" range="-2.7576 2.7576" armature="0.0101775" actuatorfrclimited="false"/>
            <geom name="right_hip_yaw_link_geom0" size="0.0359045 0.107131" pos="-0.0306997 0.00315872 -0.0926395" quat="0.707622 0.173154 0.152355 0.66789" type="capsule" rgba="0.7 0.7 0.7 1"/>
            <body name="right_knee_link" pos="-0.078273 -0.0021489 -0.17734" quat="0.996179 0 0.0873386 0">
              <inertial pos="0.005457 -0.003964 -0.12074" quat="0.923439 0.0345276 0.0116333 -0.382012" mass="1.932" diaginertia="0.011374 0.0112843 0.00146452"/>
              <joint name="right_knee_joint" range="-0.087267 2.8798" armature="0.0251019" axis="0 1 0" actuatorfrclimited="false"/>
              <geom name="right_knee_link_geom0" size="0.0340805 0.104798" pos="0.0122908 -0.00272842 -0.122755" quat="0.650834 0.0293804 -0.0138194 0.758526" type="capsule" rgba="0.7 0.7 0.7 1"/>
              <body name="right_ankle_pitch_link" pos="0 9.4445e-05 -0.30001">
                <inertial pos="-0.007269 0 0.011137" quat="0.603053 0.369225 0.369225 0.603053" mass="0.074" diaginertia="1.89e-05 1.40805e-05 6.9195e-06"/>
                <joint name="right_ankle_pitch_joint" range="-0.87267 0.5236" armature="0.00721945" axis="0 1 0" actuatorfrclimited="false"/>
                <geom name="right_ankle_pitch_link_geom0" size="0.00938777 0.0135761" pos="-0.00410659 -5.90777e-05 -0.00857303" quat="0.676673 0.205228 0.205151 0.676689" type="capsule" rgba="0.7 0.7 0.7 1"/>
                <body name="right_ankle_roll_link" pos="0 0 -0.017558">
                  <inertial pos="0.026505 0 -0.016425" quat="0.000481092 0.728482 0.000618967 0.685065" mass="0.608" diaginertia="0.00167218 0.0016161 0.000217621"/>
                  <joint name="right_ankle_roll_joint" range="-0.2618 0.2618" armature="0.00721945" axis="1 0 0" actuatorfrclimited="false"/>
                  <geom name="right_ankle_roll_link_geom0" size="0.005" pos="-0.05 0.025 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="right_ankle_roll_link_geom1" size="0.005" pos="-0.05 -0.025 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="right_ankle_roll_link_geom2" size="0.005" pos="0.12 0.03 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="right_ankle_roll_link_geom3" size="0.005" pos="0.12 -0.03 -0.03" contype="0" conaffinity="0" group="1" rgba="0.2 0.2 0.2 1"/>
                  <geom name="right_contact_0_col" size="0.005" pos="-0.05 -0.025 -0.03"/>
                  <geom name="right_contact_1_col" size="0.005" pos="0.12 -0.03 -0.03"/>
                  <geom name="right_contact_2_col" size="0.005" pos="0.12 0.03 -0.03"/>
                  <geom name="right_contact_3_col" size="0.005" pos="-0.05 0.025 -0.03"/>
                  <site name="right_sole" size="0.01" pos="0.035 0 -0.035"/>
                  <site name="right_contact_0" size="0.01" pos="-0.05 -0.025 -0.035"/>
                  <site name="right_contact_1" size="0.01" pos="0.12 -0.03 -0.035"/>
                  <site name="right_contact_2" size="0.01" pos="0.12 0.03 -0.035"/>
                  <site name="right_contact_3" size="0.01" pos="-0.05 0.025 -0.035"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="waist_yaw_link">
        <inertial pos="0.003494 0.000233 0.018034" quat="0.289697 0.591001 -0.337795 0.672821" mass="0.214" diaginertia="0.000163531 0.000107714 0.000102205"/>
        <joint name="waist_yaw_joint" range="-2.618 2.618" armature="0.0101775" actuatorfrclimited="false"/>
        <body name="waist_roll_link" pos="-0.0039635 0 0.044">
          <inertial pos="0 2.3e-05 0" quat="0.5 0.5 -0.5 0.5" mass="0.086" diaginertia="8.245e-06 7.079e-06 6.339e-06"/>
          <joint name="waist_roll_joint" range="-0.52 0.52" armature="0.00721945" axis="1 0 0" actuatorfrclimited="false"/>
          <body name="torso_link">
            <inertial pos="0.00203133 0.000339727 0.184597" quat="0.999802 -5.98963e-05 0.0198393 0.0013197" mass="7.817" diaginertia="0.121795 0.109773 0.0273733"/>
            <joint name="waist_pitch_joint" range="-0.52 0.52" armature="0.00721945" axis="0 1 0" actuatorfrclimited="false"/>
            <geom name="torso_link_geom0" size="0.0738392 0.0841992" pos="0.00485035 0.00205169 0.147441" quat="0.999984 0.00156968 0.00481123 0.00256214" type="capsule" rgba="0.7 0.7 0.7 1"/>
            <body name="left_shoulder_pitch_link" pos="0.0039563 0.10022 0.24778" quat="0.990264 0.139201 1.38722e-05 -9.86868e-05">
              <inertial pos="0 0.035892 -0.011628" quat="0.654152 0.0130458 -0.326267 0.68225" mass="0.718" diaginertia="0.000465864 0.000432842 0.000406394"/>
              <joint name="left_shoulder_pitch_joint" range="-3.0892 2.6704" armature="0.00360972" axis="0 1 0" actuatorfrclimited="false"/>
              <geom name="left_shoulder_pitch_link_geom0" size="0.03 0.025" pos="0 0.04 -0.01" quat="0.707107 0 0.707107 0" type="cylinder" rgba="0.7 0.7 0.7 1"/>
              <body name="left_shoulder_roll_link" pos="0 0.038 -0.013831" quat="0.990268 -0.139172 0 0">
                <inertial pos="-0.000227 0.00727 -0.063243" quat="0.701256 -0.0196219 -0.00710356 0.712604" mass="0.643" diaginertia="0.000691311 0.000618011 0.000388977"/>
                <joint name="left_shoulder_roll_joint" range="-1.5882 2.2515" armature="0.00360972" axis="1 0 0" actuatorfrclimited="false"/>
                <geom name="left_shoulder_roll_link_geom0" size="0.03 0.015" pos="-0.004 0.006 -0.053" type="cylinder" rgba="0.7 0.7 0.7 1"/>
                <body name="left_shoulder_yaw_link" pos="0 0.00624 -0.1032">
                  <inertial pos="0.010773 -0.002949 -0.072009" quat="0.716879 -0.0964829 -0.0679942 0.687134" mass="0.734" diaginertia="0.00106187 0.00103217 0.000400661"/>
                  <joint name="left_shoulder_yaw_joint" range="-2.618 2.618" armature="0.00360972" actuatorfrclimited="false"/>
                  <geom name="left_shoulder_yaw_link_geom0" size="0.0281461 0.0545939" pos="0.00804967 -0.00420181 -0.0482099" quat="0.659095 -0.127992 -0.0438299 0.739791" type="capsule" rgba="0.7 0.7 0.7 1"/>
                  <body name="left_elbow_link" pos="0.015783 0 -0.080518">
                    <inertial pos="0.064956 0.004454 -0.010062" quat="0.541765 0.636132 0.388821 0.388129" mass="0.6" diaginertia="0.000443035 0.000421612 0.000259353"/>
                    <joint name="left_elbow_joint" range="-1.0472 2.0944" armature="0.00360972" axis="0 1 0" actuatorfrclimited="false"/>
                    <geom name="left_elbow_link_geom0" size="0.0247896 0.0421964" pos="0.0535742 0.00858381 -0.00853776" quat="0.52961 0.619007 0.416619 0.403449" type="capsule" rgba="0.7 0.7 0.7 1"/>
                    <body name="left_wrist_roll_link" pos="0.1 0.00188791 -0.01">
                      <inertial pos="0.0171394 0.000537591 4.8864e-07" quat="0.575338 0.411667 -0.574906 0.411094" mass="0.085445" diaginertia="5.48211e-05 4.96646e-05 3.57798e-05"/>
                      <joint name="left_wrist_roll_joint" range="-1.97222 1.97222" armature="0.00360972" axis="1 0 0" actuatorfrclimited="false"/>
                      <geom name="left_wrist_roll_link_geom0" size="0.0216407 0.0202063" pos="0.018658 5.97934e-06 -1.59587e-07" quat="0.508103 0.491858 -0.508034 0.49174" type="capsule" rgba="0.7 0.7 0.7 1"/>
                      <body name="left_wrist_pitch_link" pos="0.038 0 0">
                        <inertial pos="0.0229999 -0.00111685 -0.00111658" quat="0.249997 0.661363 0.293035 0.643608" mass="0.48405" diaginertia="0.000430353 0.000429873 0.000164648"/>
                        <joint name="left_wrist_pitch_joint" range="-1.61443 1.61443" armature="0.00425" axis="0 1 0" actuatorfrclimited="false"/>
                        <geom name="left_wrist_pitch_link_geom0" size="0.0232176 0.0358386" pos="0.0230002 -0.000517361 -0.000518382" quat="-0.266172 0.666186 -0.257987 0.647141" type="capsule" rgba="0.7 0.7 0.7 1"/>
                        <body name="left_wrist_yaw_link" pos="0.046 0 0">
                          <inertial pos="0.0708244 0.000191745 0.00161742" quat="0.510571 0.526295 0.468078 0.493188" mass="0.254576" diaginertia="0.000646113 0.000559993 0.000147566"/>
                          <joint name="left_wrist_yaw_joint" range="-1.61443 1.61443" armature="0.00425" actuatorfrclimited="false"/>
                          <geom name="left_wrist_yaw_link_geom0" size="0.0216036 0.0200858" pos="0.0206434 0.000902748 2.86341e-06" quat="0.669802 -0.0137032 -0.0138587 0.742284" type="capsule" rgba="0.7 0.7 0.7 1"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
            <body name="right_shoulder_pitch_link" pos="0.0039563 -0.10021 0.24778" quat="0.990264 -0.139201 1.38722e-05 9.86868e-05">
              <inertial pos="0 -0.035892 -0.011628" quat="0.68225 -0.326267 0.0130458 0.654152" mass="0.718" diaginertia="0.000465864 0.000432842 0.000406394"/>
              <joint name="right_shoulder_pitch_joint" range="-3.0892 2.6704" armature="0.00360972" axis="0 1 0" actuatorfrclimited="false"/>
              <geom name="right_shoulder_pitch_link_geom0" size="0.03 0.025" pos="0 -0.04 -0.01" quat="0.707107 0 0.707107 0" type="cylinder" rgba="0.7 0.7 0.7 1"/>
              <body name="right_shoulder_roll_link" pos="0 -0.038 -0.013831" quat="0.990268 0.139172 0 0">
                <inertial pos="-0.000227 -0.00727 -0.063243" quat="0.712604 -0.00710356 -0.0196219 0.701256" mass="0.643" diaginertia="0.000691311 0.000618011 0.000388977"/>
                <joint name="right_shoulder_roll_joint" range="-2.2515 1.5882" armature="0.00360972" axis="1 0 0" actuatorfrclimited="false"/>
                <geom name="right_shoulder_roll_link_geom0" size="0.03 0.015" pos="-0.004 -0.006 -0.053" type="cylinder" rgba="0.7 0.7 0.7 1"/>
                <body name="right_shoulder_yaw_link" pos="0 -0.00624 -0.1032">
                  <inertial pos="0.010773 0.002949 -0.072009" quat="0.687134 -0.0679942 -0.0964829 0.716879" mass="0.734" diaginertia="0.00106187 0.00103217 0.000400661"/>
                  <joint name="right_shoulder_yaw_joint" range="-2.618 2.618" armature="0.00360972" actuatorfrclimited="false"/>
                  <geom name="right_shoulder_yaw_link_geom0" size="0.0281456 0.0545944" pos="0.00804957 0.00420282 -0.0482101" quat="0.739753 -0.0438741 -0.127992 0.659135" type="capsule" rgba="0.7 0.7 0.7 1"/>
                  <body name="right_elbow_link" pos="0.015783 0 -0.080518">
                    <inertial pos="0.064956 -0.004454 -0.010062" quat="0.388129 0.388821 0.636132 0.541765" mass="0.6" diaginertia="0.000443035 0.000421612 0.000259353"/>
                    <joint name="right_elbow_joint" range="-1.0472 2.0944" armature="0.00360972" axis="0 1 0" actuatorfrclimited="false"/>
                    <geom name="right_elbow_link_geom0" size="0.0247888 0.0421989" pos="0.0535744 -0.00858228 -0.00853657" quat="0.403481 0.416603 0.619021 0.529582" type="capsule" rgba="0.7 0.7 0.7 1"/>
                    <body name="right_wrist_roll_link" pos="0.1 -0.00188791 -0.01">
                      <inertial pos="0.0171394 -0.000537591 4.8864e-07" quat="0.411667 0.575338 -0.411094 0.574906" mass="0.085445" diaginertia="5.48211e-05 4.96646e-05 3.57798e-05"/>
                      <joint name="right_wrist_roll_joint" range="-1.97222 1.97222" armature="0.00360972" axis="1 0 0" actuatorfrclimited="false"/>
                      <geom name="right_wrist_roll_link_geom0" size="0.021641 0.0202053" pos="0.0186579 -5.95783e-06 -4.83246e-07" quat="0.49183 0.508108 -0.491757 0.50804" type="capsule" rgba="0.7 0.7 0.7 1"/>
                      <body name="right_wrist_pitch_link" pos="0.038 0 0">
                        <inertial pos="0.0229999 0.00111685 -0.00111658" quat="0.643608 0.293035 0.661363 0.249997" mass="0.48405" diaginertia="0.000430353 0.000429873 0.000164648"/>
                        <joint name="right_wrist_pitch_joint" range="-1.61443 1.61443" armature="0.00425" axis="0 1 0" actuatorfrclimited="false"/>
                        <geom name="right_wrist_pitch_link_geom0" size="0.023217 0.035838" pos="0.0229999 0.000517221 -0.000518207" quat="0.273591 0.663181 0.265622 0.644037" type="capsule" rgba="0.7 0.7 0.7 1"/>
                        <body name="right_wrist_yaw_link" pos="0.046 0 0">
                          <inertial pos="0.0708244 -0.000191745 0.00161742" quat="0.493188 0.468078 0.526295 0.510571" mass="0.254576" diaginertia="0.000646113 0.000559993 0.000147566"/>
                          <joint name="right_wrist_yaw_joint" range="-1.61443 1.61443" armature="0.00425" actuatorfrclimited="false"/>
                          <geom name="right_wrist_yaw_link_geom0" size="0.0216049 0.0200859" pos="0.0206422 -0.000902496 4.7878e-06" quat="0.742259 -0.0139514 -0.0137896 0.669826" type="capsule" rgba="0.7 0.7 0.7 1"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
            <frame pos="0.0039635 0 -0.044">
              <geom name="logo_link_geom0" size="0.0321377 0.0772835" pos="-0.000944408 0.00111278 0.27146" quat="0.0246942 0.708044 -0.0244863 0.705312" type="capsule" rgba="0.2 0.2 0.2 1"/>
            </frame>
            <frame pos="0.0039635 0 -0.044">
              <geom name="head_link_geom0" size="0.0491658 0.0798762" pos="0.00368744 2.48143e-05 0.429132" quat="0.99974 1.33274e-05 0.0227938 5.45395e-05" type="capsule" rgba="0.2 0.2 0.2 1"/>
            </frame>
          </body>
        </body>
      </body>
      <geom name="pelvis_contour_link_geom0" size="0.0528532 0.0337728" pos="0.000683499 1.04547e-05 -0.0785965" quat="0.504922 0.494525 0.493292 0.507111" type="capsule" rgba="0.7 0.7 0.7 1"/>
    </body>
  </worldbody>

  <contact>
    <exclude body1="left_elbow_link" body2="left_wrist_pitch_link"/>
    <exclude body1="right_elbow_link" body2="right_wrist_pitch_link"/>
  </contact>

  <actuator>
    <general name="left_hip_pitch_joint" joint="left_hip_pitch_joint" ctrlrange="-88 88" ctrllimited="true" forcelimited="true" forcerange="-88 88"/>
    <general name="left_hip_roll_joint" joint="left_hip_roll_joint" ctrlrange="-139 139" ctrllimited="true" forcelimited="true" forcerange="-139 139"/>
    <general name="left_hip_yaw_joint" joint="left_hip_yaw_joint" ctrlrange="-88 88" ctrllimited="true" forcelimited="true" forcerange="-88 88"/>
    <general name="left_knee_joint" joint="left_knee_joint" ctrlrange="-139 139" ctrllimited="true" forcelimited="true" forcerange="-139 139"/>
    <general name="left_ankle_pitch_joint" joint="left_ankle_pitch_joint" ctrlrange="-35 35" ctrllimited="true" forcelimited="true" forcerange="-35 35"/>
    <general name="left_ankle_roll_joint" joint="left_ankle_roll_joint" ctrlrange="-35 35" ctrllimited="true" forcelimited="true" forcerange="-35 35"/>
    <general name="right_hip_pitch_joint" joint="right_hip_pitch_joint" ctrlrange="-88 88" ctrllimited="true" forcelimited="true" forcerange="-88 88"/>
    <general name="right_hip_roll_joint" joint="right_hip_roll_joint" ctrlrange="-139 139" ctrllimited="true" forcelimited="true" forcerange="-139 139"/>
    <general name="right_hip_yaw_joint" joint="right_hip_yaw_joint" ctrlrange="-88 88" ctrllimited="true" forcelimited="true" forcerange="-88 88"/>
    <general name="right_knee_joint" joint="right_knee_joint" ctrlrange="-139 139" ctrllimited="true" forcelimited="true" forcerange="-139 139"/>
    <general name="right_ankle_pitch_joint" joint="right_ankle_pitch_joint" ctrlrange="-35 35" ctrllimited="true" forcelimited="true" forcerange="-35 35"/>
    <general name="right_ankle_roll_joint" joint="right_ankle_roll_joint" ctrlrange="-35 35" ctrllimited="true" forcelimited="true" forcerange="-35 35"/>
    <general name="waist_yaw_joint" joint="waist_yaw_joint" ctrlrange="-88 88" ctrllimited="true" forcelimited="true" forcerange="-88 88"/>
    <general name="waist_roll_joint" joint="waist_roll_joint" ctrlrange="-35 35" ctrllimited="true" forcelimited="true" forcerange="-35 35"/>
    <general name="waist_pitch_joint" joint="waist_pitch_joint" ctrlrange="-35 35" ctrllimited="true" forcelimited="true" forcerange="-35 35"/>
    <general name="left_shoulder_pitch_joint" joint="left_shoulder_pitch_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="526.951" biasprm="0 -526.951 -16.7734"/>
    <general name="left_shoulder_roll_joint" joint="left_shoulder_roll_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="334.179" biasprm="0 -334.179 -10.6373"/>
    <general name="left_shoulder_yaw_joint" joint="left_shoulder_yaw_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="176.885" biasprm="0 -176.885 -5.63042"/>
    <general name="left_elbow_joint" joint="left_elbow_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="150.27" biasprm="0 -150.27 -4.78325"/>
    <general name="left_wrist_roll_joint" joint="left_wrist_roll_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="15.697" biasprm="0 -15.697 -0.49965"/>
    <general name="left_wrist_pitch_joint" joint="left_wrist_pitch_joint" ctrllimited="false" forcelimited="true" forcerange="-5 5" input="pos" biastype="affine" gainprm="35.7455" biasprm="0 -35.7455 -1.13781"/>
    <general name="left_wrist_yaw_joint" joint="left_wrist_yaw_joint" ctrllimited="false" forcelimited="true" forcerange="-5 5" input="pos" biastype="affine" gainprm="24.0309" biasprm="0 -24.0309 -0.764928"/>
    <general name="right_shoulder_pitch_joint" joint="right_shoulder_pitch_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="526.951" biasprm="0 -526.951 -16.7734"/>
    <general name="right_shoulder_roll_joint" joint="right_shoulder_roll_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="334.179" biasprm="0 -334.179 -10.6373"/>
    <general name="right_shoulder_yaw_joint" joint="right_shoulder_yaw_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="176.885" biasprm="0 -176.885 -5.63042"/>
    <general name="right_elbow_joint" joint="right_elbow_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="150.27" biasprm="0 -150.27 -4.78325"/>
    <general name="right_wrist_roll_joint" joint="right_wrist_roll_joint" ctrllimited="false" forcelimited="true" forcerange="-25 25" input="pos" biastype="affine" gainprm="15.697" biasprm="0 -15.697 -0.49965"/>
    <general name="right_wrist_pitch_joint" joint="right_wrist_pitch_joint" ctrllimited="false" forcelimited="true" forcerange="-5 5" input="pos" biastype="affine" gainprm="35.7455" biasprm="0 -35.7455 -1.13781"/>
    <general name="right_wrist_yaw_joint" joint="right_wrist_yaw_joint" ctrllimited="false" forcelimited="true" forcerange="-5 5" input="pos" biastype="affine" gainprm="24.0309" biasprm="0 -24.0309 -0.764928"/>
  </actuator>

  <keyframe>
    <key name="stand" qpos="-0.0393915 -0.000100128 0.764017 1 0 0 0 -0.286893 0.000873817 -0.000434884 0.59456 -0.307667 -0.000976054 -0.286897 -0.000579064 0.000288194 0.594569 -0.307672 0.000646816 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0"/>
  </keyframe>
</mujoco>
