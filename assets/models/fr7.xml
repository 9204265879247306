<!--
  fr7: a 7-DoF arm of ours, authored for dexgrasp from the published kinematic
  figures of the Franka Emika Panda (its modified, Craig-convention DH table, joint
  limits, joint torque limits and link masses). No third-party model file was used.

  Kinematics (modified DH, T_i = RotX(alpha_{i-1}) TransX(a_{i-1}) RotZ(q_i) TransZ(d_i)):
      i   a_{i-1} [m]   d_i [m]   alpha_{i-1}
      1   0             0.333     0
      2   0             0         -pi/2
      3   0             0.316     +pi/2
      4   0.0825        0         +pi/2
      5   -0.0825       0.384     -pi/2
      6   0             0         +pi/2
      7   0.088         0         +pi/2
      flange            0.107     0
  so body i sits at pos (a, -d sin(alpha), d cos(alpha)), quat (cos(alpha/2), sin(alpha/2), 0, 0)
  in body i-1, and every joint axis is its body's local z. Site `fr7_flange` is the flange
  frame. Joint limits [rad]: +-2.8973, +-1.7628, +-2.8973, [-3.0718, -0.0698], +-2.8973,
  [-0.0175, 3.7525], +-2.8973. Torque limits: 87 N m (joints 1-4), 12 N m (5-7).

  Geometry: capsules along the links (the collision shapes; each carries its link's published
  mass, MuJoCo computes the inertias from the shapes) and dark, collision-free bands at the
  joints. The base and link 1 do not collide (MuJoCo's parent filter spares no body fixed to
  the world), as our Sawyer excludes its base and l0; nor do links two apart that meet at a
  joint by construction (3 and 5 at the elbow, 5 and 7 at the wrist).

  Frames: body `fr7_link0` (the base) sits at the origin; a scene places it. At q = 0 the arm
  points straight up (+z).

  Servos and gravity compensation as on our Sawyer (assets/models/sawyer.xml): every body has
  gravcomp="1" routed through the actuators (actuatorgravcomp), so the torque limits bound
  servo and compensation together; position servos (general, affine bias) kp 800 N m/rad,
  kv 80 N m s/rad on joints 1-4 and kp 500, kv 50 on joints 5-7; armature 1 kg m^2, damping 0.1,
  frictionloss 0.3 (joints 1-4) and 0.1 (5-7), like the Sawyer's.
