<!-- A simple actuated hand: a wrist carriage on three slide joints (x, y, z in the table frame)
     carrying a forearm that reaches back to the performer (+y side), and a palm with fingers on
     a yaw hinge. Four position actuators track a commanded hand pose; the hand is gravity
     compensated, as an arm holding itself up is. Gripping a cube is a weld equality that
     scene.py adds per cube (inactive until the hand closes on it). -->
<mujoco model="hand">
  <compiler angle="radian"/>

  <default>
    <default class="hand">
      <joint damping="0" armature="0.01"/>
      <default class="hand_visual">
        <geom contype="0" conaffinity="0" group="2" material="skin"/>
      </default>
      <default class="hand_collision">
        <geom group="3" friction="1.0 0.005 0.0001" rgba="0.5 0.5 0.5 1" solref="0.008 1"/>
      </default>
      <!-- kp 10000 N/m on about 1.3 kg: a stiff hand (0.1 mm per newton of friction); kv 300: overdamped. -->
      <default class="hand_slide">
        <position kp="10000" kv="300" ctrlrange="-1.5 1.5" forcerange="-150 150"/>
      </default>
      <default class="hand_yaw">
        <position kp="60" kv="2.0" ctrlrange="-100 100" forcerange="-10 10"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="skin" rgba="0.87 0.68 0.56 1" specular="0.1"/>
    <material name="sleeve" rgba="0.25 0.3 0.45 1" specular="0.1"/>
  </asset>

  <worldbody>
    <!-- The body origin is the hand's home pose, above the performer's edge of the table;
         joint values are offsets from it (scene.py converts table-frame targets). -->
    <body name="hand" pos="0 0.6 0.35" childclass="hand" gravcomp="1">
      <joint name="hand_x" type="slide" axis="1 0 0" range="-1.5 1.5"/>
      <joint name="hand_y" type="slide" axis="0 1 0" range="-1.5 1.5"/>
      <joint name="hand_z" type="slide" axis="0 0 1" range="-0.4 0.4"/>
      <geom name="forearm" class="hand_visual" type="capsule" fromto="0 0.06 0.03 0 0.34 0.26" size="0.035"
            material="sleeve" mass="0.6"/>
      <geom name="wrist" class="hand_visual" type="sphere" pos="0 0.055 0.025" size="0.033" mass="0.05"/>
      <body name="palm" gravcomp="1">
        <joint name="hand_yaw" type="hinge" axis="0 0 1"/>
        <!-- The palm's underside is 1.2 cm below the body origin: gripping puts it on the cube top. -->
        <geom name="palm" class="hand_visual" type="box" size="0.045 0.05 0.012" mass="0.3"/>
        <geom name="palm_collision" class="hand_collision" type="box" size="0.045 0.05 0.012" mass="0"/>
        <geom name="finger_1" class="hand_visual" type="capsule" fromto="-0.033 -0.05 0 -0.036 -0.11 -0.004" size="0.01" mass="0.01"/>
        <geom name="finger_2" class="hand_visual" type="capsule" fromto="-0.011 -0.05 0 -0.012 -0.125 -0.004" size="0.01" mass="0.01"/>
        <geom name="finger_3" class="hand_visual" type="capsule" fromto="0.011 -0.05 0 0.012 -0.12 -0.004" size="0.01" mass="0.01"/>
        <geom name="finger_4" class="hand_visual" type="capsule" fromto="0.033 -0.05 0 0.036 -0.10 -0.004" size="0.01" mass="0.01"/>
        <geom name="thumb" class="hand_visual" type="capsule" fromto="0.045 0.02 0 0.085 -0.03 -0.01" size="0.011" mass="0.01"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="hand_x" class="hand_slide" joint="hand_x"/>
    <position name="hand_y" class="hand_slide" joint="hand_y"/>
    <position name="hand_z" class="hand_slide" joint="hand_z" ctrlrange="-0.4 0.4"/>
    <position name="hand_yaw" class="hand_yaw" joint="hand_yaw"/>
  </actuator>
</mujoco>
