<!-- One cube on a floor, with light: for viewing and for the compile-and-step test. -->
<mujoco model="cube scene">
  <include file="cube.xml"/>
  <statistic center="0 0 0.1" extent="0.5"/>
  <worldbody>
    <light name="top" pos="0 0 1.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="1 1 0.05" rgba="0.8 0.8 0.8 1"/>
  </worldbody>
</mujoco>
