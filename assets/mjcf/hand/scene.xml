<!-- The hand alone over a floor, with light: for viewing and for the compile-and-step test. -->
<mujoco model="hand scene">
  <include file="hand.xml"/>
  <statistic center="0 0.6 0.3" extent="0.8"/>
  <worldbody>
    <light name="top" pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" pos="0 0 -0.76" rgba="0.8 0.8 0.8 1"/>
  </worldbody>
</mujoco>
