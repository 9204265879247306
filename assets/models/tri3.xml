<!--
  tri3: a three-digit hand authored for dexgrasp from scratch, in the proportions of
  published three-finger grippers (Barrett BH8, Robotiq 3F): two fingers side by side
  that spread about the palm normal, and one opposing thumb.
  Primitive geometry only; every geom but the knuckle markers collides.

  Palm frame (body `tri_palm`, at the origin, identity), as our Allegro's, so that it
  mounts on the Sawyer's `hand_mount` the same way: the fingers extend along +z from
  the palm's top edge (z = 0), the palm's inner face is its +x face (x = +0.012), and
  the fingers flex (positive flexion) toward +x. Site `tri_palm` sits at the centre of
  that face: local x is the outward palm normal, local z points along the fingers.
  The thumb stands out of the palm's face at its lower end (z = -0.075) along +x and
  curls toward +z, toward the fingers: it opposes them across the palm's face.

  Sizes: palm 0.024 x 0.08 x 0.10 m; fingers 0.050 + 0.040 m links with a 0.011 m
  fingertip capsule, 0.07 m apart; thumb 0.050 + 0.040 m. Masses: palm 0.40 kg, links
  by their collision volume at 800 kg/m^3 (about 0.09 kg in all).

  Servos: position servos (general, affine bias) kp 6 N m/rad, kv 0.25 N m s/rad,
  torque limited to +-1.0 N m; joints damping 0.12, armature 0.0012 kg m^2.
  Gravity compensation on every body, through the actuators. Fingertips: friction
  1.0, condim 4, as our Allegro's.
-->
<mujoco model="tri3">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="tri_palm" rgba="0.25 0.27 0.30 1"/>
    <material name="tri_link" rgba="0.80 0.82 0.85 1"/>
    <material name="tri_thumb" rgba="0.85 0.45 0.15 1"/>
    <material name="tri_tip" rgba="0.06 0.06 0.06 1"/>
  </asset>

  <default>
    <default class="tri">
      <joint axis="0 1 0" damping="0.12" armature="0.0012"
             actuatorgravcomp="true" actuatorfrcrange="-1.0 1.0"/>
      <general gaintype="fixed" biastype="affine" gainprm="6" biasprm="0 -6 -0.25"
               ctrllimited="true" forcelimited="true" forcerange="-1.0 1.0"/>
      <site type="sphere" size="0.004" rgba="0.2 0.8 0.3 0.6" group="5"/>
      <default class="tri_link">
        <geom type="box" material="tri_link" density="800" condim="3" friction="1.0 0.005 0.0001"/>
      </default>
      <default class="tri_tip">
        <geom type="capsule" material="tri_tip" density="800" condim="4" friction="1.0 0.005 0.0001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="tri_palm" childclass="tri" gravcomp="1">
      <geom name="tri_palm_geom" class="tri_link" material="tri_palm" mass="0.40"
            size="0.012 0.04 0.05" pos="0 0 -0.05"/>
      <site name="tri_palm" pos="0.012 0 -0.05" size="0.005"/>

      <!-- finger A, on the +y side -->
      <body name="a_base" pos="0 0.035 0" gravcomp="1">
        <joint name="a_spread" axis="1 0 0" range="-0.35 0.35"/>
        <geom name="a_base_geom" class="tri_link" size="0.011 0.012 0.006" pos="0 0 0.006"/>
        <body name="a_proximal" pos="0 0 0.012" gravcomp="1">
          <joint name="a_flex1" range="-0.1 1.6"/>
          <geom name="a_proximal_geom" class="tri_link" size="0.01 0.012 0.025" pos="0 0 0.025"/>
          <body name="a_distal" pos="0 0 0.05" gravcomp="1">
            <joint name="a_flex2" range="-0.1 1.6"/>
            <geom name="a_distal_geom" class="tri_link" size="0.01 0.012 0.014" pos="0 0 0.014"/>
            <geom name="a_tip_geom" class="tri_tip" size="0.011 0.006" pos="0 0 0.034"/>
            <site name="a_tip" pos="0 0 0.045"/>
          </body>
        </body>
      </body>

      <!-- finger B, on the -y side -->
      <body name="b_base" pos="0 -0.035 0" gravcomp="1">
        <joint name="b_spread" axis="1 0 0" range="-0.35 0.35"/>
        <geom name="b_base_geom" class="tri_link" size="0.011 0.012 0.006" pos="0 0 0.006"/>
        <body name="b_proximal" pos="0 0 0.012" gravcomp="1">
          <joint name="b_flex1" range="-0.1 1.6"/>
          <geom name="b_proximal_geom" class="tri_link" size="0.01 0.012 0.025" pos="0 0 0.025"/>
          <body name="b_distal" pos="0 0 0.05" gravcomp="1">
            <joint name="b_flex2" range="-0.1 1.6"/>
            <geom name="b_distal_geom" class="tri_link" size="0.01 0.012 0.014" pos="0 0 0.014"/>
            <geom name="b_tip_geom" class="tri_tip" size="0.011 0.006" pos="0 0 0.034"/>
            <site name="b_tip" pos="0 0 0.045"/>
          </body>
        </body>
      </body>

      <!-- the thumb, standing out of the palm's face at its lower end, curling toward the fingers -->
      <body name="t_proximal" pos="0.012 0 -0.075" gravcomp="1">
        <joint name="t_flex1" axis="0 -1 0" range="-0.3 1.8"/>
        <geom name="t_proximal_geom" class="tri_link" material="tri_thumb" size="0.025 0.013 0.01" pos="0.025 0 0"/>
        <body name="t_distal" pos="0.05 0 0" gravcomp="1">
          <joint name="t_flex2" axis="0 -1 0" range="-0.1 1.6"/>
          <geom name="t_distal_geom" class="tri_link" material="tri_thumb" size="0.014 0.013 0.01" pos="0.014 0 0"/>
          <geom name="t_tip_geom" class="tri_tip" size="0.012 0.006" pos="0.034 0 0" zaxis="1 0 0"/>
          <site name="t_tip" pos="0.046 0 0"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="a_spread" joint="a_spread" class="tri" ctrlrange="-0.35 0.35"/>
    <general name="a_flex1" joint="a_flex1" class="tri" ctrlrange="-0.1 1.6"/>
    <general name="a_flex2" joint="a_flex2" class="tri" ctrlrange="-0.1 1.6"/>
    <general name="b_spread" joint="b_spread" class="tri" ctrlrange="-0.35 0.35"/>
    <general name="b_flex1" joint="b_flex1" class="tri" ctrlrange="-0.1 1.6"/>
    <general name="b_flex2" joint="b_flex2" class="tri" ctrlrange="-0.1 1.6"/>
    <general name="t_flex1" joint="t_flex1" class="tri" ctrlrange="-0.3 1.8"/>
    <general name="t_flex2" joint="t_flex2" class="tri" ctrlrange="-0.1 1.6"/>
  </actuator>
</mujoco>
