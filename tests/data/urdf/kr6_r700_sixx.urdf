<?xml version="1.0" encoding="utf-8"?>
<!-- KUKA KR 6 R700 sixx (KR AGILUS), xacro-expanded with prefix "kr6_", for lieplan's tests.
     Geometry from KUKA's KR AGILUS sixx specification (KR 6 R700 sixx): A2 is 400 mm above
     the base and 25 mm forward of A1, the link arm is 315 mm, the arm is 35 mm above A3 and
     reaches 365 mm to the wrist centre, the mounting flange is 80 mm beyond it. Zero pose:
     KUKA's mechanical zero (link arm horizontal along base x, arm stretched along it).
     KUKA's axis directions: A1, A4 and A6 turn positive clockwise seen from the base / the
     flange, so their URDF axes are -z / -x. Limits: the specification's "range of motion"
     and "speed with rated payload", in rad and rad/s. Frames: base_link (REP 103),
     flange and tool0 (REP 199, tool0 = KUKA $TOOL with z out of the flange). -->
<robot name="kuka_kr6r700sixx">
  <link name="kr6_base_link">
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry>
        <mesh filename="package://kuka_kr6_support/meshes/kr6_agilus/collision/base_link.stl"/>
      </geometry>
    </collision>
  </link>
  <link name="kr6_link_1"/>
  <link name="kr6_link_2"/>
  <link name="kr6_link_3"/>
  <link name="kr6_link_4"/>
  <link name="kr6_link_5"/>
  <link name="kr6_link_6"/>
  <link name="kr6_flange"/>
  <link name="kr6_tool0"/>
  <link name="kr6_base"/>
  <joint name="kr6_joint_a1" type="revolute">
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <parent link="kr6_base_link"/>
    <child link="kr6_link_1"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="0" velocity="6.283185307179586"/>
  </joint>
  <joint name="kr6_joint_a2" type="revolute">
    <origin xyz="0.025 0 0.2" rpy="0 0 0"/>
    <parent link="kr6_link_1"/>
    <child link="kr6_link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-3.3161255787892263" upper="0.7853981633974483" effort="0" velocity="5.235987755982989"/>
  </joint>
  <joint name="kr6_joint_a3" type="revolute">
    <origin xyz="0.315 0 0" rpy="0 0 0"/>
    <parent link="kr6_link_2"/>
    <child link="kr6_link_3"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.722713633111154" effort="0" velocity="6.283185307179586"/>
  </joint>
  <joint name="kr6_joint_a4" type="revolute">
    <origin xyz="0.12 0 0.035" rpy="0 0 0"/>
    <parent link="kr6_link_3"/>
    <child link="kr6_link_4"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.2288591161895095" upper="3.2288591161895095" effort="0" velocity="6.649704450098396"/>
  </joint>
  <joint name="kr6_joint_a5" type="revolute">
    <origin xyz="0.245 0 0" rpy="0 0 0"/>
    <parent link="kr6_link_4"/>
    <child link="kr6_link_5"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="0" velocity="6.771877497737998"/>
  </joint>
  <joint name="kr6_joint_a6" type="revolute">
    <origin xyz="0.08 0 0" rpy="0 0 0"/>
    <parent link="kr6_link_5"/>
    <child link="kr6_link_6"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.1086523819801535" upper="6.1086523819801535" effort="0" velocity="10.733774899765127"/>
  </joint>
  <joint name="kr6_joint_a6-flange" type="fixed">
    <parent link="kr6_link_6"/>
    <child link="kr6_flange"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="kr6_base_link-base" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="kr6_base_link"/>
    <child link="kr6_base"/>
  </joint>
  <joint name="kr6_flange-tool0" type="fixed">
    <parent link="kr6_flange"/>
    <child link="kr6_tool0"/>
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
  </joint>
</robot>
