<!--
  The tdes Panda with joint-position PD servos on the arm: general actuators with affine bias
  (2.2.2 rejects position kv), force = kp (ctrl - q) - kv qdot, clamped to the FCI torque limits.
  Gains are menagerie's; JointPositionController adds gravity compensation from qfrc_bias, so a
  held target does not sag. ctrlrange equals the joint range.
-->
<mujoco model="tdes_panda_servos">
  <compiler angle="radian" autolimits="true"/>
  <include file="panda.xml"/>
  <actuator>
    <general name="act1" joint="joint1" gainprm="4500" biasprm="0 -4500 -450" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <general name="act2" joint="joint2" gainprm="4500" biasprm="0 -4500 -450" biastype="affine"
             ctrlrange="-1.7628 1.7628" forcerange="-87 87"/>
    <general name="act3" joint="joint3" gainprm="3500" biasprm="0 -3500 -350" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-87 87"/>
    <general name="act4" joint="joint4" gainprm="3500" biasprm="0 -3500 -350" biastype="affine"
             ctrlrange="-3.0718 -0.0698" forcerange="-87 87"/>
    <general name="act5" joint="joint5" gainprm="2000" biasprm="0 -2000 -200" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <general name="act6" joint="joint6" gainprm="2000" biasprm="0 -2000 -200" biastype="affine"
             ctrlrange="-0.0175 3.7525" forcerange="-12 12"/>
    <general name="act7" joint="joint7" gainprm="2000" biasprm="0 -2000 -200" biastype="affine"
             ctrlrange="-2.8973 2.8973" forcerange="-12 12"/>
    <!-- gripper servo on the "split" tendon (mean finger opening, 0 closed .. 0.04 m open):
         force = 2000 (ctrl - L) - 100 Ldot (Isaac Lab's finger gains), limited to 70 N, about the
         Franka Hand's continuous grasp force; on a 4 cm cube it saturates, 35 N per finger -->
    <general name="gripper" tendon="split" gainprm="2000" biasprm="0 -2000 -100" biastype="affine"
             ctrlrange="0 0.04" forcerange="-70 70"/>
  </actuator>
</mujoco>
