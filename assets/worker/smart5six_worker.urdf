<?xml version="1.0"?>
<!--
  One safecell worker: a 2-DOF holonomic base (prismatic x, y in the world
  frame) carrying a Comau Smart5 SiX arm, a flange and a tool (gripper TCP).

  Arm kinematics from the public standard-DH data of the Smart5 SiX
  (metres, radians; theta_i = q_i + offset_i):
      a     = [0.150, 0.590, 0.130, 0,      0,     0    ]
      d     = [0.450, 0,     0,     0.6471, 0,     0.095]
      alpha = [-pi/2, 0,     -pi/2, pi/2,   -pi/2, 0    ]
      off   = [0,     -pi/2, -pi/2, 0,      0,     0    ]
  DH link i is T = Rz(q_i + off_i) Tz(d_i) Tx(a_i) Rx(alpha_i). In URDF the
  rotation Rz(q_i) is the joint's motion about its z axis, and the constant
  part Rz(off_i) Tz(d_i) Tx(a_i) Rx(alpha_i) is the origin of the next joint:
      xyz = (a_i cos off_i, a_i sin off_i, d_i), rpy = (alpha_i, 0, off_i).

  Mounting: the DH base frame (arm_base) sits 0.50 m above the floor, on the
  top plate of the mobile base, axes aligned with the world.
  Base joints: x in [-8, 8] m, y in [-6, 6] m, 1.0 m/s each (a typical
  omnidirectional AGV speed in a shared cell).
  Arm joint limits (deg): +-170, -85/+155, -170/0, +-210, +-130, +-2700;
  speeds (deg/s): 140, 160, 170, 450, 375, 550. Wrist-centre reach 1.40 m.
  Tool: the TCP is 0.150 m along the flange z axis; the tool frame is the
  flange frame turned by pi about x, so that with the flange pointing down
  (grasping the load from above) the tool frame is aligned with the world
  and its ZYX Euler angles are near (yaw, 0, 0), far from the chart's
  singularity at pitch = +-pi/2.

  Visual and collision geometry: the project's meshes (tools/generate_meshes.cc
  writes assets/meshes/), one binary glTF (.glb) per link in the link's own frame, made of
  closed convex parts (the collision world builds one hull per part). Mesh
  paths are relative to this file; package://NAME/... is also accepted and
  resolves against the nearest folder named NAME above this file.
-->
<robot name="smart5six_worker">
  <material name="comau_white"><color rgba="0.92 0.92 0.90 1"/></material>
  <material name="agv_grey"><color rgba="0.35 0.37 0.40 1"/></material>
  <material name="steel"><color rgba="0.60 0.60 0.62 1"/></material>
  <material name="gripper_black"><color rgba="0.20 0.20 0.22 1"/></material>
  <link name="world"/>

  <joint name="base_x" type="prismatic">
    <parent link="world"/>
    <child link="base_x_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="1 0 0"/>
    <limit lower="-8.0" upper="8.0" velocity="1.0" effort="2000"/>
  </joint>
  <link name="base_x_link"/>

  <joint name="base_y" type="prismatic">
    <parent link="base_x_link"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-6.0" upper="6.0" velocity="1.0" effort="2000"/>
  </joint>
  <!-- The mobile base: its frame is on the floor under the arm's axis 1. -->
  <link name="base_link">
    <visual>
      <geometry><mesh filename="../meshes/worker/base_link.glb"/></geometry>
      <material name="agv_grey"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/base_link.glb"/></geometry>
    </collision>
  </link>

  <joint name="arm_mount" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base"/>
    <origin xyz="0 0 0.50" rpy="0 0 0"/>
  </joint>
  <!-- DH frame 0 of the arm: base/column. -->
  <link name="arm_base">
    <visual>
      <geometry><mesh filename="../meshes/worker/arm_base.glb"/></geometry>
      <material name="comau_white"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/arm_base.glb"/></geometry>
    </collision>
  </link>

  <joint name="joint_1" type="revolute">
    <parent link="arm_base"/>
    <child link="shoulder"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="2.96706" velocity="2.44346" effort="1000"/>
  </joint>
  <link name="shoulder">
    <visual>
      <geometry><mesh filename="../meshes/worker/shoulder.glb"/></geometry>
      <material name="comau_white"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/shoulder.glb"/></geometry>
    </collision>
  </link>

  <joint name="joint_2" type="revolute">
    <parent link="shoulder"/>
    <child link="upper_arm"/>
    <origin xyz="0.150 0 0.450" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.48353" upper="2.70526" velocity="2.79253" effort="1000"/>
  </joint>
  <link name="upper_arm">
    <visual>
      <geometry><mesh filename="../meshes/worker/upper_arm.glb"/></geometry>
      <material name="comau_white"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/upper_arm.glb"/></geometry>
    </collision>
  </link>

  <joint name="joint_3" type="revolute">
    <parent link="upper_arm"/>
    <child link="elbow"/>
    <origin xyz="0 -0.590 0" rpy="0 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.96706" upper="0.0" velocity="2.96706" effort="1000"/>
  </joint>
  <!-- Elbow housing. -->
  <link name="elbow">
    <visual>
      <geometry><mesh filename="../meshes/worker/elbow.glb"/></geometry>
      <material name="comau_white"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/elbow.glb"/></geometry>
    </collision>
  </link>

  <joint name="joint_4" type="revolute">
    <parent link="elbow"/>
    <child link="forearm"/>
    <origin xyz="0 -0.130 0" rpy="-1.5707963267948966 0 -1.5707963267948966"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.66519" upper="3.66519" velocity="7.85398" effort="500"/>
  </joint>
  <link name="forearm">
    <visual>
      <geometry><mesh filename="../meshes/worker/forearm.glb"/></geometry>
      <material name="comau_white"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/forearm.glb"/></geometry>
    </collision>
  </link>

  <joint name="joint_5" type="revolute">
    <parent link="forearm"/>
    <child link="wrist"/>
    <origin xyz="0 0 0.6471" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.26893" upper="2.26893" velocity="6.54498" effort="500"/>
  </joint>
  <link name="wrist">
    <visual>
      <geometry><mesh filename="../meshes/worker/wrist.glb"/></geometry>
      <material name="comau_white"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/wrist.glb"/></geometry>
    </collision>
  </link>

  <joint name="joint_6" type="revolute">
    <parent link="wrist"/>
    <child link="flange_link"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-47.12389" upper="47.12389" velocity="9.59931" effort="300"/>
  </joint>
  <link name="flange_link">
    <visual>
      <geometry><mesh filename="../meshes/worker/flange_link.glb"/></geometry>
      <material name="steel"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/flange_link.glb"/></geometry>
    </collision>
  </link>

  <joint name="flange" type="fixed">
    <parent link="flange_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0.095" rpy="0 0 0"/>
  </joint>
  <!-- DH frame 6: the mounting flange. -->
  <link name="flange"/>

  <joint name="tool_mount" type="fixed">
    <parent link="flange"/>
    <child link="tool"/>
    <origin xyz="0 0 0.150" rpy="3.141592653589793 0 0"/>
  </joint>
  <!-- Tool centre point of the gripper: the end-effector frame E. -->
  <link name="tool">
    <visual>
      <geometry><mesh filename="../meshes/worker/gripper.glb"/></geometry>
      <material name="gripper_black"/>
    </visual>
    <collision>
      <geometry><mesh filename="../meshes/worker/gripper.glb"/></geometry>
    </collision>
  </link>
</robot>
