<!--
  Test scene for the renderer (tests/test_renderer.cpp): known geometry seen by two fixed cameras.
  World: x forward, z up. Both cameras sit at (0, 0, 1) m with fovy 43 deg like the eye-in-hand camera.
    "front"   looks along +x: three 5 cm spheres in front of a flat grey wall whose front face is at x = 3.99 m.
    "oblique" is yawed 40 deg to the left (towards +y): it sees only the wall (the balls are > 28 deg off its
              axis, outside the half-width of the view), at a slant.
  Only the headlight lights the scene, so the spheres' shading is symmetric about the line of sight.
-->
<mujoco model="test_projection">
  <!-- Fixed extent so that near/far do not depend on MuJoCo's bounding-box heuristics: near 0.05 m, far 100 m. -->
  <statistic extent="5" center="2 0 1"/>
  <visual>
    <map znear="0.01" zfar="20"/>
    <quality shadowsize="0"/>
    <headlight ambient="0.4 0.4 0.4" diffuse="0.6 0.6 0.6" specular="0 0 0"/>
    <global offwidth="640" offheight="480"/>
  </visual>

  <asset>
    <texture name="sky" type="skybox" builtin="flat" rgb1="0.8 0.8 0.8" rgb2="0.8 0.8 0.8" width="16" height="16"/>
  </asset>

  <worldbody>
    <camera name="front" pos="0 0 1" xyaxes="0 -1 0 0 0 1" fovy="43"/>
    <camera name="oblique" pos="0 0 1" xyaxes="0.6427876 -0.7660444 0 0 0 1" fovy="43"/>

    <geom name="red_ball" type="sphere" size="0.05" pos="2.0 0.0 1.0" rgba="0.9 0.1 0.1 1"/>
    <geom name="green_ball" type="sphere" size="0.05" pos="2.5 0.4 1.3" rgba="0.1 0.8 0.1 1"/>
    <geom name="blue_ball" type="sphere" size="0.05" pos="1.5 -0.3 0.8" rgba="0.1 0.1 0.9 1"/>

    <!-- 24 m x 16 m wall, 2 cm thick, front face at x = 3.99 m. -->
    <geom name="wall" type="box" pos="4.0 0 1" size="0.01 12 8" rgba="0.6 0.6 0.6 1"/>
  </worldbody>
</mujoco>
