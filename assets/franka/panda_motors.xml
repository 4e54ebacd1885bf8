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
    <!-- gripper servo on the "split" tendon (mean finger opening, 0 closed .. 0.04 m open) with
         Factory's finger gains: each finger gets half the tendon force, so tendon kp 15000 and kv
         346, limited to 80 N, are Factory's 7500 N/m, 173 N s/m and 40 N per finger. On the 8 mm
         peg (finger joints 2.5 mm from closed) that squeezes with about 19 N per finger; Isaac
         Lab's 2000/100 on the tendon gave 2.5 N, and the peg pivoted up to 23 degrees in the hand
         when a policy struck the hole's rim with it (docs/tasks.md, peg_insert) -->
    <general name="gripper" tendon="split" gainprm="15000" biasprm="0 -15000 -346" biastype="affine"
             ctrlrange="0 0.04" forcerange="-80 80"/>
  </actuator>
</mujoco>
