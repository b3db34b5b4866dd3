<!-- A Kinect v2-like sensor: a colour and a depth camera in one housing. Intrinsics in
     README.md. The default pose looks at the table from the camera's (-y) edge, about
     1.1 m above the top, 1.55 m back from its centre; scene.fit_camera moves it to where a capture's Kinect stood.
     MuJoCo cameras look along their -z axis with +y up. -->
<mujoco model="kinect">
  <default>
    <default class="kinect_visual">
      <geom contype="0" conaffinity="0" group="2" rgba="0.08 0.08 0.08 1" mass="0"/>
    </default>
  </default>
  <worldbody>
    <body name="kinect" pos="0 -1.55 1.1" xyaxes="1 0 0 0 0.6122 0.7907">
      <!-- Colour: 1920x1080 at 84.1 x 53.8 deg, centre-cropped to 4:3 and scaled to 640x480
           (fx = fy = 480, cx = 320, cy = 240): fovy 53.1 deg. -->
      <camera name="colour" pos="0 0 0" fovy="53.1"/>
      <!-- Depth: 512x424 at 70.6 x 60 deg (fx = 362, fy = 367); square-pixel fovy 60 deg. The
           depth sensor sits 5 cm beside the colour one; clips and RGB-D use the registered
           (colour-aligned) depth, as the Kinect SDK's coordinate mapper does. -->
      <camera name="depth" pos="-0.05 0 0" fovy="60"/>
      <geom name="housing" class="kinect_visual" type="box" pos="-0.025 0 0.02" size="0.125 0.02 0.03"/>
    </body>
  </worldbody>
</mujoco>
