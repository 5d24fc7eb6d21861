<!-- SPDX-License-Identifier: MIT -->
<!-- The gripper of primitives that stands in for the Fetch arm's meshes: a palm box and two
     sliding finger boxes, translated by three slide joints and held level. The env puts
     it (and the mocap body) at the task's start position on reset, so the bodies sit at
     the origin here. Its geoms have contact bits 1 and 2, so they touch everything in
     the scenes (fetch_slide.xml keeps the table apart from the puck's side). Included
     inside the world body of each Fetch scene. -->
<mujoco>
  <body name="mocap" mocap="true" pos="0 0 0"/>

  <body name="gripper" pos="0 0 0">
    <joint name="grip_x" type="slide" axis="1 0 0" limited="false"/>
    <joint name="grip_y" type="slide" axis="0 1 0" limited="false"/>
    <joint name="grip_z" type="slide" axis="0 0 1" limited="false"/>
    <!-- the grip point between the fingers: the observation's gripper position -->
    <site name="grip" pos="0 0 0" size="0.008" rgba="1 0 0 1"/>
    <geom name="palm" type="box" contype="3" conaffinity="1" pos="0 0 0.05" size="0.025 0.07 0.01" mass="0.5" rgba="0.3 0.3 0.35 1"/>
    <!-- each finger's inner face is 0.001 + q from the centre plane (q in 0 .. 0.05) -->
    <body name="finger_l" pos="0 0.007 0.01">
      <joint name="finger_l" class="finger" axis="0 1 0"/>
      <geom name="finger_l" class="finger"/>
    </body>
    <body name="finger_r" pos="0 -0.007 0.01">
      <joint name="finger_r" class="finger" axis="0 -1 0"/>
      <geom name="finger_r" class="finger"/>
    </body>
  </body>
</mujoco>
