<!-- SPDX-License-Identifier: MIT -->
<!-- What the three Fetch scenes share outside the world body: physics options, arena
     sizes, defaults, the mocap weld and the finger actuators. Included at the top level
     of fetch_push.xml, fetch_slide.xml and fetch_pick_and_place.xml. -->
<mujoco>
  <compiler angle="radian" coordinate="local"/>
  <!-- Gym's robotics timestep; the env takes 20 of these per step (dt 0.04 s) -->
  <option timestep="0.002" gravity="0 0 -9.81">
    <flag warmstart="enable"/>
  </option>
  <size njmax="300" nconmax="50" nstack="60000"/>

  <default>
    <geom condim="3" friction="1 0.005 0.0001" solref="0.02 1" solimp="0.9 0.95 0.001" rgba="0.6 0.6 0.6 1"/>
    <default class="finger">
      <geom type="box" size="0.02 0.006 0.03" contype="3" conaffinity="1" condim="4" friction="1 0.05 0.01"
            solimp="0.95 0.99 0.001" mass="0.05" rgba="0.3 0.3 0.35 1"/>
      <!-- a heavy armature keeps the servo's acceleration low, so the soft finger contacts
           do not let the fingers sink into the object they squeeze -->
      <joint type="slide" limited="true" range="0 0.05" damping="50" armature="1"/>
    </default>
  </default>

  <!-- the gripper follows the mocap body through a weld, as Fetch's arm does in Gym -->
  <equality>
    <weld name="grip_weld" body1="mocap" body2="gripper" relpose="0 0 0 1 0 0 0"
          solref="0.02 1" solimp="0.9 0.95 0.001"/>
  </equality>

  <!-- position-servoed fingers; the env sets both targets from action[3] -->
  <actuator>
    <position name="finger_l" joint="finger_l" kp="4000" ctrllimited="true" ctrlrange="0 0.05"/>
    <position name="finger_r" joint="finger_r" kp="4000" ctrllimited="true" ctrlrange="0 0.05"/>
  </actuator>
</mujoco>
