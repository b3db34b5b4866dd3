<!-- The table alone on a floor, with light: for viewing and for the compile-and-step test. -->
<mujoco model="table scene">
  <include file="table.xml"/>
  <statistic center="0 0 -0.3" extent="1.5"/>
  <asset>
    <texture name="floor_grid" type="2d" builtin="checker" rgb1="0.8 0.8 0.8" rgb2="0.7 0.7 0.7" width="300" height="300"/>
    <material name="floor" texture="floor_grid" texrepeat="4 4" reflectance="0"/>
  </asset>
  <worldbody>
    <light name="top" pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -0.76" material="floor"/>
  </worldbody>
</mujoco>
