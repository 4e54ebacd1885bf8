<!--
  open_drawer: grasp the handle of a cabinet's top drawer and pull it open (Isaac Lab's
  Isaac-Open-Drawer-Franka-v0). Physics 120 Hz (dt 1/120), two physics steps per policy step
  (control 60 Hz), implicit integrator. At dt 1/60 the 70 N pinch sank the pads 4 mm into the
  20 mm bar (MuJoCo clamps solref's 0.02 s time constant to 2 dt, so contacts and joint limits
  are twice as soft) and in 11% of episodes a pad tunnelled through it during the pull. The robot base stands on the floor (z = 0) at the origin.

  Cabinet (the project's own box model of the Sektion cabinet): root at (0.9, 0, 0.4) rotated
  180 deg about z, so the cabinet frame's +x points at the robot. Isaac Lab puts the root at
  x = 0.8; there a level grasp needs joint 2 past its limit once the drawer is more than about
  0.29 m open, so tdes moves the cabinet 0.1 m away (docs/tasks_open_drawer.md).
  Carcass 0.56 deep, 0.60 wide, 0.80 tall, standing on the floor; the lower part is one fixed
  front (Isaac's doors and bottom drawer stay shut in this task). The top drawer slides along
  cabinet +x on "drawer_joint", range [0, 0.4] m, with Isaac's passive drive as a joint
  spring-damper toward closed (stiffness 10 N/m, damping 1 N s/m). The handle bar is 15 cm long
  (along y), 10 mm deep (Isaac: about 14; deeper bars catch on the finger bodies behind the
  pads) and 20 mm tall, on two standoffs at y = +-0.07. Its centre, site "handle", sits at
  cabinet (0.3565, 0, 0.3272), i.e. world (0.5435 - q, 0, 0.7272). The site's axes are the
  drawer's: x out of the drawer front (world -x), y along the bar, z up.

  Contacts: cabinet geoms use contype 0 / conaffinity 2, so they touch the robot (contype 2)
  and nothing else: the drawer slides on its joint, not on the carcass. Handle geoms take
  priority with stiff solimp so the pinching pads do not sink into the bar. Elliptic cones with
  impratio 10 against creep.
  Sizes: nconmax 80 / njmax 400 are about 4x and 6x the most measured (20 contacts, 63 rows).
-->
<mujoco model="tdes_open_drawer">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.008333333333333333" integrator="implicit" cone="elliptic" impratio="10"/>
  <size nstack="100000" nconmax="80" njmax="400"/>
  <include file="panda_servos.xml"/>
  <!-- a gradient sky behind the scene in pictures and videos (no effect on the physics) -->
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.75" rgb2="0.15 0.18 0.22"
             width="32" height="192"/>
  </asset>

  <default>
    <default class="cabinet">
      <geom type="box" contype="0" conaffinity="2" condim="3" friction="1 0.005 0.0001"
            rgba="0.85 0.85 0.8 1"/>
      <default class="handle">
        <geom priority="1" solimp="0.99 0.9999 0.001" rgba="0.4 0.4 0.45 1"/>
      </default>
    </default>
  </default>

  <worldbody>
    <!-- overview: arm and cabinet from the side, the drawer sliding across the picture
         (tdes-eval render and --video) -->
    <camera name="overview" pos="0.05 -1.5 1.25" xyaxes="0.939 -0.344 0.000 0.146 0.399 0.905"/>
    <light pos="0 0 2.5" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" rgba="0.3 0.3 0.3 1"/>

    <body name="cabinet" pos="0.9 0 0.4" quat="0 0 0 1" childclass="cabinet">
      <geom name="carcass_bottom" size="0.28 0.30 0.01" pos="0.01 0 -0.39"/>
      <geom name="carcass_top" size="0.28 0.30 0.01" pos="0.01 0 0.39"/>
      <geom name="carcass_left" size="0.28 0.01 0.38" pos="0.01 0.29 0"/>
      <geom name="carcass_right" size="0.28 0.01 0.38" pos="0.01 -0.29 0"/>
      <geom name="carcass_back" size="0.01 0.28 0.38" pos="-0.26 0 0"/>
      <geom name="carcass_divider" size="0.27 0.28 0.01" pos="0.02 0 0.21"/>
      <geom name="lower_front" size="0.01 0.28 0.29" pos="0.28 0 -0.09"/>

      <body name="drawer" pos="0 0 0.3">
        <joint name="drawer_joint" type="slide" axis="1 0 0" range="0 0.4" stiffness="10"
               springref="0" damping="1"/>
        <inertial pos="0.05 0 -0.03" mass="2.0" diaginertia="0.06 0.06 0.1"/>
        <geom name="drawer_front" size="0.01 0.275 0.075" pos="0.30 0 0"/>
        <geom name="drawer_floor" size="0.26 0.26 0.005" pos="0.03 0 -0.065"/>
        <geom name="drawer_left" size="0.26 0.005 0.05" pos="0.03 0.255 -0.01"/>
        <geom name="drawer_right" size="0.26 0.005 0.05" pos="0.03 -0.255 -0.01"/>
        <geom name="drawer_back" size="0.005 0.25 0.05" pos="-0.225 0 -0.01"/>
        <geom name="standoff_left" class="handle" type="cylinder" size="0.006 0.0208"
              pos="0.3305 0.07 0.0272" quat="0.7071068 0 0.7071068 0"/>
        <geom name="standoff_right" class="handle" type="cylinder" size="0.006 0.0208"
              pos="0.3305 -0.07 0.0272" quat="0.7071068 0 0.7071068 0"/>
        <geom name="handle_bar" class="handle" size="0.005 0.075 0.01" pos="0.3565 0 0.0272"
              friction="1.25 0.005 0.0001"/>
        <site name="handle" pos="0.3565 0 0.0272" size="0.005" group="4" rgba="0 1 0 1"/>
      </body>
    </body>
  </worldbody>

  <keyframe>
    <key name="home" qpos="0 -0.569 0 -2.810 0 3.037 0.741 0.04 0.04  0"
         ctrl="0 -0.569 0 -2.810 0 3.037 0.741 0.04"/>
  </keyframe>
</mujoco>
