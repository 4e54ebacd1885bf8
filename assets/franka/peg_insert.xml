<!--
  peg_insert: insert a held 8 mm peg into a fixed hole (Isaac Lab's Factory PegInsert, Peg8mm /
  Hole8mm). The arm is torque-driven (panda_motors.xml) by the operational-space controller in
  lib/tdes/env/osc_controller.h; the gripper servo holds the peg.

  Timing: physics dt 1/480 s (Factory: 1/120), decimation 32, so control stays at 15 Hz. At
  1/120 s the peg sinks into the wall by about the whole 0.057 mm radial clearance
  (docs/tasks.md, peg_insert); at ~500 Hz with the stiff contacts below it
  stays near 10% of it. Implicit integrator.

  Geometry (Factory's numbers, primitive geoms only):
  - hole: 8 boxes whose inner faces are tangent to a 8.1 mm circle, 25 mm deep, on a floor
    box; the walls are 6 mm thick. The hole is a mocap body (world-fixed, moved per episode by
    writing mocap_pos / mocap_quat); its frame is the hole root = the hole bottom, z up.
  - peg: a capsule of diameter 7.986 mm and total length 50 mm (0.114 mm diametral clearance),
    19 g, friction 0.75; its body frame is the peg root = the lowest point of the capsule, z
    along the peg axis. The round end acts as the chamfer the real parts have.
  Contacts on peg and hole: solref 0.01 1 (4.8 dt), solimp 0.99 0.999 1e-4, margin 0; the peg's
  condim 4 adds torsional friction, so the pads' area contact resists the peg pivoting about the
  pad normal (with condim 3 a pressed peg crept 6 degrees in 10 s even under Factory's grip). The peg has priority 1, so every peg contact (the finger pads included) uses
  the peg's friction and stiff parameters; mixed with the fingers' defaults the pads sank 1 mm
  into the light peg. The table top is z = 0 with the robot base on it at the origin.
-->
<mujoco model="tdes_peg_insert">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.00208333333333333333" integrator="implicit" cone="elliptic" impratio="10"/>
  <size nstack="150000" nconmax="120" njmax="600"/>
  <include file="panda_motors.xml"/>
  <!-- a gradient sky behind the scene in pictures and videos (no effect on the physics) -->
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.75" rgb2="0.15 0.18 0.22"
             width="32" height="192"/>
  </asset>

  <default>
    <default class="hole">
      <geom type="box" friction="0.75 0.005 0.0001" solref="0.01 1" solimp="0.99 0.999 0.0001"
            rgba="0.3 0.4 0.8 1"/>
    </default>
  </default>

  <worldbody>
    <!-- overview: hand, peg and hole up close (tdes-eval render and --video) -->
    <camera name="overview" pos="1.25 -0.8 0.6" xyaxes="0.730 0.684 0 -0.234 0.250 0.939"/>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -1.05" rgba="0.3 0.3 0.3 1"/>
    <geom name="table" type="box" size="0.55 0.7 0.025" pos="0.45 0 -0.025" rgba="0.6 0.5 0.4 1"/>

    <body name="hole" mocap="true" pos="0.6 0 0.05">
      <geom name="hole_floor" class="hole" size="0.0125 0.0125 0.003" pos="0 0 -0.003"/>
      <geom name="hole_wall0" class="hole" size="0.003 0.004163 0.0125" pos="0.00705 0 0.0125"/>
      <geom name="hole_wall1" class="hole" size="0.003 0.004163 0.0125"
            pos="0.004985 0.004985 0.0125" euler="0 0 0.78539816"/>
      <geom name="hole_wall2" class="hole" size="0.003 0.004163 0.0125" pos="0 0.00705 0.0125"
            euler="0 0 1.57079633"/>
      <geom name="hole_wall3" class="hole" size="0.003 0.004163 0.0125"
            pos="-0.004985 0.004985 0.0125" euler="0 0 2.35619449"/>
      <geom name="hole_wall4" class="hole" size="0.003 0.004163 0.0125" pos="-0.00705 0 0.0125"
            euler="0 0 3.14159265"/>
      <geom name="hole_wall5" class="hole" size="0.003 0.004163 0.0125"
            pos="-0.004985 -0.004985 0.0125" euler="0 0 -2.35619449"/>
      <geom name="hole_wall6" class="hole" size="0.003 0.004163 0.0125" pos="0 -0.00705 0.0125"
            euler="0 0 -1.57079633"/>
      <geom name="hole_wall7" class="hole" size="0.003 0.004163 0.0125"
            pos="0.004985 -0.004985 0.0125" euler="0 0 -0.78539816"/>
      <site name="hole_tip" pos="0 0 0.025" group="4" size="0.002" rgba="0 1 0 1"/>
    </body>

    <body name="peg" pos="0.6 0 0.2">
      <freejoint name="peg_joint"/>
      <geom name="peg" type="capsule" size="0.003993 0.021007" pos="0 0 0.025" mass="0.019"
            priority="1" condim="4" friction="0.75 0.005 0.0001" solref="0.01 1" solimp="0.99 0.999 0.0001"
            rgba="0.8 0.5 0.1 1"/>
    </body>
  </worldbody>

  <!-- home: Factory's reset joints (ctrl.reset_joints), fingers open; the peg parked above the
       default hole (every reset places it in the hand) -->
  <keyframe>
    <key name="home"
         qpos="0.0015178 -0.19651 -0.0014364 -1.9761 -0.00027717 1.7796 0.78556 0.04 0.04
               0.6 0 0.2 1 0 0 0"
         ctrl="0 0 0 0 0 0 0 0.04" mpos="0.6 0 0.05" mquat="1 0 0 0"/>
  </keyframe>
</mujoco>
