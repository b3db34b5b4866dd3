<!-- A 6-inch (0.1524 m) cube with an ArUco marker on each face; block "A" of markers.json.
     One free body named "cube". scene.py attaches this file once per block and swaps the
     texture files of the second copy for block "B"'s markers (see README.md). -->
<mujoco model="cube">
  <compiler angle="radian" texturedir="assets"/>

  <default>
    <default class="cube">
      <default class="cube_visual">
        <!-- Drawn only: no contacts, group 2 (Menagerie convention). -->
        <geom type="box" contype="0" conaffinity="0" group="2" material="cube_faces" mass="0"/>
      </default>
      <default class="cube_collision">
        <!-- Wood/cardboard on a laminate table top: sliding friction 0.4. The mass of 0.3 kg
             is that of a light packed product box of this size. -->
        <geom type="box" group="3" friction="0.4 0.005 0.0001" mass="0.3" rgba="0.5 0.5 0.5 1"
              condim="4" solref="0.008 1"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="cube_faces" type="cube"
             fileright="marker_0.png" fileleft="marker_1.png" fileup="marker_2.png"
             filedown="marker_3.png" filefront="marker_4.png" fileback="marker_5.png"/>
    <material name="cube_faces" texture="cube_faces" specular="0.05" shininess="0.1" reflectance="0"/>
  </asset>

  <worldbody>
    <!-- Half size 0.0762 = 0.1524 / 2. The body origin is the cube's centre. -->
    <body name="cube" childclass="cube" pos="0 0 0.0762">
      <freejoint name="free"/>
      <geom name="visual" class="cube_visual" size="0.0762 0.0762 0.0762"/>
      <geom name="collision" class="cube_collision" size="0.0762 0.0762 0.0762"/>
    </body>
  </worldbody>
</mujoco>
