<!-- SPDX-License-Identifier: MIT -->
<!-- FetchPush: push a block to a goal on the table, fingers held shut. Scene figures from
     Gym's robotics v1 (REFERENCE.md section 6); the gripper is our own (fetch_gripper.xml). -->
<mujoco model="fetch_push">
  <include file="fetch_common.xml"/>
  <worldbody>
    <light directional="true" pos="1 0.75 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="3 3 0.1" pos="1 0.75 0" rgba="0.8 0.9 0.8 1"/>
    <body name="table" pos="1.3 0.75 0.2">
      <geom name="table" type="box" size="0.25 0.35 0.2"/>
    </body>
    <body name="object" pos="1.3 0.75 0.425">
      <freejoint name="object"/>
      <geom name="object" type="box" size="0.025 0.025 0.025" mass="2" rgba="0.9 0.2 0.2 1"/>
      <site name="object" pos="0 0 0" size="0.005"/>
    </body>
    <include file="fetch_gripper.xml"/>
  </worldbody>
</mujoco>
