<?xml version="1.0" ?>
<!-- ABB IRB 2400/10 (floor mounted), xacro-expanded, for lieplan's tests.
     Geometry from ABB's product specification (IRB 2400, "Dimensions", 2400/10 variant):
     axis 2 is 100 mm forward of axis 1 and 615 mm above the base plate, the upper arm is
     705 mm, the forearm is 135 mm above axis 3 and reaches 755 mm to the wrist centre, the
     flange is 85 mm beyond it. Zero pose: the robot's own calibration position (upper arm
     vertical, forearm horizontal, pointing along base x). Limits: "Axis working range" and
     "Maximum axis speed", in rad and rad/s. Frames follow REP 103/199: base_link, flange
     (x out of the flange plate), tool0 (z out of the flange plate). -->
<robot name="abb_irb2400_10">
  <material name="abb_orange">
    <color rgba="1 0.43 0 1"/>
  </material>
  <link name="base_link">
    <visual>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://abb_irb2400_support/meshes/irb2400/visual/base_link.stl"/>
      </geometry>
      <material name="abb_orange"/>
    </visual>
    <inertial>
      <mass value="120"/>
      <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/>
    </inertial>
  </link>
  <link name="link_1">
    <visual>
      <geometry>
        <mesh filename="package://abb_irb2400_support/meshes/irb2400/visual/link_1.stl"/>
      </geometry>
      <material name="abb_orange"/>
    </visual>
  </link>
  <link name="link_2">
    <visual>
      <geometry>
        <mesh filename="package://abb_irb2400_support/meshes/irb2400/visual/link_2.stl"/>
      </geometry>
    </visual>
  </link>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="flange"/>
  <link name="tool0"/>
  <link name="base"/>
  <!-- axis 1: vertical, through the base origin -->
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="0" velocity="2.6179938779914944"/>
  </joint>
  <!-- axis 2: 100 mm forward, 615 mm up -->
  <joint name="joint_2" type="revolute">
    <origin xyz="0.1 0 0.615" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.7453292519943295" upper="1.9198621771937625" effort="0" velocity="2.6179938779914944"/>
  </joint>
  <!-- axis 3: the upper arm, 705 mm -->
  <joint name="joint_3" type="revolute">
    <origin xyz="0 0 0.705" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.0471975511965976" upper="1.1344640137963142" effort="0" velocity="2.6179938779914944"/>
  </joint>
  <!-- axis 4: the forearm roll, 135 mm above axis 3; its frame sits at the forearm housing -->
  <joint name="joint_4" type="revolute">
    <origin xyz="0.4 0 0.135" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="1 0 0"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" effort="0" velocity="6.283185307179586"/>
  </joint>
  <!-- axis 5: the wrist centre, 755 mm from axis 3 along the forearm -->
  <joint name="joint_5" type="revolute">
    <origin xyz="0.355 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="0" velocity="6.283185307179586"/>
  </joint>
  <!-- axis 6: the flange plate, 85 mm beyond the wrist centre -->
  <joint name="joint_6" type="revolute">
    <origin xyz="0.085 0 0" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="1 0 0"/>
    <limit lower="-6.981317007977318" upper="6.981317007977318" effort="0" velocity="7.853981633974483"/>
  </joint>
  <joint name="joint_6-flange" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="flange"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
  <joint name="base_link-base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="base"/>
  </joint>
</robot>
