<!--
  An example object, the spec `mjcf:assets/objects/hex_prism.xml`:
  a hexagonal prism (circumradius 35 mm, 90 mm tall, 0.12 kg, friction 0.9) as
  one body with one collision geom, an inline mesh. MuJoCo builds the faces
  from the vertices' convex hull. dexgrasp reads the shape, the mass and the
  friction; the free joint is accepted (dexgrasp adds its own), the purely
  visual marker (contype and conaffinity 0, no mass) is ignored, and so is the
  body's pose: the object rests on the table unless a pose is given.
-->
<mujoco model="hex_prism">
  <asset>
    <mesh name="hex_prism" vertex="
      0.035 0 -0.045   0.0175 0.0303109 -0.045   -0.0175 0.0303109 -0.045
      -0.035 0 -0.045  -0.0175 -0.0303109 -0.045  0.0175 -0.0303109 -0.045
      0.035 0 0.045    0.0175 0.0303109 0.045    -0.0175 0.0303109 0.045
      -0.035 0 0.045   -0.0175 -0.0303109 0.045   0.0175 -0.0303109 0.045"/>
  </asset>
  <worldbody>
    <body name="hex_prism" pos="0 0 0.045">
      <freejoint/>
      <geom name="prism" type="mesh" mesh="hex_prism" mass="0.12" friction="0.9 0.005 0.0001"/>
      <geom name="marker" type="sphere" size="0.004" pos="0 0 0.046" mass="0" contype="0" conaffinity="0" rgba="1 0 0 1"/>
    </body>
  </worldbody>
</mujoco>
