<!--
  tdes Franka Emika Panda, written from public facts (see docs/tasks.md):
  - kinematics: Franka FCI modified-DH table (every arm joint a hinge about its body z axis);
  - inertials: Gaz et al. 2019 (as used by franka_ros), fullinertia order Ixx Iyy Izz Ixy Ixz Iyz;
  - limits: FCI joint ranges; armature 0.1 and damping 1 on every joint;
  - collision: primitive capsules and boxes only (MuJoCo 2.2.2 has no collision midphase).
    Robot geoms use contype 2 / conaffinity 1: they touch the world and objects, never each other.
  - gripper: two fingers coupled by a joint equality, driven through the "split" tendon. Finger
    joints take menagerie's armature 0.1 and damping 1 like the arm: with 0.01 / 5 the 15 g
    fingers had h D / M of about 37 at dt 1/60, so the implicit integrator scaled their
    constraint impulses down that much and the pads overshot their limits and tunnelled through
    thin objects (docs/tasks_open_drawer.md).
  This file holds no actuators: panda_servos.xml (joint-position PD servos) and panda_motors.xml
  (joint torques for operational-space control) each include it and add the arm's actuators
  act1..act7 followed by the gripper servo, so a scene picks its control mode with one include
  and actuator order is always arm 0-6, gripper 7 (keyframe ctrl follows that order).
  Named points: site "tcp" (hand + 0.1034 z, Isaac Lab's ee_tcp), site "fingertip_centered"
  (hand + 0.112071 z, Factory), sites "left_tip"/"right_tip" (finger + 0.046 z).
-->
<mujoco model="tdes_panda">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="panda">
      <joint armature="0.1" damping="1" axis="0 0 1"/>
      <geom type="capsule" contype="2" conaffinity="1" group="3" rgba="0.95 0.95 0.95 1"
            condim="3" friction="1 0.005 0.0001"/>
      <site group="4" size="0.005" rgba="1 0 0 1"/>
      <default class="finger">
        <joint type="slide" axis="0 1 0" range="0 0.04" armature="0.1" damping="1"/>
        <geom type="box" rgba="0.25 0.25 0.25 1" friction="1.5 0.005 0.0001"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="link0" childclass="panda">
      <inertial pos="-0.041018 -0.00014 0.049974" mass="0.629769"
                fullinertia="0.00315 0.00388 0.004285 8.2904e-07 0.00015 8.2299e-06"/>
      <geom name="link0_c" type="cylinder" size="0.09 0.07" pos="-0.04 0 0.07"/>
      <body name="link1" pos="0 0 0.333">
        <inertial pos="0.003875 0.002081 -0.04762" mass="4.970684"
                  fullinertia="0.70337 0.70661 0.009117 -0.000139 0.006772 0.019169"/>
        <joint name="joint1" range="-2.8973 2.8973"/>
        <geom name="link1_c" size="0.06" fromto="0 0 -0.19 0 0 -0.04"/>
        <body name="link2" quat="0.7071068 -0.7071068 0 0">
          <inertial pos="-0.003141 -0.02872 0.003495" mass="0.646926"
                    fullinertia="0.007962 0.02811 0.025995 -0.003925 0.010254 0.000704"/>
          <joint name="joint2" range="-1.7628 1.7628"/>
          <geom name="link2_c" size="0.06" fromto="0 0 -0.06 0 0 0.06"/>
          <geom name="link2_arm" size="0.055" fromto="0 0 0 0 -0.18 0"/>
          <body name="link3" pos="0 -0.316 0" quat="0.7071068 0.7071068 0 0">
            <inertial pos="0.027518 0.039252 -0.066502" mass="3.228604"
                      fullinertia="0.037242 0.036155 0.01083 -0.004761 -0.011396 -0.012805"/>
            <joint name="joint3" range="-2.8973 2.8973"/>
            <geom name="link3_c" size="0.055" fromto="0 0 -0.14 0 0 -0.04"/>
            <geom name="link3_elbow" size="0.055" fromto="0.0825 0 -0.06 0.0825 0 0.04"/>
            <body name="link4" pos="0.0825 0 0" quat="0.7071068 0.7071068 0 0">
              <inertial pos="-0.05317 0.104419 0.027454" mass="3.587895"
                        fullinertia="0.025853 0.019552 0.028323 0.007796 -0.001332 0.008641"/>
              <joint name="joint4" range="-3.0718 -0.0698"/>
              <geom name="link4_c" size="0.055" fromto="0 0 -0.05 0 0 0.05"/>
              <geom name="link4_arm" size="0.05" fromto="-0.0825 0.08 0 -0.0825 0.2 0"/>
              <body name="link5" pos="-0.0825 0.384 0" quat="0.7071068 -0.7071068 0 0">
                <inertial pos="-0.011953 0.041065 -0.038437" mass="1.225946"
                          fullinertia="0.035549 0.029474 0.008627 -0.002117 -0.004037 0.000229"/>
                <joint name="joint5" range="-2.8973 2.8973"/>
                <geom name="link5_c" size="0.05" fromto="0 0 -0.26 0 0 -0.1"/>
                <geom name="link5_wrist" size="0.045" fromto="0 0.08 -0.1 0 0.08 0"/>
                <body name="link6" quat="0.7071068 0.7071068 0 0">
                  <inertial pos="0.060149 -0.014117 -0.010517" mass="1.666555"
                            fullinertia="0.001964 0.004354 0.005433 0.000109 -0.001158 0.000341"/>
                  <joint name="joint6" range="-0.0175 3.7525"/>
                  <geom name="link6_c" size="0.05" fromto="0 0 -0.04 0 0 0.02"/>
                  <geom name="link6_arm" size="0.045" fromto="0.0 0 0 0.088 0 0"/>
                  <body name="link7" pos="0.088 0 0" quat="0.7071068 0.7071068 0 0">
                    <inertial pos="0.010517 -0.004252 0.061597" mass="0.735522"
                              fullinertia="0.012516 0.010027 0.004815 -0.000428 -0.001196 -0.000741"/>
                    <joint name="joint7" range="-2.8973 2.8973"/>
                    <geom name="link7_c" size="0.045" fromto="0 0 -0.02 0 0 0.08"/>
                    <body name="hand" pos="0 0 0.107" quat="0.9238795 0 0 -0.3826834">
                      <inertial pos="-0.01 0 0.03" mass="0.73" diaginertia="0.001 0.0025 0.0017"/>
                      <geom name="hand_c" type="box" size="0.025 0.095 0.028" pos="0 0 0.03"/>
                      <site name="tcp" pos="0 0 0.1034"/>
                      <site name="fingertip_centered" pos="0 0 0.112071"/>
                      <body name="left_finger" pos="0 0 0.0584">
                        <inertial pos="0 0 0" mass="0.015" diaginertia="2.375e-06 2.375e-06 7.5e-07"/>
                        <joint name="finger_joint1" class="finger"/>
                        <geom name="left_finger_c" class="finger" size="0.0085 0.005 0.018"
                              pos="0 0.0075 0.018"/>
                        <geom name="left_pad" class="finger" size="0.0085 0.004 0.0085"
                              pos="0 0.0055 0.0445"/>
                        <site name="left_tip" pos="0 0.0015 0.046"/>
                      </body>
                      <body name="right_finger" pos="0 0 0.0584" quat="0 0 0 1">
                        <inertial pos="0 0 0" mass="0.015" diaginertia="2.375e-06 2.375e-06 7.5e-07"/>
                        <joint name="finger_joint2" class="finger"/>
                        <geom name="right_finger_c" class="finger" size="0.0085 0.005 0.018"
                              pos="0 0.0075 0.018"/>
                        <geom name="right_pad" class="finger" size="0.0085 0.004 0.0085"
                              pos="0 0.0055 0.0445"/>
                        <site name="right_tip" pos="0 0.0015 0.046"/>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <exclude body1="link0" body2="link1"/>
  </contact>

  <tendon>
    <fixed name="split">
      <joint joint="finger_joint1" coef="0.5"/>
      <joint joint="finger_joint2" coef="0.5"/>
    </fixed>
  </tendon>

  <equality>
    <joint joint1="finger_joint1" joint2="finger_joint2" solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </equality>
</mujoco>
