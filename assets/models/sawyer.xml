<!--
  Sawyer 7-DoF arm (Rethink Robotics), authored for dexgrasp from the published
  kinematic and inertial figures (shared/reference/robots.md). Geometry is made of
  primitives: red capsules for the links (these are also the collision shapes) and
  dark, collision-free bands at the joints.

  Frames: body `base` sits at the origin with identity orientation; a scene places it
  (e.g. by attaching this spec at a site). Every joint axis is the body's local z.

  Gravity compensation: every arm body has gravcomp="1". A real Sawyer's joint
  controller compensates the arm's weight, so its position loop only corrects the
  residual error; without this the kp 800 / 500 servos would sag by (gravity torque / kp),
  several millimetres at the hand. The joints also set actuatorgravcomp="true": the
  compensating torque is then accounted as actuator force (qfrc_actuator) rather than
  as a free passive force, and it shares the joint's actuatorfrcrange with the servo,
  so the motors' torque budget (+-80 / +-40 / +-9 N m) bounds servo + gravity
  compensation together, as on the robot. Anything the arm carries that is not
  compensated (a grasped object) must be held by the servos within that budget.
-->
<mujoco model="sawyer">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="sawyer_red" rgba="0.72 0.06 0.06 1" specular="0.4" shininess="0.5"/>
    <material name="sawyer_dark" rgba="0.12 0.12 0.13 1" specular="0.3" shininess="0.4"/>
    <material name="sawyer_grey" rgba="0.45 0.45 0.47 1" specular="0.3" shininess="0.3"/>
    <material name="sawyer_screen" rgba="0.05 0.05 0.07 1" specular="0.8" shininess="0.9"/>
    <material name="sawyer_face" rgba="0.25 0.55 0.75 1" emission="0.3"/>
  </asset>

  <default>
    <default class="sawyer">
      <joint axis="0 0 1" armature="1" damping="0.1" frictionloss="0.1" actuatorgravcomp="true"/>
      <general gaintype="fixed" biastype="affine" ctrllimited="true" forcelimited="true"/>
      <default class="sawyer_collision">
        <geom type="capsule" group="0" material="sawyer_red" condim="3" friction="0.8 0.005 0.0001"/>
      </default>
      <default class="sawyer_visual">
        <geom type="cylinder" group="1" contype="0" conaffinity="0" density="0" material="sawyer_dark"/>
      </default>
      <default class="sawyer_large">
        <joint frictionloss="0.3"/>
        <general gainprm="800" biasprm="0 -800 -80"/>
      </default>
      <default class="sawyer_small">
        <joint frictionloss="0.1"/>
        <general gainprm="500" biasprm="0 -500 -50"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="sawyer" gravcomp="1">
      <inertial pos="-0.0006241 -0.000028 0.065404" mass="2.0687"
                fullinertia="0.0067599 0.0067877 0.0074031 -4.2e-5 -6.2e-7 1.59e-5"/>
      <!-- base housing: visual only (the reference gives no collision shape for it) -->
      <geom name="base_visual" class="sawyer_visual" size="0.085 0.04" pos="0 0 0.04"/>
      <geom name="base_ring" class="sawyer_visual" size="0.09 0.006" pos="0 0 0.074" material="sawyer_grey"/>

      <body name="right_l0" pos="0 0 0.08" gravcomp="1">
        <inertial pos="0.0243645 0.0109688 0.143631" mass="5.3213"
                  quat="0.894821 0.0089945 -0.17028 0.412576"
                  diaginertia="0.0651599 0.0510954 0.0186221"/>
        <joint name="right_j0" class="sawyer_large" range="-3.0503 3.0503" actuatorfrcrange="-80 80"/>
        <geom name="right_l0_collision" class="sawyer_collision" fromto="0 0 -0.005 0 0 0.25" size="0.07"/>
        <geom name="right_j0_band" class="sawyer_visual" size="0.074 0.012" pos="0 0 0.012"/>
        <!-- shoulder housing that carries joint 1 (visual) -->
        <geom name="right_l0_shoulder" class="sawyer_visual" type="capsule" material="sawyer_red"
              fromto="0 0 0.237 0.081 0.05 0.237" size="0.06"/>

        <body name="head" pos="0 0 0.2965" gravcomp="1">
          <inertial pos="0.00532 -0.0000265 0.1021" mass="1.5795"
                    diaginertia="0.0118334 0.00827097 0.00496582"/>
          <geom name="head_collision" class="sawyer_collision" fromto="-0.005 0 0.02 -0.005 0 0.205"
                size="0.04" material="sawyer_dark"/>
          <geom name="head_screen" class="sawyer_collision" type="box" size="0.01 0.13 0.08"
                pos="0.025 0 0.1" material="sawyer_screen"/>
          <geom name="head_face" class="sawyer_visual" type="box" size="0.0005 0.11 0.06"
                pos="0.0355 0 0.1" material="sawyer_face"/>
        </body>

        <body name="right_l1" pos="0.081 0.05 0.237" quat="0.5 -0.5 0.5 0.5" gravcomp="1">
          <inertial pos="-0.0030849 -0.026811 0.092521" mass="4.505"
                    quat="0.424888 0.891987 0.132364 -0.0794294"
                    diaginertia="0.0224339 0.0221624 0.00970971"/>
          <joint name="right_j1" class="sawyer_large" range="-3.8095 2.2736" actuatorfrcrange="-80 80"/>
          <geom name="right_l1_collision" class="sawyer_collision" fromto="0 0 -0.06 0 0 0.13" size="0.068"/>
          <geom name="right_j1_band" class="sawyer_visual" size="0.072 0.014" pos="0 0 0"/>
          <!-- elbow-offset housing that carries joint 2 (visual) -->
          <geom name="right_l1_arm" class="sawyer_visual" type="capsule" material="sawyer_red"
                fromto="0 0 0.1425 0 -0.1 0.1425" size="0.055"/>

          <body name="right_l2" pos="0 -0.14 0.1425" quat="0.7071068 0.7071068 0 0" gravcomp="1">
            <inertial pos="-0.00016 -0.014967 0.13582" mass="1.745"
                      quat="0.707831 -0.0524761 0.0516006 0.702537"
                      diaginertia="0.0257928 0.025506 0.00292516"/>
            <joint name="right_j2" class="sawyer_large" range="-3.0426 3.0426" actuatorfrcrange="-40 40"/>
            <geom name="right_l2_collision" class="sawyer_collision" fromto="0 0 -0.15 0 0 0.26" size="0.055"/>
            <geom name="right_j2_band" class="sawyer_visual" size="0.059 0.012" pos="0 0 -0.01"/>
            <geom name="right_l2_elbow" class="sawyer_visual" type="capsule" material="sawyer_red"
                  fromto="0 0 0.26 0 -0.042 0.26" size="0.052"/>

            <body name="right_l3" pos="0 -0.042 0.26" quat="0.7071068 -0.7071068 0 0" gravcomp="1">
              <inertial pos="-0.0048135 -0.0281 -0.084154" mass="2.5097"
                        quat="0.902999 0.385391 -0.0880901 0.168247"
                        diaginertia="0.0102404 0.0096997 0.00369622"/>
              <joint name="right_j3" class="sawyer_large" range="-3.0439 3.0439" actuatorfrcrange="-40 40"/>
              <geom name="right_l3_collision" class="sawyer_collision" fromto="0 0 -0.115 0 0 0.03" size="0.055"/>
              <geom name="right_j3_band" class="sawyer_visual" size="0.059 0.012" pos="0 0 0"/>
              <geom name="right_l3_forearm" class="sawyer_visual" type="capsule" material="sawyer_red"
                    fromto="0 0 -0.1265 0 -0.125 -0.1265" size="0.048"/>

              <body name="right_l4" pos="0 -0.125 -0.1265" quat="0.7071068 0.7071068 0 0" gravcomp="1">
                <inertial pos="-0.00188917 0.00689948 0.134095" mass="1.1136"
                          quat="0.803247 0.031244 -0.0298409 0.594077"
                          diaginertia="0.0136555 0.0135498 0.00127385"/>
                <joint name="right_j4" class="sawyer_small" range="-2.9761 2.9761" actuatorfrcrange="-9 9"/>
                <geom name="right_l4_collision" class="sawyer_collision" fromto="0 0 -0.13 0 0 0.27" size="0.045"/>
                <geom name="right_j4_band" class="sawyer_visual" size="0.049 0.01" pos="0 0 -0.02"/>
                <geom name="right_l4_wrist" class="sawyer_visual" type="capsule" material="sawyer_red"
                      fromto="0 0 0.275 0 0.031 0.275" size="0.043"/>

                <body name="right_l5" pos="0 0.031 0.275" quat="0.7071068 -0.7071068 0 0" gravcomp="1">
                  <inertial pos="0.0061133 -0.023697 0.076416" mass="1.5625"
                            quat="0.404076 0.9135 0.0473125 0.00158335"
                            diaginertia="0.00474131 0.00422857 0.00190672"/>
                  <joint name="right_j5" class="sawyer_small" range="-2.9761 2.9761" actuatorfrcrange="-9 9"/>
                  <geom name="right_l5_collision" class="sawyer_collision" fromto="0 0 -0.02 0 0 0.1" size="0.045"/>
                  <geom name="right_l5_collision2" class="sawyer_collision" fromto="0 0 0.105 0 -0.082 0.105" size="0.045"/>
                  <geom name="right_j5_band" class="sawyer_visual" size="0.049 0.01" pos="0 0 0"/>

                  <body name="right_l6" pos="0 -0.11 0.1053" quat="0.06162 0.06163 -0.70442 0.70442" gravcomp="1">
                    <inertial pos="-0.0000081 0.0085838 -0.0049566" mass="0.3292"
                              quat="0.479044 0.515636 -0.513069 0.491321"
                              diaginertia="0.000360268 0.000311078 0.000214984"/>
                    <joint name="right_j6" class="sawyer_small" range="-4.7124 4.7124" actuatorfrcrange="-9 9"/>
                    <geom name="right_l6_collision" class="sawyer_collision" type="cylinder" size="0.045 0.02"
                          material="sawyer_dark"/>
                    <geom name="right_l6_flange" class="sawyer_visual" size="0.035 0.005" pos="0 0 0.025"
                          material="sawyer_grey"/>
                    <!-- where the hand's palm frame goes: l6 frame moved 0.11 along l6 z -->
                    <site name="hand_mount" pos="0 0 0.11" size="0.005" rgba="0 1 0 0.5" group="5"/>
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
    <exclude name="sawyer_base_l0" body1="base" body2="right_l0"/>
  </contact>

  <actuator>
    <general name="right_j0" joint="right_j0" class="sawyer_large" ctrlrange="-3.0503 3.0503" forcerange="-80 80"/>
    <general name="right_j1" joint="right_j1" class="sawyer_large" ctrlrange="-3.8095 2.2736" forcerange="-80 80"/>
    <general name="right_j2" joint="right_j2" class="sawyer_large" ctrlrange="-3.0426 3.0426" forcerange="-40 40"/>
    <general name="right_j3" joint="right_j3" class="sawyer_large" ctrlrange="-3.0439 3.0439" forcerange="-40 40"/>
    <general name="right_j4" joint="right_j4" class="sawyer_small" ctrlrange="-2.9761 2.9761" forcerange="-9 9"/>
    <general name="right_j5" joint="right_j5" class="sawyer_small" ctrlrange="-2.9761 2.9761" forcerange="-9 9"/>
    <general name="right_j6" joint="right_j6" class="sawyer_small" ctrlrange="-4.7124 4.7124" forcerange="-9 9"/>
  </actuator>
</mujoco>
