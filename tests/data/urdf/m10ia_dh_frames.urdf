<?xml version="1.0" ?>
<!-- A FANUC M-10iA-like arm, xacro-expanded, for lieplan's tests, written with link frames
     turned the way DH-derived descriptions turn them (joint axes along each link's local z or
     x), so that the offsets and signs must come from the frames, not from the names.
     Geometry from FANUC's M-10iA data sheet: J2 150 mm forward of J1 and 450 mm above the
     base, the J2 arm 600 mm, the J3 arm 200 mm above J3 and 640 mm to the wrist centre, the
     flange 100 mm beyond it. Zero pose: FANUC's (J2 arm vertical, J3 arm horizontal). Axis
     directions as FANUC's: J3, J4, J5, J6 positive the other way round from base y / x. -->
<robot name="fanuc_m10ia_dh_frames">
  <link name="world"/>
  <link name="base_link"/>
  <link name="link_1"/>
  <link name="link_2"/>
  <link name="link_3"/>
  <link name="link_4"/>
  <link name="link_5"/>
  <link name="link_6"/>
  <link name="flange"/>
  <link name="tool0"/>
  <joint name="world-base_link" type="fixed">
    <origin xyz="1.2 -0.4 0.3" rpy="0 0 0.5"/>
    <parent link="world"/>
    <child link="base_link"/>
  </joint>
  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.45" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="0" velocity="3.4033920413889422"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.15 0 0" rpy="1.5707963267948966 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-1.5707963267948966" upper="2.792526803190927" effort="0" velocity="3.4033920413889422"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0 0.6 0" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.07177948351002" upper="4.886921905584122" effort="0" velocity="3.6651914291880923"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0.3 0.2 0" rpy="0 1.5707963267948966 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-3.490658503988659" upper="3.490658503988659" effort="0" velocity="6.981317007977318"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="0 0 0.34" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-3.3161255787892263" upper="3.3161255787892263" effort="0" velocity="6.981317007977318"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="0 0 -1"/>
    <limit lower="-7.853981633974483" upper="7.853981633974483" effort="0" velocity="10.471975511965976"/>
  </joint>
  <joint name="joint_6-flange" type="fixed">
    <origin xyz="0 0 0" rpy="0 -1.5707963267948966 0"/>
    <parent link="link_6"/>
    <child link="flange"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="0 1.5707963267948966 0"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
</robot>
