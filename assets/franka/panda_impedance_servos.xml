<!--
  The tdes Panda with joint-position servos at libfranka's joint-impedance gains (the stiffness
  600/600/600/600/250/150/50 N m/rad and damping 50/50/50/50/30/25/15 N m s/rad of its
  joint_impedance_control example), as general actuators with affine bias, clamped to the FCI
  torques. JointPositionController adds gravity compensation from qfrc_bias, as the robot does.
  lift_cube uses these instead of panda_servos.xml's menagerie gains (4500-2000), under which PPO
  learned to carry the cube with the gripper open, the cube 1-1.6 cm deep in the hand and finger
  boxes (docs/tasks.md, lift_cube, Differences). ctrlrange equals the joint range.
-->
<mujoco model="tdes_panda_impedance_servos">
  <compiler angle="radian" autolimits="true"/>
  <include file="panda.xml"/>
  <actuator>
    <general name="act1" joint="joint1" gainprm="600" biasprm="0 -600 -50" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <general name="act2" joint="joint2" gainprm="600" biasprm="0 -600 -50" biastype="affine"
             ctrlrange="-1.7628 1.7628" forcerange="-87 87"/>
    <general name="act3" joint="joint3" gainprm="600" biasprm="0 -600 -50" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <general name="act4" joint="joint4" gainprm="600" biasprm="0 -600 -50" biastype="affine"
             ctrlrange="-3.0718 -0.0698" forcerange="-87 87"/>
    <general name="act5" joint="joint5" gainprm="250" biasprm="0 -250 -30" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <general name="act6" joint="joint6" gainprm="150" biasprm="0 -150 -25" biastype="affine"
             ctrlrange="-0.0175 3.7525" forcerange="-12 12"/>
    <general name="act7" joint="joint7" gainprm="50" biasprm="0 -50 -15" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <!-- gripper servo on the "split" tendon (mean finger opening, 0 closed .. 0.04 m open):
         force = 2000 (ctrl - L) - 100 Ldot (Isaac Lab's finger gains), limited to 70 N, about the
         Franka Hand's continuous grasp force; on a 4 cm cube it saturates, 35 N per finger -->
    <general name="gripper" tendon="split" gainprm="2000" biasprm="0 -2000 -100" biastype="affine"
             ctrlrange="0 0.04" forcerange="-70 70"/>
  </actuator>
</mujoco>
