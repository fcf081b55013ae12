<?xml version="1.0"?>
<!-- Franka Emika Panda with a hand on the flange, written for baton from the public figures in
     docs/panda.md (modified DH of Franka's documentation, libfranka 0.9 joint limits).
     Collision elements are capsules: each <cylinder> is the core segment of a capsule of the same
     radius (hemispherical caps at both ends); baton's model layer reads them that way.
     Acceleration and jerk limits are in panda_limits.yaml (URDF has no field for them).
     Inertial elements (for the physics world, docs/physics.md): the masses identified by Gaz et
     al. (RA-L 2019) for link0...link7 and the Franka Hand's 0.73 kg (docs/panda.md); each link's
     centre of mass at the centre of its first collision capsule and its inertia that of a solid
     cylinder of the capsule's radius and overall length (no official values exist; an
     approximation, not the identified inertia tensors). The kinematic model ignores them. -->
<robot name="panda">
  <link name="panda_link0">
    <inertial><origin xyz="-0.04 0 0.05" rpy="0 0 0"/><mass value="0.6298"/><inertia ixx="0.00255069" ixy="0" ixz="0" iyy="0.00539004" iyz="0" izz="0.00539004"/></inertial>
    <collision><origin xyz="-0.04 0 0.05" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.09" length="0.1"/></geometry></collision>
  </link>
  <link name="panda_link1">
    <inertial><origin xyz="0 0 -0.1915" rpy="0 0 0"/><mass value="4.9707"/><inertia ixx="0.0717475" ixy="0" ixz="0" iyy="0.0717475" iyz="0" izz="0.00894726"/></inertial>
    <collision><origin xyz="0 0 -0.1915" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.283"/></geometry></collision>
  </link>
  <link name="panda_link2">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.6469"/><inertia ixx="0.00368733" ixy="0" ixz="0" iyy="0.00368733" iyz="0" izz="0.00116442"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
  </link>
  <link name="panda_link3">
    <inertial><origin xyz="0 0 -0.145" rpy="0 0 0"/><mass value="3.2286"/><inertia ixx="0.0225195" ixy="0" ixz="0" iyy="0.0225195" iyz="0" izz="0.00581148"/></inertial>
    <collision><origin xyz="0 0 -0.145" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
  </link>
  <link name="panda_link4">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="3.5879"/><inertia ixx="0.020451" ixy="0" ixz="0" iyy="0.020451" iyz="0" izz="0.00645822"/></inertial>
    <collision><origin xyz="0 0 0" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
  </link>
  <link name="panda_link5">
    <inertial><origin xyz="0 0 -0.26" rpy="0 0 0"/><mass value="1.2259"/><inertia ixx="0.00604777" ixy="0" ixz="0" iyy="0.00604777" iyz="0" izz="0.00220662"/></inertial>
    <collision><origin xyz="0 0 -0.26" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision>
    <collision><origin xyz="0 0.08 -0.13" rpy="0 0 0"/><geometry><cylinder radius="0.025" length="0.14"/></geometry></collision>
  </link>
  <link name="panda_link6">
    <inertial><origin xyz="0 0 -0.03" rpy="0 0 0"/><mass value="1.6666"/><inertia ixx="0.00554144" ixy="0" ixz="0" iyy="0.00554144" iyz="0" izz="0.00208325"/></inertial>
    <collision><origin xyz="0 0 -0.03" rpy="0 0 0"/><geometry><cylinder radius="0.05" length="0.08"/></geometry></collision>
  </link>
  <link name="panda_link7">
    <inertial><origin xyz="0 0 0.01" rpy="0 0 0"/><mass value="0.7355"/><inertia ixx="0.00326072" ixy="0" ixz="0" iyy="0.00326072" iyz="0" izz="0.0005884"/></inertial>
    <collision><origin xyz="0 0 0.01" rpy="0 0 0"/><geometry><cylinder radius="0.04" length="0.14"/></geometry></collision>
  </link>
  <link name="panda_link8"/>
  <link name="panda_hand">
    <inertial><origin xyz="0 0 0.05" rpy="0 0 0"/><mass value="0.73"/><inertia ixx="0.00305231" ixy="0" ixz="0" iyy="0.000739125" iyz="0" izz="0.00305231"/></inertial>
    <collision><origin xyz="0 0 0.05" rpy="1.5707963267948966 0 0"/><geometry><cylinder radius="0.045" length="0.12"/></geometry></collision>
  </link>
  <link name="panda_grasp_centre"/>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/><child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/><child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/><child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/><child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/><child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/><child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <!-- The flange. -->
  <joint name="panda_joint8" type="fixed"><parent link="panda_link7"/><child link="panda_link8"/><origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <!-- The hand, rotated -pi/4 about the flange z axis, as the Franka Hand is mounted. -->
  <joint name="panda_hand_joint" type="fixed"><parent link="panda_link8"/><child link="panda_hand"/><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/></joint>
  <!-- The grasp centre {tf}, 0.1034 m out of the hand. Axes: x = approach direction (out of the
       palm, the hand's z), z = where a grasped rod's axis lies (across the palm, the hand's -x),
       y = the closing direction (the hand's y). A correct grasp of the rod has {tf} = {obj}. -->
  <joint name="panda_grasp_centre_joint" type="fixed"><parent link="panda_hand"/><child link="panda_grasp_centre"/><origin xyz="0 0 0.1034" rpy="0 -1.5707963267948966 0"/></joint>
</robot>
