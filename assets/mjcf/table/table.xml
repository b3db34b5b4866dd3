<!-- A 5 ft (1.524 m) square table, 0.76 m tall. The table frame is the world frame: the origin
     is the centre of the top surface, z up, so the top is the plane z = 0 and the floor z = -0.76. -->
<mujoco model="table">
  <default>
    <default class="table">
      <default class="table_visual">
        <geom type="box" contype="0" conaffinity="0" group="2"/>
      </default>
      <default class="table_collision">
        <geom type="box" group="3" friction="0.4 0.005 0.0001" rgba="0.5 0.5 0.5 1" solref="0.008 1"/>
      </default>
    </default>
  </default>

  <asset>
    <texture name="table_wood" type="2d" builtin="flat" rgb1="0.72 0.60 0.45" rgb2="0.62 0.50 0.36"
             mark="random" random="0.08" markrgb="0.55 0.44 0.32" width="256" height="256"/>
    <material name="table_top" texture="table_wood" texrepeat="2 2" specular="0.1" shininess="0.2"/>
    <material name="table_leg" rgba="0.35 0.27 0.2 1" specular="0.1"/>
  </asset>

  <worldbody>
    <body name="table" childclass="table">
      <!-- Top: half sizes 0.762 x 0.762 x 0.015; its upper face is z = 0. -->
      <geom name="top_visual" class="table_visual" size="0.762 0.762 0.015" pos="0 0 -0.015" material="table_top"/>
      <geom name="top" class="table_collision" size="0.762 0.762 0.015" pos="0 0 -0.015"/>
      <!-- Legs: 5 cm square, from the underside of the top (z = -0.03) to the floor (z = -0.76). -->
      <geom name="leg_1" class="table_visual" size="0.025 0.025 0.365" pos="0.70 0.70 -0.395" material="table_leg"/>
      <geom name="leg_2" class="table_visual" size="0.025 0.025 0.365" pos="-0.70 0.70 -0.395" material="table_leg"/>
      <geom name="leg_3" class="table_visual" size="0.025 0.025 0.365" pos="-0.70 -0.70 -0.395" material="table_leg"/>
      <geom name="leg_4" class="table_visual" size="0.025 0.025 0.365" pos="0.70 -0.70 -0.395" material="table_leg"/>
    </body>
  </worldbody>
</mujoco>
