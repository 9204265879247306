<!--
  penta5: a five-digit hand authored for dexgrasp from scratch, in the proportions and
  joint ranges of the Shadow Dexterous Hand as Shadow publishes them (its specification
  and technical documentation): four fingers and an opposing thumb, primitives only.
  No third-party model file or text was used; the numbers below are the published
  facts, the geometry and the dynamics are ours.

  Published figures used:
  - finger links (first, middle, ring, little): proximal 45 mm, middle 25 mm, distal
    26 mm; knuckles 22 mm apart; palm about 95 mm from wrist to knuckles, the middle
    finger's knuckle 4 mm higher than the others';
  - thumb links: proximal 38 mm, middle 32 mm, distal 27.5 mm; its base 29 mm above
    the wrist on the first finger's side;
  - finger joints: J4 (abduction) -20 .. 20 deg, J3 (knuckle flexion) -15 .. 90 deg,
    J2 and J1 (middle and distal flexion) 0 .. 90 deg each, J1 coupled to J2 (one
    tendon drives both: Shadow's combined "J0"); the little finger's metacarpal
    J5 0 .. 45 deg (cupping the palm, about an axis tilted 35 deg from the finger);
  - thumb joints: J5 (rotation) -60 .. 60 deg, J4 0 .. 70 deg, J3 -12 .. 12 deg,
    J2 -30 .. 30 deg, J1 -15 .. 90 deg;
  - 24 joints and 20 actuated degrees of freedom with the wrist's two; this hand has
    no wrist (the arm carries it): 22 joints, 18 actuated, the four J1 following J2.

  Ours: the axes of the thumb (J5 turns it about the palm's finger axis, J4, J2, J1
  curl it toward the fingers, J3 turns it sideways), the fingers' diameter (19 mm),
  the masses (palm 0.35 kg; links by their collision volume at 1000 kg/m^3, about
  0.1 kg in all; Shadow's hand without its forearm is lighter than the 4.3 kg of the
  whole unit, whose motors sit in the forearm), and the servos.

  Palm frame (body `p5_palm`, at the origin, identity), as our Allegro's and tri3's, so
  that it mounts on the Sawyer's `hand_mount` the same way: the fingers extend along
  +z from the palm's top edge (z = 0), the palm's inner face is its +x face
  (x = +0.011), and the fingers flex (positive J3, J2, J1) toward +x. Site `p5_palm`
  sits at the centre of that face: local x is the outward palm normal, local z points
  along the fingers. The thumb sits on the +y side (the first finger's), its base on
  the palm's inner face 29 mm above the wrist; at J5 = J4 = 0 it stands straight out
  of the palm (+x), positive J5 turns it toward the little finger (-y), positive J4,
  J2 and J1 curl it toward the fingers (+z).

  Coupling: each finger's J1 follows its J2 through an equality constraint,
  J1 = J2 (polycoef 0 1), so that the distal joint has no actuator of its own and its
  load reaches the J2 servo through the constraint (as the Shadow's tendon carries
  it). An equality rather than a fixed tendon: a tendon actuated on J1 + J2 leaves
  the split between them to the contacts, which synthesis cannot predict; the
  equality makes the coupled configuration the only reachable one, the same in
  synthesis and in physics.

  Servos: position servos (general, affine bias) kp 6 N m/rad, kv 0.25 N m s/rad,
  torque limited to +-1.0 N m, on the 18 actuated joints; joints damping 0.12,
  armature 0.0012 kg m^2 (as tri3). Gravity compensation on every body, through the
  actuators on the actuated joints (actuatorgravcomp) and passive on the coupled J1.
  Fingertips: friction 1.0, condim 4, as our other hands'. The finger knuckles and
  proximal links may overlap the palm's edge when flexed far (the real hand's
  knuckle is shaped for it): those pairs are excluded.
-->
<mujoco model="penta5">
  <compiler angle="radian" autolimits="true"/>

  <asset>
    <material name="p5_palm" rgba="0.16 0.17 0.19 1"/>
    <material name="p5_link" rgba="0.78 0.80 0.83 1"/>
    <material name="p5_thumb" rgba="0.15 0.55 0.45 1"/>
    <material name="p5_tip" rgba="0.06 0.06 0.06 1"/>
  </asset>

  <default>
    <default class="p5">
      <joint axis="0 1 0" damping="0.12" armature="0.0012"
             actuatorgravcomp="true" actuatorfrcrange="-1.0 1.0"/>
      <general gaintype="fixed" biastype="affine" gainprm="6" biasprm="0 -6 -0.25"
               ctrllimited="true" forcelimited="true" forcerange="-1.0 1.0"/>
      <site type="sphere" size="0.004" rgba="0.2 0.8 0.3 0.6" group="5"/>
      <default class="p5_abduct">
        <joint axis="1 0 0"/>
      </default>
      <default class="p5_coupled">
        <joint actuatorgravcomp="false"/>
      </default>
      <default class="p5_link">
        <geom type="capsule" size="0.0095" material="p5_link" density="1000" condim="3" friction="1.0 0.005 0.0001"/>
      </default>
      <default class="p5_thumb">
        <geom type="capsule" size="0.0105" material="p5_thumb" density="1000" condim="3" friction="1.0 0.005 0.0001"/>
      </default>
      <default class="p5_tip">
        <geom type="capsule" size="0.0095" material="p5_tip" density="1000" condim="4" friction="1.0 0.005 0.0001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="p5_palm" childclass="p5" gravcomp="1">
      <geom name="p5_palm_geom" class="p5_link" type="box" material="p5_palm" mass="0.35"
            size="0.011 0.043 0.0475" pos="0 0 -0.0475"/>
      <site name="p5_palm" pos="0.011 0 -0.0475" size="0.005"/>

      <!-- ff: abduction j4, flexion j3, j2 and j1 (j1 follows j2) -->
      <body name="ff_knuckle" pos="0 0.033 0.0" gravcomp="1">
        <joint name="ff_j4" class="p5_abduct" range="-0.349 0.349"/>
        <geom name="ff_knuckle_geom" class="p5_link" type="box" size="0.0095 0.0095 0.0025" pos="0 0 0.0025"/>
        <body name="ff_proximal" pos="0 0 0.005" gravcomp="1">
          <joint name="ff_j3" range="-0.262 1.571"/>
          <geom name="ff_proximal_geom" class="p5_link" fromto="0 0 0.0095 0 0 0.0355"/>
          <body name="ff_middle" pos="0 0 0.045" gravcomp="1">
            <joint name="ff_j2" range="0 1.571"/>
            <geom name="ff_middle_geom" class="p5_link" fromto="0 0 0.0045 0 0 0.0155"/>
            <body name="ff_distal" pos="0 0 0.025" gravcomp="1">
              <joint name="ff_j1" class="p5_coupled" range="0 1.571"/>
              <geom name="ff_tip_geom" class="p5_tip" fromto="0 0 0.005 0 0 0.0165"/>
              <site name="ff_tip" pos="0 0 0.0165"/>
            </body>
          </body>
        </body>
      </body>

      <!-- mf: abduction j4, flexion j3, j2 and j1 (j1 follows j2) -->
      <body name="mf_knuckle" pos="0 0.011 0.004" gravcomp="1">
        <joint name="mf_j4" class="p5_abduct" range="-0.349 0.349"/>
        <geom name="mf_knuckle_geom" class="p5_link" type="box" size="0.0095 0.0095 0.0025" pos="0 0 0.0025"/>
        <body name="mf_proximal" pos="0 0 0.005" gravcomp="1">
          <joint name="mf_j3" range="-0.262 1.571"/>
          <geom name="mf_proximal_geom" class="p5_link" fromto="0 0 0.0095 0 0 0.0355"/>
          <body name="mf_middle" pos="0 0 0.045" gravcomp="1">
            <joint name="mf_j2" range="0 1.571"/>
            <geom name="mf_middle_geom" class="p5_link" fromto="0 0 0.0045 0 0 0.0155"/>
            <body name="mf_distal" pos="0 0 0.025" gravcomp="1">
              <joint name="mf_j1" class="p5_coupled" range="0 1.571"/>
              <geom name="mf_tip_geom" class="p5_tip" fromto="0 0 0.005 0 0 0.0165"/>
              <site name="mf_tip" pos="0 0 0.0165"/>
            </body>
          </body>
        </body>
      </body>

      <!-- rf: abduction j4, flexion j3, j2 and j1 (j1 follows j2) -->
      <body name="rf_knuckle" pos="0 -0.011 0.0" gravcomp="1">
        <joint name="rf_j4" class="p5_abduct" range="-0.349 0.349"/>
        <geom name="rf_knuckle_geom" class="p5_link" type="box" size="0.0095 0.0095 0.0025" pos="0 0 0.0025"/>
        <body name="rf_proximal" pos="0 0 0.005" gravcomp="1">
          <joint name="rf_j3" range="-0.262 1.571"/>
          <geom name="rf_proximal_geom" class="p5_link" fromto="0 0 0.0095 0 0 0.0355"/>
          <body name="rf_middle" pos="0 0 0.045" gravcomp="1">
            <joint name="rf_j2" range="0 1.571"/>
            <geom name="rf_middle_geom" class="p5_link" fromto="0 0 0.0045 0 0 0.0155"/>
            <body name="rf_distal" pos="0 0 0.025" gravcomp="1">
              <joint name="rf_j1" class="p5_coupled" range="0 1.571"/>
              <geom name="rf_tip_geom" class="p5_tip" fromto="0 0 0.005 0 0 0.0165"/>
              <site name="rf_tip" pos="0 0 0.0165"/>
            </body>
          </body>
        </body>
      </body>

      <!-- the little finger's metacarpal, inside the palm: J5 cups it toward the thumb -->
      <body name="lf_metacarpal" pos="0 -0.033 -0.066" gravcomp="1">
        <joint name="lf_j5" axis="0 0.5736 0.8192" range="0 0.785"/>
        <geom name="lf_metacarpal_geom" class="p5_link" type="box" size="0.009 0.0095 0.031"
              pos="0 0 0.033" contype="0" conaffinity="0" group="1"/>
        <!-- lf: abduction j4, flexion j3, j2 and j1 (j1 follows j2) -->
        <body name="lf_knuckle" pos="0 0 0.066" gravcomp="1">
          <joint name="lf_j4" class="p5_abduct" range="-0.349 0.349"/>
          <geom name="lf_knuckle_geom" class="p5_link" type="box" size="0.0095 0.0095 0.0025" pos="0 0 0.0025"/>
          <body name="lf_proximal" pos="0 0 0.005" gravcomp="1">
            <joint name="lf_j3" range="-0.262 1.571"/>
            <geom name="lf_proximal_geom" class="p5_link" fromto="0 0 0.0095 0 0 0.0355"/>
            <body name="lf_middle" pos="0 0 0.045" gravcomp="1">
              <joint name="lf_j2" range="0 1.571"/>
              <geom name="lf_middle_geom" class="p5_link" fromto="0 0 0.0045 0 0 0.0155"/>
              <body name="lf_distal" pos="0 0 0.025" gravcomp="1">
                <joint name="lf_j1" class="p5_coupled" range="0 1.571"/>
                <geom name="lf_tip_geom" class="p5_tip" fromto="0 0 0.005 0 0 0.0165"/>
                <site name="lf_tip" pos="0 0 0.0165"/>
              </body>
            </body>
          </body>
        </body>
      </body>

      <!-- the thumb: J5 and J4 at its base, J3 and J2 at its middle knuckle, J1 at its last -->
      <body name="th_base" pos="0.011 0.034 -0.066" gravcomp="1">
        <joint name="th_j5" axis="0 0 -1" range="-1.047 1.047"/>
        <inertial pos="0 0 0" mass="0.005" diaginertia="4e-7 4e-7 4e-7"/>
        <body name="th_proximal" gravcomp="1">
          <joint name="th_j4" axis="0 -1 0" range="0 1.222"/>
          <geom name="th_proximal_geom" class="p5_thumb" fromto="0.0105 0 0 0.0275 0 0"/>
          <body name="th_hub" pos="0.038 0 0" gravcomp="1">
            <joint name="th_j3" axis="0 0 -1" range="-0.209 0.209"/>
            <inertial pos="0 0 0" mass="0.005" diaginertia="4e-7 4e-7 4e-7"/>
            <body name="th_middle" gravcomp="1">
              <joint name="th_j2" axis="0 -1 0" range="-0.524 0.524"/>
              <geom name="th_middle_geom" class="p5_thumb" fromto="0.0105 0 0 0.0215 0 0"/>
              <body name="th_distal" pos="0.032 0 0" gravcomp="1">
                <joint name="th_j1" axis="0 -1 0" range="-0.262 1.571"/>
                <geom name="th_tip_geom" class="p5_tip" size="0.0105" fromto="0.0105 0 0 0.017 0 0"/>
                <site name="th_tip" pos="0.017 0 0"/>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude name="p5_palm_ff_knuckle" body1="p5_palm" body2="ff_knuckle"/>
    <exclude name="p5_palm_ff_proximal" body1="p5_palm" body2="ff_proximal"/>
    <exclude name="p5_palm_mf_knuckle" body1="p5_palm" body2="mf_knuckle"/>
    <exclude name="p5_palm_mf_proximal" body1="p5_palm" body2="mf_proximal"/>
    <exclude name="p5_palm_rf_knuckle" body1="p5_palm" body2="rf_knuckle"/>
    <exclude name="p5_palm_rf_proximal" body1="p5_palm" body2="rf_proximal"/>
    <exclude name="p5_palm_lf_knuckle" body1="p5_palm" body2="lf_knuckle"/>
    <exclude name="p5_palm_lf_proximal" body1="p5_palm" body2="lf_proximal"/>
    <exclude name="p5_palm_th_proximal" body1="p5_palm" body2="th_proximal"/>
  </contact>

  <equality>
    <joint name="ff_j1_follows_j2" joint1="ff_j1" joint2="ff_j2" polycoef="0 1 0 0 0" solref="0.008 1" solimp="0.95 0.99 0.001"/>
    <joint name="mf_j1_follows_j2" joint1="mf_j1" joint2="mf_j2" polycoef="0 1 0 0 0" solref="0.008 1" solimp="0.95 0.99 0.001"/>
    <joint name="rf_j1_follows_j2" joint1="rf_j1" joint2="rf_j2" polycoef="0 1 0 0 0" solref="0.008 1" solimp="0.95 0.99 0.001"/>
    <joint name="lf_j1_follows_j2" joint1="lf_j1" joint2="lf_j2" polycoef="0 1 0 0 0" solref="0.008 1" solimp="0.95 0.99 0.001"/>
  </equality>

  <actuator>
    <general name="ff_j4" joint="ff_j4" class="p5" ctrlrange="-0.349 0.349"/>
    <general name="ff_j3" joint="ff_j3" class="p5" ctrlrange="-0.262 1.571"/>
    <general name="ff_j2" joint="ff_j2" class="p5" ctrlrange="0 1.571"/>
    <general name="mf_j4" joint="mf_j4" class="p5" ctrlrange="-0.349 0.349"/>
    <general name="mf_j3" joint="mf_j3" class="p5" ctrlrange="-0.262 1.571"/>
    <general name="mf_j2" joint="mf_j2" class="p5" ctrlrange="0 1.571"/>
    <general name="rf_j4" joint="rf_j4" class="p5" ctrlrange="-0.349 0.349"/>
    <general name="rf_j3" joint="rf_j3" class="p5" ctrlrange="-0.262 1.571"/>
    <general name="rf_j2" joint="rf_j2" class="p5" ctrlrange="0 1.571"/>
    <general name="lf_j5" joint="lf_j5" class="p5" ctrlrange="0 0.785"/>
    <general name="lf_j4" joint="lf_j4" class="p5" ctrlrange="-0.349 0.349"/>
    <general name="lf_j3" joint="lf_j3" class="p5" ctrlrange="-0.262 1.571"/>
    <general name="lf_j2" joint="lf_j2" class="p5" ctrlrange="0 1.571"/>
    <general name="th_j5" joint="th_j5" class="p5" ctrlrange="-1.047 1.047"/>
    <general name="th_j4" joint="th_j4" class="p5" ctrlrange="0 1.222"/>
    <general name="th_j3" joint="th_j3" class="p5" ctrlrange="-0.209 0.209"/>
    <general name="th_j2" joint="th_j2" class="p5" ctrlrange="-0.524 0.524"/>
    <general name="th_j1" joint="th_j1" class="p5" ctrlrange="-0.262 1.571"/>
  </actuator>
</mujoco>
