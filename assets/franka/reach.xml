<!--
  reach: move the TCP to a random point above the table (the fast sanity task, not in the paper).
  Physics 100 Hz (dt 0.01), policy 50 Hz, implicit integrator; the table top is z = 0 and the
  robot base sits on it at the origin, as in Isaac Lab's manipulation scenes.
-->
<mujoco model="tdes_reach">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.01" integrator="implicit"/>
  <size nstack="60000"/>
  <include file="panda_servos.xml"/>
  <!-- a gradient sky behind the scene in pictures and videos (no effect on the physics) -->
  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.55 0.65 0.75" rgb2="0.15 0.18 0.22"
             width="32" height="192"/>
  </asset>
  <worldbody>
    <!-- overview: arm, table and the target box (tdes-eval render and --video) -->
    <camera name="overview" pos="1.55 -1.05 0.85" xyaxes="0.659 0.753 0 -0.225 0.197 0.954"/>
    <light pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" type="plane" size="0 0 0.05" pos="0 0 -1.05" rgba="0.3 0.3 0.3 1"/>
    <geom name="table" type="box" size="0.55 0.7 0.025" pos="0.45 0 -0.025" rgba="0.6 0.5 0.4 1"/>
    <body name="target" mocap="true" pos="0.5 0 0.3">
      <geom name="target_marker" type="sphere" size="0.02" contype="0" conaffinity="0"
            group="2" rgba="0 1 0 0.4"/>
    </body>
  </worldbody>
  <keyframe>
    <key name="home" qpos="0 -0.569 0 -2.810 0 3.037 0.741 0.04 0.04"
         ctrl="0 -0.569 0 -2.810 0 3.037 0.741 0.04" mpos="0.5 0 0.3" mquat="1 0 0 0"/>
  </keyframe>
</mujoco>
