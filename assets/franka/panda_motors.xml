<!--
  The tdes Panda with direct joint-torque motors on the arm, for operational-space control
  computed in C++ (peg_insert), clamped to the FCI torque limits: 87 N m on joints 1-4, 12 N m
  on joints 5-7.
-->
<mujoco model="tdes_panda_motors">
  <compiler angle="radian" autolimits="true"/>
  <include file="panda.xml"/>
  <actuator>
    <motor name="act1" joint="joint1" ctrlrange="-87 87"/>
    <motor name="act2" joint="joint2" ctrlrange="-87 87"/>
    <motor name="act3" joint="joint3" ctrlrange="-87 87"/>
    <motor name="act4" joint="joint4" ctrlrange="-87 87"/>
    <motor name="act5" joint="joint5" ctrlrange="-12 12"/>
    <motor name="act6" joint="joint6" ctrlrange="-12 12"/>
    <motor name="act7" joint="joint7" ctrlrange="-12 12"/>
    <!-- gripper servo on the "split" tendon (mean finger opening, 0 closed .. 0.04 m open):
         force = 2000 (ctrl - L) - 100 Ldot (Isaac Lab's finger gains), limited to 70 N, about the
         Franka Hand's continuous grasp force; on a 4 cm cube it saturates, 35 N per finger -->
    <general name="gripper" tendon="split" gainprm="2000" biasprm="0 -2000 -100" biastype="affine"
             ctrlrange="0 0.04" forcerange="-70 70"/>
  </actuator>
</mujoco>
