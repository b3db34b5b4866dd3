<!-- The capture scene: the table, the actuated hand, the Kinect, floor and lights.
     The two cubes are attached by lfo/sim3d/scene.py from ../cube/cube.xml (an MJCF include
     cannot instantiate one file twice); build_scene() is the full scene. -->
<mujoco model="lfo scene">
  <compiler angle="radian"/>
  <!-- 4 ms steps: the stiffest contact/weld time constant is 8 ms (solref 0.008), 2 steps. -->
  <option timestep="0.004" cone="elliptic" impratio="10" integrator="implicitfast"/>
  <visual>
    <global offwidth="1920" offheight="1080"/>
    <quality shadowsize="1024" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.4 0.4 0.4" specular="0 0 0"/>
  </visual>
  <statistic center="0 0 0" extent="1.6"/>

  <include file="../table/table.xml"/>
  <include file="../hand/hand.xml"/>
  <include file="../kinect/kinect.xml"/>

  <asset>
    <texture name="floor_grid" type="2d" builtin="checker" rgb1="0.55 0.55 0.58" rgb2="0.5 0.5 0.53" width="300" height="300"/>
    <material name="floor" texture="floor_grid" texrepeat="6 6" reflectance="0"/>
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.82 0.84 0.86" rgb2="0.82 0.84 0.86" width="32" height="32"/>
  </asset>

  <worldbody>
    <!-- Ceiling-like key light plus a fill light from the camera side. -->
    <light name="key" pos="0.4 0.3 2.5" dir="-0.15 -0.1 -1" directional="false" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <light name="fill" pos="0 -2 2" dir="0 0.7 -0.7" directional="true" diffuse="0.25 0.25 0.25" castshadow="false"/>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -0.76" material="floor"/>
    <!-- Straight down on the table centre; 2.2 m up with fovy 45 deg sees 1.82 m square. -->
    <camera name="topdown" pos="0 0 2.2" xyaxes="1 0 0 0 1 0" fovy="45"/>
  </worldbody>
</mujoco>
