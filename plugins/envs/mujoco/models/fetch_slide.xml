<!-- SPDX-License-Identifier: MIT -->
<!-- FetchSlide: strike a puck so that it slides to a goal on a long, slippery table;
     fingers held shut. Scene figures from Gym's robotics v1 (REFERENCE.md section 6). -->
<mujoco model="fetch_slide">
  <include file="fetch_common.xml"/>
  <!-- isotropic friction: MuJoCo's default pyramidal cone (Gym's too) brakes a sliding
       puck along the larger of its x and y velocities only, so a puck struck at an angle
       keeps its sideways speed and curves; the elliptic cone brakes it along its motion -->
  <option cone="elliptic"/>
  <worldbody>
    <light directional="true" pos="1.3 0.75 3" dir="0 0 -1"/>
    <!-- contact bits: 1 the gripper and the puck's side, 2 the table, the floor and the
         puck's feet. MuJoCo 2.2 gives a cylinder on a box a single contact point, which
         lets the puck tip and sink; six small spheres under the rim carry it instead -->
    <geom name="floor" type="plane" size="3 3 0.1" pos="1.3 0.75 0" contype="2" conaffinity="2" rgba="0.8 0.9 0.8 1"/>
    <body name="table" pos="1.3244 0.7502 0.2">
      <geom name="table" type="box" size="0.625 0.45 0.2" contype="2" conaffinity="2" friction="0.1 0.005 0.0001"/>
    </body>
    <body name="object" pos="1.3 0.75 0.42">
      <freejoint name="object"/>
      <!-- a solid cylinder of 2 kg: Izz = m r^2 / 2, Ixx = m (3 r^2 + h^2) / 12 -->
      <inertial pos="0 0 0" mass="2" diaginertia="0.000579 0.000579 0.000625"/>
      <geom name="object" type="cylinder" size="0.025 0.02" contype="1" conaffinity="1"
            friction="0.1 0.005 0.0001" rgba="0.9 0.2 0.2 1"/>
      <geom name="foot0" type="sphere" size="0.004" pos="0.02000 0.00000 -0.016" contype="2" conaffinity="2"
            friction="0.1 0.005 0.0001" rgba="0.9 0.2 0.2 1"/>
      <geom name="foot1" type="sphere" size="0.004" pos="0.01000 0.01732 -0.016" contype="2" conaffinity="2"
            friction="0.1 0.005 0.0001" rgba="0.9 0.2 0.2 1"/>
      <geom name="foot2" type="sphere" size="0.004" pos="-0.01000 0.01732 -0.016" contype="2" conaffinity="2"
            friction="0.1 0.005 0.0001" rgba="0.9 0.2 0.2 1"/>
      <geom name="foot3" type="sphere" size="0.004" pos="-0.02000 0.00000 -0.016" contype="2" conaffinity="2"
            friction="0.1 0.005 0.0001" rgba="0.9 0.2 0.2 1"/>
      <geom name="foot4" type="sphere" size="0.004" pos="-0.01000 -0.01732 -0.016" contype="2" conaffinity="2"
            friction="0.1 0.005 0.0001" rgba="0.9 0.2 0.2 1"/>
      <geom name="foot5" type="sphere" size="0.004" pos="0.01000 -0.01732 -0.016" contype="2" conaffinity="2"
            friction="0.1 0.005 0.0001" rgba="0.9 0.2 0.2 1"/>
      <site name="object" pos="0 0 0" size="0.005"/>
    </body>
    <include file="fetch_gripper.xml"/>
  </worldbody>
</mujoco>
