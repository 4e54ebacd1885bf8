<!--
  lift_cube: grasp a 4 cm cube from the table and carry it to a random target (Isaac Lab's
  Isaac-Lift-Cube-Franka-v0). Physics 100 Hz (dt 0.01), policy 50 Hz, implicit integrator.
  The table top is z = 0 with the robot base on it at the origin; the table is a finite box
  (x -0.1 .. 1.0, y -0.7 .. 0.7) so a cube pushed off it falls to the floor at z = -1.05.
  Cube: edge 0.04 m, mass 0.1 kg (the DexCube's true size and mass are unpublished; 4 cm is the
  common estimate of its scaled edge and 0.1 kg is a wooden/plastic block of that size).
  Grasp: elliptic friction cones with impratio 10 make the held cube stick instead of creeping
  (franka-mujoco.md 8.5); the gripper servo squeezes with up to 70 N (panda_servos.xml).
  Finger speed: the task's JointPositionController rate-limits the gripper target to 0.2 m/s
  (Isaac Lab's finger velocity limit) and the fingers carry armature 0.1 (panda.xml), so the
  8 mm pads close onto the cube without tunnelling; no damper is needed here (a large finger
  damping would soften the grasp contacts under the implicit integrator).
-->
<mujoco model="tdes_lift_cube">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" integrator="implicit" cone="elliptic" impratio="10"/>
  <size nstack="100000" nconmax="60" njmax="300"/>
  <include file="panda_impedance_servos.xml"/>
  <!-- a gradient sky behind the scene in pictures and videos (no effect on the physics) -->
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.75" rgb2="0.15 0.18 0.22"
             width="32" height="192"/>
  </asset>
  <worldbody>
    <!-- overview: arm, cube and the target box (tdes-eval render and --video) -->
    <camera name="overview" pos="1.55 -1.05 0.85" xyaxes="0.659 0.753 0 -0.225 0.197 0.954"/>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -1.05" rgba="0.3 0.3 0.3 1"/>
    <geom name="table" type="box" size="0.55 0.7 0.025" pos="0.45 0 -0.025" rgba="0.6 0.5 0.4 1"/>
    <body name="cube" pos="0.5 0 0.02">
      <freejoint name="cube_joint"/>
      <geom name="cube" type="box" size="0.02 0.02 0.02" mass="0.1" friction="1 0.005 0.0001"
            rgba="0.8 0.2 0.2 1"/>
    </body>
    <body name="target" mocap="true" pos="0.5 0 0.3">
      <geom name="target_marker" type="sphere" size="0.02" contype="0" conaffinity="0"
            group="2" rgba="0 1 0 0.4"/>
    </body>
  </worldbody>
  <keyframe>
    <key name="home" qpos="0 -0.569 0 -2.810 0 3.037 0.741 0.04 0.04  0.5 0 0.02 1 0 0 0"
         ctrl="0 -0.569 0 -2.810 0 3.037 0.741 0.04" mpos="0.5 0 0.3" mquat="1 0 0 0"/>
  </keyframe>
</mujoco>
