<?xml version="1.0"?>
<!-- A 6-DOF arm with the kinematics of the Universal Robots UR5e, written for baton's tutorial
     (docs/tutorial.md, step 12) from Universal Robots' published standard DH parameters:
       d = (0.1625, 0, 0, 0.1333, 0.0997, 0.0996) m, a = (0, -0.425, -0.3922, 0, 0, 0) m,
       alpha = (pi/2, 0, 0, pi/2, -pi/2, 0).
     Link i carries DH frame i-1 turned by theta_i; joint i+1 sits at Tz(d_i) Tx(a_i) Rx(alpha_i) in
     link i (so each joint turns about its own z). Position limits +-2 pi and speed pi rad/s (180
     deg/s) as in the UR5e datasheet; acceleration and jerk limits are in ur5e_limits.yaml.
     The collision cylinders are coarse capsules around the links, not the vendor's meshes. -->
<robot name="ur5e">
  <link name="base_link"/>
  <link name="link1">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <link name="link2">
    <collision><origin xyz="-0.2125 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.055" length="0.425"/></geometry></collision>
  </link>
  <link name="link3">
    <collision><origin xyz="-0.196 0 0.0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.045" length="0.392"/></geometry></collision>
  </link>
  <link name="link4">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.12"/></geometry></collision>
  </link>
  <link name="link5">
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.12"/></geometry></collision>
  </link>
  <link name="link6">
    <collision><origin xyz="0 0 -0.025" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.05"/></geometry></collision>
  </link>
  <link name="tool0"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint2" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="0 0 0.1625" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint3" type="revolute">
    <parent link="link2"/><child link="link3"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint4" type="revolute">
    <parent link="link3"/><child link="link4"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint5" type="revolute">
    <parent link="link4"/><child link="link5"/>
    <origin xyz="0 0 0.1333" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="joint6" type="revolute">
    <parent link="link5"/><child link="link6"/>
    <origin xyz="0 0 0.0997" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" velocity="3.141592653589793" effort="150"/>
  </joint>
  <joint name="tool0_fixed" type="fixed">
    <parent link="link6"/><child link="tool0"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
</robot>
