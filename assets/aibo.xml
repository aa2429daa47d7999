<!--
  AIBO-sized quadruped (Sony ERS-210 scale): 1.50 kg, 0.255 m long, 0.146 m wide.

  Torso 0.19 x 0.09 x 0.08 m (1.0 kg); per leg an abduction joint (x axis), a hip pitch
  and a knee (y axis), thigh and shin 0.07 m, foot sphere r = 0.012 m; front knees bend
  backward, rear knees forward; standing hip height 0.11 m. Head on a pan (z) and a tilt
  (y, positive = nose down) joint, with the 88 x 60 pixel camera "head_camera" in front
  (57.6 x 41.1 deg field of view, square pixels).

  Geom groups: 2 = visual (what the camera and renderer see), 3 = collision (hidden).
  Robot collision geoms touch the floor, ball and obstacles, never each other.
  Joints and actuators are looked up by name (FL_abduct, FL_hip, FL_knee, ..., head_pan,
  head_tilt); never index qpos by position.
-->
<mujoco model="aibo">
  <compiler angle="radian" autolimits="true"/>

  <default>
    <default class="aibo">
      <joint damping="0.2" armature="0.002"/>
      <position kp="10" forcerange="-3 3"/>
      <geom material="aibo_white"/>
      <default class="abduct">
        <joint axis="1 0 0" range="-0.6 0.6"/>
        <position ctrlrange="-0.6 0.6"/>
      </default>
      <default class="hip">
        <joint axis="0 1 0" range="-1.6 1.6"/>
        <position ctrlrange="-1.6 1.6"/>
      </default>
      <default class="front_knee">
        <joint axis="0 1 0" range="-2.6 0.2"/>
        <position ctrlrange="-2.6 0.2"/>
      </default>
      <default class="rear_knee">
        <joint axis="0 1 0" range="-0.2 2.6"/>
        <position ctrlrange="-0.2 2.6"/>
      </default>
      <default class="pan">
        <joint axis="0 0 1" range="-1.6 1.6" damping="0.05" armature="0.001"/>
        <position kp="2" forcerange="-1 1" ctrlrange="-1.6 1.6"/>
      </default>
      <default class="tilt">
        <joint axis="0 1 0" range="-0.3 1.3" damping="0.05" armature="0.001"/>
        <position kp="2" forcerange="-1 1" ctrlrange="-0.3 1.3"/>
      </default>
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
        <!-- Leg geometry, so that the four leg blocks differ only by names. -->
        <default class="thigh_visual">
          <geom type="capsule" fromto="0 0 0 0 0 -0.07" size="0.013"/>
        </default>
        <default class="shin_visual">
          <geom type="capsule" fromto="0 0 0 0 0 -0.07" size="0.01"/>
        </default>
        <default class="foot_visual">
          <geom type="sphere" size="0.012" pos="0 0 -0.07" material="aibo_dark"/>
        </default>
      </default>
      <!-- Contact bits: 2 = touches the floor (feet, torso, head), 4 = touches only the
           ball, walls and obstacles (thighs, shins: they reach the floor only in a fall). -->
      <default class="collision">
        <geom contype="2" conaffinity="0" group="3" density="0" friction="1.0 0.005 0.0001"/>
        <default class="limb">
          <geom type="capsule" contype="4"/>
          <default class="thigh_collision">
            <geom fromto="0 0 -0.01 0 0 -0.06" size="0.012"/>
          </default>
          <default class="shin_collision">
            <geom fromto="0 0 -0.01 0 0 -0.055" size="0.009"/>
          </default>
        </default>
        <default class="foot">
          <geom type="sphere" size="0.012" pos="0 0 -0.07" condim="3" priority="1"/>
          <site pos="0 0 -0.07" size="0.005"/>
        </default>
      </default>
    </default>
  </default>

  <asset>
    <material name="aibo_white" rgba="0.92 0.92 0.90 1"/>
    <material name="aibo_dark" rgba="0.15 0.15 0.17 1"/>
    <material name="aibo_lens" rgba="0.05 0.05 0.08 1"/>
  </asset>

  <worldbody>
    <body name="torso" pos="0 0 0.13" childclass="aibo">
      <freejoint name="root"/>
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.00121 0.00354 0.00368"/>
      <geom name="torso_visual" class="visual" type="box" size="0.095 0.045 0.04"/>
      <geom name="torso_collision" class="collision" type="box" size="0.095 0.045 0.04"/>
      <site name="torso_site" pos="0 0 0" size="0.01"/>
      <!-- Follows the robot's position (not its heading), looking down at it. -->
      <camera name="overview" mode="trackcom" pos="-1.0 -1.0 0.9" xyaxes="0.707 -0.707 0 0.38 0.38 0.84"/>

      <body name="neck" pos="0.08 0 0.045">
        <inertial pos="0 0 0.02" mass="0.02" diaginertia="4e-6 4e-6 2e-6"/>
        <joint name="head_pan" class="pan"/>
        <geom name="neck_visual" class="visual" type="capsule" fromto="0 0 0 0 0 0.035"
              size="0.012" material="aibo_dark"/>
        <body name="head" pos="0 0 0.045">
          <inertial pos="0.02 0 0" mass="0.12" diaginertia="6e-5 6e-5 5e-5"/>
          <joint name="head_tilt" class="tilt"/>
          <geom name="head_visual" class="visual" type="ellipsoid" size="0.045 0.035 0.03"
                pos="0.015 0 0"/>
          <geom name="head_collision" class="collision" type="sphere" size="0.035"
                pos="0.015 0 0"/>
          <geom name="muzzle_visual" class="visual" type="box" size="0.012 0.018 0.012"
                pos="0.062 0 -0.012" material="aibo_dark"/>
          <geom name="lens_visual" class="visual" type="cylinder" size="0.006 0.002"
                pos="0.0745 0 0.004" zaxis="1 0 0" material="aibo_lens"/>
          <!-- Looks along the head's +x; image x to the robot's right, y up. -->
          <camera name="head_camera" pos="0.078 0 0.004" xyaxes="0 -1 0 0 0 1"
                  fovy="41.1" resolution="88 60"/>
        </body>
      </body>

      <!-- Legs. Joint chain per leg: abduction (x), hip pitch (y), knee (y). -->
      <body name="FL_leg" pos="0.065 0.06 -0.02">
        <joint name="FL_abduct" class="abduct"/>
        <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>
        <body name="FL_thigh">
          <joint name="FL_hip" class="hip"/>
          <inertial pos="0 0 -0.035" mass="0.05" diaginertia="2.3e-5 2.3e-5 3e-6"/>
          <geom name="FL_thigh_visual" class="thigh_visual"/>
          <geom name="FL_thigh_collision" class="thigh_collision"/>
          <body name="FL_shin" pos="0 0 -0.07">
            <joint name="FL_knee" class="front_knee"/>
            <inertial pos="0 0 -0.04" mass="0.04" diaginertia="2e-5 2e-5 2e-6"/>
            <geom name="FL_shin_visual" class="shin_visual"/>
            <geom name="FL_shin_collision" class="shin_collision"/>
            <geom name="FL_foot_visual" class="foot_visual"/>
            <geom name="FL_foot" class="foot"/>
            <site name="FL_foot_site" class="foot"/>
          </body>
        </body>
      </body>
      <body name="FR_leg" pos="0.065 -0.06 -0.02">
        <joint name="FR_abduct" class="abduct"/>
        <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>
        <body name="FR_thigh">
          <joint name="FR_hip" class="hip"/>
          <inertial pos="0 0 -0.035" mass="0.05" diaginertia="2.3e-5 2.3e-5 3e-6"/>
          <geom name="FR_thigh_visual" class="thigh_visual"/>
          <geom name="FR_thigh_collision" class="thigh_collision"/>
          <body name="FR_shin" pos="0 0 -0.07">
            <joint name="FR_knee" class="front_knee"/>
            <inertial pos="0 0 -0.04" mass="0.04" diaginertia="2e-5 2e-5 2e-6"/>
            <geom name="FR_shin_visual" class="shin_visual"/>
            <geom name="FR_shin_collision" class="shin_collision"/>
            <geom name="FR_foot_visual" class="foot_visual"/>
            <geom name="FR_foot" class="foot"/>
            <site name="FR_foot_site" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RL_leg" pos="-0.065 0.06 -0.02">
        <joint name="RL_abduct" class="abduct"/>
        <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>
        <body name="RL_thigh">
          <joint name="RL_hip" class="hip"/>
          <inertial pos="0 0 -0.035" mass="0.05" diaginertia="2.3e-5 2.3e-5 3e-6"/>
          <geom name="RL_thigh_visual" class="thigh_visual"/>
          <geom name="RL_thigh_collision" class="thigh_collision"/>
          <body name="RL_shin" pos="0 0 -0.07">
            <joint name="RL_knee" class="rear_knee"/>
            <inertial pos="0 0 -0.04" mass="0.04" diaginertia="2e-5 2e-5 2e-6"/>
            <geom name="RL_shin_visual" class="shin_visual"/>
            <geom name="RL_shin_collision" class="shin_collision"/>
            <geom name="RL_foot_visual" class="foot_visual"/>
            <geom name="RL_foot" class="foot"/>
            <site name="RL_foot_site" class="foot"/>
          </body>
        </body>
      </body>
      <body name="RR_leg" pos="-0.065 -0.06 -0.02">
        <joint name="RR_abduct" class="abduct"/>
        <inertial pos="0 0 0" mass="0.001" diaginertia="1e-7 1e-7 1e-7"/>
        <body name="RR_thigh">
          <joint name="RR_hip" class="hip"/>
          <inertial pos="0 0 -0.035" mass="0.05" diaginertia="2.3e-5 2.3e-5 3e-6"/>
          <geom name="RR_thigh_visual" class="thigh_visual"/>
          <geom name="RR_thigh_collision" class="thigh_collision"/>
          <body name="RR_shin" pos="0 0 -0.07">
            <joint name="RR_knee" class="rear_knee"/>
            <inertial pos="0 0 -0.04" mass="0.04" diaginertia="2e-5 2e-5 2e-6"/>
            <geom name="RR_shin_visual" class="shin_visual"/>
            <geom name="RR_shin_collision" class="shin_collision"/>
            <geom name="RR_foot_visual" class="foot_visual"/>
            <geom name="RR_foot" class="foot"/>
            <site name="RR_foot_site" class="foot"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <position name="FL_abduct" joint="FL_abduct" class="abduct"/>
    <position name="FL_hip" joint="FL_hip" class="hip"/>
    <position name="FL_knee" joint="FL_knee" class="front_knee"/>
    <position name="FR_abduct" joint="FR_abduct" class="abduct"/>
    <position name="FR_hip" joint="FR_hip" class="hip"/>
    <position name="FR_knee" joint="FR_knee" class="front_knee"/>
    <position name="RL_abduct" joint="RL_abduct" class="abduct"/>
    <position name="RL_hip" joint="RL_hip" class="hip"/>
    <position name="RL_knee" joint="RL_knee" class="rear_knee"/>
    <position name="RR_abduct" joint="RR_abduct" class="abduct"/>
    <position name="RR_hip" joint="RR_hip" class="hip"/>
    <position name="RR_knee" joint="RR_knee" class="rear_knee"/>
    <position name="head_pan" joint="head_pan" class="pan"/>
    <position name="head_tilt" joint="head_tilt" class="tilt"/>
  </actuator>
</mujoco>