-->
<mujoco model="fr7">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="fr7_white" rgba="0.92 0.92 0.9 1" specular="0.4" shininess="0.5"/>
    <material name="fr7_dark" rgba="0.12 0.12 0.13 1" specular="0.3" shininess="0.4"/>
  </asset>

  <default>
    <default class="fr7">
      <joint axis="0 0 1" armature="1" damping="0.1" frictionloss="0.1" actuatorgravcomp="true"/>
      <general gaintype="fixed" biastype="affine" ctrllimited="true" forcelimited="true"/>
      <default class="fr7_collision">
        <geom type="capsule" group="0" material="fr7_white" condim="3" friction="0.8 0.005 0.0001"/>
      </default>
      <default class="fr7_visual">
        <geom type="cylinder" group="1" contype="0" conaffinity="0" density="0" material="fr7_dark"/>
      </default>
      <default class="fr7_large">
        <joint frictionloss="0.3" actuatorfrcrange="-87 87"/>
        <general gainprm="800" biasprm="0 -800 -80" forcerange="-87 87"/>
      </default>
      <default class="fr7_small">
        <joint frictionloss="0.1" actuatorfrcrange="-12 12"/>
        <general gainprm="500" biasprm="0 -500 -50" forcerange="-12 12"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="fr7_link0" childclass="fr7" gravcomp="1">
      <geom name="fr7_link0_collision" class="fr7_collision" fromto="0 0 0.05 0 0 0.16" size="0.08" mass="0.63"/>

      <body name="fr7_link1" pos="0 0 0.333" gravcomp="1">
        <joint name="fr7_j1" class="fr7_large" range="-2.8973 2.8973"/>
        <geom name="fr7_link1_collision" class="fr7_collision" fromto="0 0 -0.18 0 0 -0.03" size="0.065" mass="4.97"/>
        <geom name="fr7_j1_band" class="fr7_visual" size="0.07 0.01" pos="0 0 -0.19"/>

        <body name="fr7_link2" quat="0.7071068 -0.7071068 0 0" gravcomp="1">
          <joint name="fr7_j2" class="fr7_large" range="-1.7628 1.7628"/>
          <geom name="fr7_link2_collision" class="fr7_collision" fromto="0 0 0 0 -0.19 0" size="0.065" mass="0.65"/>
          <geom name="fr7_j2_band" class="fr7_visual" size="0.07 0.075"/>

          <body name="fr7_link3" pos="0 -0.316 0" quat="0.7071068 0.7071068 0 0" gravcomp="1">
            <joint name="fr7_j3" class="fr7_large" range="-2.8973 2.8973"/>
            <geom name="fr7_link3_collision" class="fr7_collision" fromto="0 0 -0.12 0 0 -0.03" size="0.06" mass="2.4"/>
            <geom name="fr7_link3_elbow" class="fr7_collision" fromto="0 0 0 0.0825 0 0" size="0.055" mass="0.83"/>

            <body name="fr7_link4" pos="0.0825 0 0" quat="0.7071068 0.7071068 0 0" gravcomp="1">
              <joint name="fr7_j4" class="fr7_large" range="-3.0718 -0.0698"/>
              <geom name="fr7_link4_collision" class="fr7_collision" fromto="0 0 0 -0.0825 0.1 0" size="0.055" mass="3.59"/>
              <geom name="fr7_j4_band" class="fr7_visual" size="0.06 0.065"/>

              <body name="fr7_link5" pos="-0.0825 0.384 0" quat="0.7071068 -0.7071068 0 0" gravcomp="1">
                <joint name="fr7_j5" class="fr7_small" range="-2.8973 2.8973"/>
                <geom name="fr7_link5_collision" class="fr7_collision" fromto="0 0 -0.27 0 0 -0.05" size="0.05" mass="1.23"/>
                <geom name="fr7_j5_band" class="fr7_visual" size="0.055 0.01" pos="0 0 -0.27"/>

                <body name="fr7_link6" quat="0.7071068 0.7071068 0 0" gravcomp="1">
                  <joint name="fr7_j6" class="fr7_small" range="-0.0175 3.7525"/>
                  <geom name="fr7_link6_collision" class="fr7_collision" fromto="0 0 0 0.088 0 0" size="0.05" mass="1.67"/>
                  <geom name="fr7_j6_band" class="fr7_visual" size="0.055 0.06"/>

                  <body name="fr7_link7" pos="0.088 0 0" quat="0.7071068 0.7071068 0 0" gravcomp="1">
                    <joint name="fr7_j7" class="fr7_small" range="-2.8973 2.8973"/>
                    <geom name="fr7_link7_collision" class="fr7_collision" fromto="0 0 -0.04 0 0 0.05" size="0.045" mass="0.74"/>
                    <geom name="fr7_flange_disc" class="fr7_visual" size="0.035 0.005" pos="0 0 0.102"/>
                    <site name="fr7_flange" pos="0 0 0.107" size="0.005" rgba="0 1 0 0.5" group="5"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude name="fr7_base_link1" body1="fr7_link0" body2="fr7_link1"/>
    <exclude name="fr7_elbow" body1="fr7_link3" body2="fr7_link5"/>
    <exclude name="fr7_wrist" body1="fr7_link5" body2="fr7_link7"/>
  </contact>

  <actuator>
    <general name="fr7_j1" joint="fr7_j1" class="fr7_large" ctrlrange="-2.8973 2.8973"/>
    <general name="fr7_j2" joint="fr7_j2" class="fr7_large" ctrlrange="-1.7628 1.7628"/>
    <general name="fr7_j3" joint="fr7_j3" class="fr7_large" ctrlrange="-2.8973 2.8973"/>
    <general name="fr7_j4" joint="fr7_j4" class="fr7_large" ctrlrange="-3.0718 -0.0698"/>
    <general name="fr7_j5" joint="fr7_j5" class="fr7_small" ctrlrange="-2.8973 2.8973"/>
    <general name="fr7_j6" joint="fr7_j6" class="fr7_small" ctrlrange="-0.0175 3.7525"/>
    <general name="fr7_j7" joint="fr7_j7" class="fr7_small" ctrlrange="-2.8973 2.8973"/>
  </actuator>
</mujoco>
