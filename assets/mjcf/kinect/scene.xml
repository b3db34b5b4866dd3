<!-- The Kinect over a floor, with light: for viewing and for the compile-and-step test. -->
<mujoco model="kinect scene">
  <include file="kinect.xml"/>
  <worldbody>
    <light name="top" pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="2 2 0.05" pos="0 0 -0.76" rgba="0.8 0.8 0.8 1"/>
    <geom name="target" type="box" size="0.1 0.1 0.1" rgba="0.8 0.3 0.2 1" contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
