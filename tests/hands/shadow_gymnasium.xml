<!-- dexgrasp's wrapper (ours) around the Shadow Dexterous Hand of PyPI's
     gymnasium-robotics 1.4.2, which scripts/setup.sh extracts into
     .test-assets (never committed). It includes the package's files as they
     are: its defaults, contact pairs, tendons and servos (shared.xml), its
     meshes and materials (shared_asset.xml) and the hand itself (robot.xml),
     with the package's own meshdir. Nothing of theirs is copied or changed. -->
<mujoco model="shadow_gymnasium">
  <compiler angle="radian" coordinate="local"
            meshdir="../../.test-assets/gymnasium_robotics/envs/assets/stls/hand"
            texturedir="../../.test-assets/gymnasium_robotics/envs/assets/textures"/>
  <include file="../../.test-assets/gymnasium_robotics/envs/assets/hand/shared.xml"/>
  <asset>
    <include file="../../.test-assets/gymnasium_robotics/envs/assets/hand/shared_asset.xml"/>
  </asset>
  <worldbody>
    <include file="../../.test-assets/gymnasium_robotics/envs/assets/hand/robot.xml"/>
  </worldbody>
</mujoco>
