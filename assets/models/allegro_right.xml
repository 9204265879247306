<!--
  Allegro Hand (right), authored for dexgrasp from the published kinematic figures
  (shared/reference/robots.md). Primitive geometry: the boxes and fingertip capsules
  are the collision shapes; small dark cylinders at the knuckles are visual only.

  Palm frame (body `palm`, at the origin, identity): fingers extend along +z, the
  palm's flat face is normal to x, and the fingers flex (positive j1..j3) toward +x,
  so the inner (grasping) face of the palm is the +x face of the palm box, at
  x = +0.0111. Site `palm` sits at the centre of that face with the palm body's
  orientation: its local x is the outward palm normal (palm -> object), its local z
  points along the fingers. The thumb sits on the +y side (index side).

  Masses: palm 0.351 kg; the finger and thumb links take the remaining 0.317 kg in
  proportion to their collision volume (uniform density 846.04 kg/m^3), and
  MuJoCo computes their inertias from those shapes. Whole hand 0.668 kg.

  Servos: position servos (general, affine bias) kp 5 N m/rad, kv 0.2 N m s/rad,
  torque limited to +-0.7 N m (the Allegro motors' rated joint torque). The joints
  have damping 0.1 and armature 0.001 kg m^2 (reflected rotor inertia of a geared
  motor), so a finger is overdamped (no overshoot) and closes 0 -> 0.8 rad in about
  0.2 s, torque-limited at first. No frictionloss: 0.001 N m of dry friction was
  under 0.2 % of the squeeze, changed no lift or 6/6 verdict in 200 randomised trials, and cost a
  constraint row per joint (16 of the 47 rows while holding a cube; without these
  and the arm's 7, a step took 94 instead of 119 us). kp 5 makes a servo commanded 0.1 rad past
  contact push with 0.5 N m: about 3 N at the fingertip from the proximal joint alone,
  about 5 N when all three flexion joints are commanded past contact; the servo is
  linear up to 0.14 rad past contact and saturates at +-0.7 N m beyond. (Stable at
  a 2 ms step for any kp up to at least 100.)
  Gravity compensation: all hand bodies have gravcomp="1" (the Allegro driver
  compensates gravity); routed through the actuators (actuatorgravcomp) like the arm's,
  so it shares each joint's torque budget.

  Fingertips: friction 1.0 (rubber-like), condim 4 (adds torsional friction about the
  contact normal, 5 mm patch, so a two- or three-point pinch resists spinning the
  object) but no rolling friction, so a ball can still roll where nothing holds it.
-->
<mujoco model="allegro_right">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="allegro_palm" rgba="0.22 0.22 0.24 1" specular="0.3" shininess="0.3"/>
    <material name="allegro_link" rgba="0.88 0.88 0.86 1" specular="0.3" shininess="0.3"/>
    <material name="allegro_thumb" rgba="0.20 0.45 0.80 1" specular="0.3" shininess="0.3"/>
    <material name="allegro_tip" rgba="0.05 0.05 0.05 1" specular="0.1" shininess="0.1"/>
    <material name="allegro_knuckle" rgba="0.35 0.35 0.37 1"/>
  </asset>

  <default>
    <default class="allegro">
      <joint axis="0 1 0" damping="0.1" armature="0.001"
             actuatorgravcomp="true" actuatorfrcrange="-0.7 0.7"/>
      <general gaintype="fixed" biastype="affine" gainprm="5" biasprm="0 -5 -0.2"
               ctrllimited="true" forcelimited="true" forcerange="-0.7 0.7"/>
      <site type="sphere" size="0.004" rgba="1 0.3 0.1 0.6" group="5"/>
      <default class="allegro_abduct">
        <joint axis="0 0 1"/>
      </default>
      <default class="allegro_flex">
        <joint axis="0 1 0"/>
      </default>
      <default class="allegro_link">
        <geom type="box" group="0" material="allegro_link" density="846.04" condim="3"
              friction="1.0 0.005 0.0001"/>
      </default>
      <default class="allegro_thumb_link">
        <geom type="box" group="0" material="allegro_thumb" density="846.04" condim="3"
              friction="1.0 0.005 0.0001"/>
      </default>
      <default class="allegro_tip">
        <geom type="capsule" group="0" material="allegro_tip" density="846.04" condim="4"
              friction="1.0 0.005 0.0001"/>
      </default>
      <default class="allegro_knuckle">
        <geom type="cylinder" group="1" contype="0" conaffinity="0" density="0"
              material="allegro_knuckle" size="0.0105 0.0141" zaxis="0 1 0"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="palm" childclass="allegro" gravcomp="1">
      <geom name="palm_geom" class="allegro_link" material="allegro_palm" mass="0.351"
            size="0.0204 0.0565 0.0475" pos="-0.0093 0 -0.0475"/>
      <!-- centre of the palm's inner face; x = palm normal (outward), z = along the fingers -->
      <site name="palm" pos="0.0111 0 -0.0475" size="0.005"/>

      <!-- index finger -->
      <body name="ff_base" pos="0 0.0435 -0.001542" quat="0.999048 -0.0436194 0 0" gravcomp="1">
        <joint name="ff_j0" class="allegro_abduct" range="-0.47 0.47"/>
        <geom name="ff_base_geom" class="allegro_link" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <geom name="ff_j0_knuckle" class="allegro_knuckle" pos="0 0 0.0164"/>
        <body name="ff_proximal" pos="0 0 0.0164" gravcomp="1">
          <joint name="ff_j1" class="allegro_flex" range="-0.196 1.61"/>
          <geom name="ff_proximal_geom" class="allegro_link" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <geom name="ff_j2_knuckle" class="allegro_knuckle" pos="0 0 0.054"/>
          <body name="ff_medial" pos="0 0 0.054" gravcomp="1">
            <joint name="ff_j2" class="allegro_flex" range="-0.174 1.709"/>
            <geom name="ff_medial_geom" class="allegro_link" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <geom name="ff_j3_knuckle" class="allegro_knuckle" pos="0 0 0.0384"/>
            <body name="ff_distal" pos="0 0 0.0384" gravcomp="1">
              <joint name="ff_j3" class="allegro_flex" range="-0.227 1.618"/>
              <geom name="ff_distal_geom" class="allegro_link" size="0.0098 0.01375 0.008" pos="0 0 0.008"/>
              <geom name="ff_tip_geom" class="allegro_tip" size="0.012 0.01" pos="0 0 0.019"/>
              <site name="ff_tip" pos="0 0 0.028"/>
            </body>
          </body>
        </body>
      </body>
      <!-- middle finger -->
      <body name="mf_base" pos="0 0 0.0007" gravcomp="1">
        <joint name="mf_j0" class="allegro_abduct" range="-0.47 0.47"/>
        <geom name="mf_base_geom" class="allegro_link" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <geom name="mf_j0_knuckle" class="allegro_knuckle" pos="0 0 0.0164"/>
        <body name="mf_proximal" pos="0 0 0.0164" gravcomp="1">
          <joint name="mf_j1" class="allegro_flex" range="-0.196 1.61"/>
          <geom name="mf_proximal_geom" class="allegro_link" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <geom name="mf_j2_knuckle" class="allegro_knuckle" pos="0 0 0.054"/>
          <body name="mf_medial" pos="0 0 0.054" gravcomp="1">
            <joint name="mf_j2" class="allegro_flex" range="-0.174 1.709"/>
            <geom name="mf_medial_geom" class="allegro_link" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <geom name="mf_j3_knuckle" class="allegro_knuckle" pos="0 0 0.0384"/>
            <body name="mf_distal" pos="0 0 0.0384" gravcomp="1">
              <joint name="mf_j3" class="allegro_flex" range="-0.227 1.618"/>
              <geom name="mf_distal_geom" class="allegro_link" size="0.0098 0.01375 0.008" pos="0 0 0.008"/>
              <geom name="mf_tip_geom" class="allegro_tip" size="0.012 0.01" pos="0 0 0.019"/>
              <site name="mf_tip" pos="0 0 0.028"/>
            </body>
          </body>
        </body>
      </body>
      <!-- ring finger -->
      <body name="rf_base" pos="0 -0.0435 -0.001542" quat="0.999048 0.0436194 0 0" gravcomp="1">
        <joint name="rf_j0" class="allegro_abduct" range="-0.47 0.47"/>
        <geom name="rf_base_geom" class="allegro_link" size="0.0098 0.01375 0.0082" pos="0 0 0.0082"/>
        <geom name="rf_j0_knuckle" class="allegro_knuckle" pos="0 0 0.0164"/>
        <body name="rf_proximal" pos="0 0 0.0164" gravcomp="1">
          <joint name="rf_j1" class="allegro_flex" range="-0.196 1.61"/>
          <geom name="rf_proximal_geom" class="allegro_link" size="0.0098 0.01375 0.027" pos="0 0 0.027"/>
          <geom name="rf_j2_knuckle" class="allegro_knuckle" pos="0 0 0.054"/>
          <body name="rf_medial" pos="0 0 0.054" gravcomp="1">
            <joint name="rf_j2" class="allegro_flex" range="-0.174 1.709"/>
            <geom name="rf_medial_geom" class="allegro_link" size="0.0098 0.01375 0.0192" pos="0 0 0.0192"/>
            <geom name="rf_j3_knuckle" class="allegro_knuckle" pos="0 0 0.0384"/>
            <body name="rf_distal" pos="0 0 0.0384" gravcomp="1">
              <joint name="rf_j3" class="allegro_flex" range="-0.227 1.618"/>
              <geom name="rf_distal_geom" class="allegro_link" size="0.0098 0.01375 0.008" pos="0 0 0.008"/>
              <geom name="rf_tip_geom" class="allegro_tip" size="0.012 0.01" pos="0 0 0.019"/>
              <site name="rf_tip" pos="0 0 0.028"/>
            </body>
          </body>
        </body>
      </body>

      <!-- thumb -->
      <body name="th_base" pos="-0.0182 0.019333 -0.045987" quat="0.477714 -0.521334 -0.521334 -0.477714" gravcomp="1">
        <joint name="th_j0" class="allegro" axis="-1 0 0" range="0.263 1.396"/>
        <geom name="th_base_geom" class="allegro_thumb_link" size="0.0179 0.017 0.02275" pos="-0.0179 0.009 0.0145"/>
        <body name="th_proximal" pos="-0.027 0.005 0.0399" gravcomp="1">
          <joint name="th_j1" class="allegro_abduct" range="-0.105 1.163"/>
          <geom name="th_proximal_geom" class="allegro_thumb_link" size="0.0098 0.01375 0.00885" pos="0 0 0.00885"/>
          <geom name="th_j2_knuckle" class="allegro_knuckle" pos="0 0 0.0177"/>
          <body name="th_medial" pos="0 0 0.0177" gravcomp="1">
            <joint name="th_j2" class="allegro_flex" range="-0.189 1.644"/>
            <geom name="th_medial_geom" class="allegro_thumb_link" size="0.0098 0.01375 0.0257" pos="0 0 0.0257"/>
            <geom name="th_j3_knuckle" class="allegro_knuckle" pos="0 0 0.0514"/>
            <body name="th_distal" pos="0 0 0.0514" gravcomp="1">
              <joint name="th_j3" class="allegro_flex" range="-0.162 1.719"/>
              <geom name="th_distal_geom" class="allegro_thumb_link" size="0.0098 0.01375 0.0157" pos="0 0 0.0157"/>
              <geom name="th_tip_geom" class="allegro_tip" size="0.012 0.008" pos="0 0 0.035"/>
              <site name="th_tip" pos="0 0 0.044"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude name="allegro_palm_ff_base" body1="palm" body2="ff_base"/>
    <exclude name="allegro_palm_mf_base" body1="palm" body2="mf_base"/>
    <exclude name="allegro_palm_rf_base" body1="palm" body2="rf_base"/>
    <exclude name="allegro_palm_th_proximal" body1="palm" body2="th_proximal"/>
    <!-- th_base is the palm's child, which MuJoCo filters anyway once the palm hangs on a
         moving body; this keeps the (deliberately overlapping) thumb base quiet also when
         the hand is welded directly to the world. -->
    <exclude name="allegro_palm_th_base" body1="palm" body2="th_base"/>
  </contact>

  <actuator>
    <general name="ff_j0" joint="ff_j0" class="allegro" ctrlrange="-0.47 0.47"/>
    <general name="ff_j1" joint="ff_j1" class="allegro" ctrlrange="-0.196 1.61"/>
    <general name="ff_j2" joint="ff_j2" class="allegro" ctrlrange="-0.174 1.709"/>
    <general name="ff_j3" joint="ff_j3" class="allegro" ctrlrange="-0.227 1.618"/>
    <general name="mf_j0" joint="mf_j0" class="allegro" ctrlrange="-0.47 0.47"/>
    <general name="mf_j1" joint="mf_j1" class="allegro" ctrlrange="-0.196 1.61"/>
    <general name="mf_j2" joint="mf_j2" class="allegro" ctrlrange="-0.174 1.709"/>
    <general name="mf_j3" joint="mf_j3" class="allegro" ctrlrange="-0.227 1.618"/>
    <general name="rf_j0" joint="rf_j0" class="allegro" ctrlrange="-0.47 0.47"/>
    <general name="rf_j1" joint="rf_j1" class="allegro" ctrlrange="-0.196 1.61"/>
    <general name="rf_j2" joint="rf_j2" class="allegro" ctrlrange="-0.174 1.709"/>
    <general name="rf_j3" joint="rf_j3" class="allegro" ctrlrange="-0.227 1.618"/>
    <general name="th_j0" joint="th_j0" class="allegro" ctrlrange="0.263 1.396"/>
    <general name="th_j1" joint="th_j1" class="allegro" ctrlrange="-0.105 1.163"/>
    <general name="th_j2" joint="th_j2" class="allegro" ctrlrange="-0.189 1.644"/>
    <general name="th_j3" joint="th_j3" class="allegro" ctrlrange="-0.162 1.719"/>
  </actuator>
</mujoco>
