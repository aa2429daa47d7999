<!--
  The field: an 8 x 8 m carpet bordered by walls (the ball cannot roll away), an orange
  ball (r = 0.04 m, 0.05 kg) and up to three robot-sized obstacles that can hide the
  ball. Includes the robot from aibo.xml.

  Geom groups: 0 = field and walls (never between the camera and the ball), 1 = ball and
  obstacles (what can be seen or hide it), 2/3 = robot visual/collision (aibo.xml).
  Unused obstacles are parked outside the walls.
-->
<mujoco model="aibo approach ball scene">
  <include file="aibo.xml"/>

  <option timestep="0.005" integrator="implicitfast" solver="Newton" cone="pyramidal"
          iterations="50" ls_iterations="20"/>

  <statistic center="0 0 0.1" extent="1.0"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="120" elevation="-25" offwidth="1280" offheight="960"/>
    <!-- Fine spheres, so rendered images match the exact ray-cast ball. -->
    <quality shadowsize="2048" numslices="96" numstacks="48"/>
  </visual>

  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.3 0.5 0.7" rgb2="0 0 0" width="512" height="3072"/>
    <texture type="2d" name="carpet" builtin="checker" mark="edge" rgb1="0.20 0.50 0.25"
             rgb2="0.18 0.46 0.23" markrgb="0.9 0.9 0.9" width="300" height="300"/>
    <material name="carpet" texture="carpet" texuniform="true" texrepeat="8 8" reflectance="0"/>
    <material name="wall" rgba="0.95 0.95 0.95 1"/>
    <material name="ball" rgba="1.0 0.45 0.05 1"/>
    <material name="obstacle" rgba="0.25 0.3 0.8 1"/>
  </asset>

  <default>
    <!-- Contact bits (see aibo.xml): the floor touches bit 2, walls and obstacles 2 and 4,
         the ball everything. -->
    <default class="field">
      <geom contype="1" conaffinity="2" group="0" friction="1.0 0.005 0.0001"/>
      <default class="wall">
        <geom type="box" conaffinity="6" material="wall"/>
      </default>
    </default>
    <default class="obstacle">
      <geom type="cylinder" size="0.1 0.1" pos="0 0 0.1" material="obstacle" contype="1"
            conaffinity="6" group="1"/>
    </default>
  </default>

  <worldbody>
    <light pos="0 0 4" dir="0 0 -1" directional="true" diffuse="0.5 0.5 0.5"/>
    <geom name="floor" class="field" type="plane" size="4 4 0.05" material="carpet"/>
    <geom name="wall_north" class="wall" size="4.1 0.05 0.1" pos="0 4.05 0.1"/>
    <geom name="wall_south" class="wall" size="4.1 0.05 0.1" pos="0 -4.05 0.1"/>
    <geom name="wall_east" class="wall" size="0.05 4.0 0.1" pos="4.05 0 0.1"/>
    <geom name="wall_west" class="wall" size="0.05 4.0 0.1" pos="-4.05 0 0.1"/>

    <!-- The whole field from above one side (the robot's "overview" camera is in aibo.xml). -->
    <camera name="field" pos="0 -6.5 6.5" xyaxes="1 0 0 0 0.707 0.707"/>

    <body name="ball" pos="1 0 0.04">
      <freejoint name="ball"/>
      <geom name="ball" type="sphere" size="0.04" mass="0.05" material="ball" condim="6"
            contype="1" conaffinity="7" group="1" friction="0.8 0.005 0.0005"/>
    </body>

    <body name="obstacle_0" mocap="true" pos="-6 -6 0"><geom name="obstacle_0" class="obstacle"/></body>
    <body name="obstacle_1" mocap="true" pos="-6 -5.5 0"><geom name="obstacle_1" class="obstacle"/></body>
    <body name="obstacle_2" mocap="true" pos="-6 -5 0"><geom name="obstacle_2" class="obstacle"/></body>
  </worldbody>

  <keyframe>
    <!-- Standing: feet under the hips, knees at about 91 deg, head 0.2 rad down. -->
    <key name="home"
         qpos="0 0 0.13 1 0 0 0
               0 0.2
               0 0.7954 -1.5908  0 0.7954 -1.5908  0 -0.7954 1.5908  0 -0.7954 1.5908
               1 0 0.04 1 0 0 0"
         ctrl="0 0.7954 -1.5908  0 0.7954 -1.5908  0 -0.7954 1.5908  0 -0.7954 1.5908  0 0.2"/>
  </keyframe>
</mujoco>
