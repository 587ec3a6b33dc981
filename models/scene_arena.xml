<!--
  The default world of sag: a flat floor in a 12 m x 12 m room with neutral walls, a wooden stool and a blue
  bottle (the only blue thing in the scene: colour segmentation looks for it). The scenario file places the
  robot, the stool and the bottle; the positions below are only the defaults. A second stool ("stool2") waits
  in a corner for scenarios that need a second place to put the bottle, and an invisible, collision-free mocap
  body ("carrier", a person's hand) can carry the bottle through the weld "carry_bottle" (sim/object_mover.h).
-->
<mujoco model="sag_arena">
  <include file="hyqreal_gen3.xml"/>

  <!-- 1 kHz physics; elliptic friction cones (facts 1.6: HyQReal1 MJCF uses impratio 100). -->
  <option timestep="0.001" cone="elliptic" impratio="100" integrator="Euler"/>
  <visual>
    <!-- near/far planes are fractions of the model extent; RGB-D depth is linearised with them. -->
    <map znear="0.002" zfar="0.8"/>
    <quality shadowsize="0" offsamples="0"/>  <!-- no multisampling: 3x faster, colour and depth from one surface at edges -->
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <!-- Neutral grey sky and floor: nothing here may look blue to the segmentation. -->
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.82 0.82 0.80" rgb2="0.82 0.82 0.80"
             width="32" height="32"/>
    <texture name="floor" type="2d" builtin="checker" rgb1="0.55 0.53 0.50" rgb2="0.45 0.44 0.42"
             width="512" height="512"/>
    <material name="floor" texture="floor" texrepeat="12 12" reflectance="0"/>
    <material name="wall" rgba="0.80 0.78 0.72 1"/>
    <material name="wood" rgba="0.55 0.36 0.20 1"/>
    <material name="bottle_blue" rgba="0.05 0.20 0.85 1"/>
  </asset>

  <worldbody>
    <light name="sun" directional="true" pos="0 0 5" dir="0.3 0.2 -1" diffuse="0.6 0.6 0.6" castshadow="false"/>
    <geom name="floor" type="plane" size="6 6 0.1" material="floor" friction="0.8 0.02 0.01"/>
    <geom name="wall_front" type="box" pos="6.05 0 1.25" size="0.05 6.1 1.25" material="wall"/>
    <geom name="wall_back" type="box" pos="-6.05 0 1.25" size="0.05 6.1 1.25" material="wall"/>
    <geom name="wall_left" type="box" pos="0 6.05 1.25" size="6.1 0.05 1.25" material="wall"/>
    <geom name="wall_right" type="box" pos="0 -6.05 1.25" size="6.1 0.05 1.25" material="wall"/>

    <!-- Stool: 0.50 m seat, static furniture. -->
    <body name="stool" pos="1.6 0.3 0">
      <geom name="stool_seat" type="cylinder" pos="0 0 0.485" size="0.17 0.015" material="wood"/>
      <geom type="cylinder" pos="0.11 0.0 0.235" size="0.015 0.235" material="wood"/>
      <geom type="cylinder" pos="-0.055 0.095 0.235" size="0.015 0.235" material="wood"/>
      <geom type="cylinder" pos="-0.055 -0.095 0.235" size="0.015 0.235" material="wood"/>
    </body>

    <!-- A second stool, the same as the first, parked in a corner until a scenario places it. -->
    <body name="stool2" pos="5.0 -5.0 0">
      <geom name="stool2_seat" type="cylinder" pos="0 0 0.485" size="0.17 0.015" material="wood"/>
      <geom type="cylinder" pos="0.11 0.0 0.235" size="0.015 0.235" material="wood"/>
      <geom type="cylinder" pos="-0.055 0.095 0.235" size="0.015 0.235" material="wood"/>
      <geom type="cylinder" pos="-0.055 -0.095 0.235" size="0.015 0.235" material="wood"/>
    </body>

    <!-- The hand that moves the bottle in a scenario (sim/object_mover.h): a mocap body with no geom, only an
         invisible site (alpha 0, group 5), parked out of the way. It acts on the bottle only through the weld
         below, which is off unless a move is under way. -->
    <body name="carrier" mocap="true" pos="5.5 5.5 0.05">
      <site name="carrier" type="sphere" size="0.005" rgba="0 0 0 0" group="5"/>
    </body>

    <!-- 0.5 l PET bottle: 66 mm diameter, 0.20 m tall, 0.40 kg with water. -->
    <body name="bottle" pos="1.6 0.3 0.60">
      <freejoint name="bottle"/>
      <inertial pos="0 0 0" mass="0.40" diaginertia="0.00146 0.00146 0.000218"/>
      <geom name="bottle_body" type="cylinder" size="0.033 0.10" material="bottle_blue"
            friction="0.8 0.01 0.0001" contype="1" conaffinity="1"/>
      <geom name="bottle_cap" type="cylinder" pos="0 0 0.108" size="0.014 0.008" rgba="0.95 0.95 0.95 1"
            contype="0" conaffinity="0" mass="0"/>
    </body>
  </worldbody>

  <equality>
    <!-- The carrier's grip on the bottle. Off by default; ObjectMover switches it on with the relative pose of
         the moment (eq_data), so the bottle does not jump. Stiff and critically damped (time constant 5 ms,
         5 timesteps): the 0.4 kg bottle sags < 0.1 mm under gravity. -->
    <weld name="carry_bottle" body1="carrier" body2="bottle" active="false"
          solref="0.005 1" solimp="0.95 0.99 0.001"/>
  </equality>
</mujoco>
