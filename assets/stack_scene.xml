<!-- lcagent stacking scene: a basket with a red, a green and a blue 5 cm cube, a mocap-driven
     suction tool, and two 128x128 cameras (30 deg field of view) on the basket's front corners.
     Loads in stock MuJoCo 2.2.2 (mujoco-compile, mujoco-simulate) as well as in lcagent.
     Names are part of lcagent's contract with this file: bodies red/green/blue, geoms
     red_geom/green_geom/blue_geom, body tool with geom suction, basket geoms basket_*,
     weld equalities grasp_red/grasp_green/grasp_blue, cameras front_left/front_right, and the
     hidden holder geoms holder_0 ... holder_11 on the tool (drawn only by the VLM data's variety). -->
<mujoco model="lcagent_stack">
  <compiler angle="degree" autolimits="true"/>
  <option timestep="0.002" gravity="0 0 -9.81" cone="elliptic" impratio="2"/>
  <size njmax="400" nconmax="100"/>

  <visual>
    <global offwidth="256" offheight="256"/>
    <quality shadowsize="1024" offsamples="0"/>
    <headlight ambient="0.35 0.35 0.35" diffuse="0.5 0.5 0.5" specular="0.1 0.1 0.1"/>
  </visual>

  <default>
    <geom friction="0.9 0.005 0.0001" solref="0.005 1" solimp="0.95 0.99 0.001"/>
    <default class="cube">
      <geom type="box" size="0.025 0.025 0.025" mass="0.1" condim="4"/>
    </default>
    <default class="wall">
      <geom type="box" rgba="0.55 0.45 0.35 1" condim="3"/>
    </default>
    <default class="holder">
      <geom type="box" size="0.01 0.01 0.01" group="5" contype="0" conaffinity="0" mass="0.001" rgba="0.5 0.5 0.5 1"/>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.6 0.7 0.8" rgb2="0.2 0.2 0.25" width="64" height="64"/>
    <texture name="ground_tex" type="2d" builtin="checker" rgb1="0.3 0.3 0.3" rgb2="0.35 0.35 0.35" width="64" height="64"/>
    <material name="ground" texture="ground_tex" texrepeat="8 8" reflectance="0.2"/>
    <material name="basket_floor" rgba="0.75 0.72 0.65 1" reflectance="0.1"/>
  </asset>

  <worldbody>
    <light name="key" pos="0.3 -0.4 1.2" dir="-0.25 0.35 -1" directional="false" diffuse="0.6 0.6 0.6" castshadow="true"/>
    <geom name="ground" type="plane" pos="0 0 -0.02" size="1 1 0.25" material="ground" contype="0" conaffinity="0"/>

    <!-- Basket: inner floor 0.40 m x 0.40 m at z = 0 (a plane: box-box floor contacts misbehave for some yaws), walls 0.08 m high. -->
    <geom name="basket_floor" type="plane" pos="0 0 0" size="0.21 0.21 0.105" material="basket_floor"/>
    <geom name="basket_wall_front" class="wall" pos="0 -0.205 0.04" size="0.215 0.005 0.04"/>
    <geom name="basket_wall_back" class="wall" pos="0 0.205 0.04" size="0.215 0.005 0.04"/>
    <geom name="basket_wall_left" class="wall" pos="-0.205 0 0.04" size="0.005 0.2 0.04"/>
    <geom name="basket_wall_right" class="wall" pos="0.205 0 0.04" size="0.005 0.2 0.04"/>

    <body name="view_target" pos="0 0.02 0.03"/>
    <camera name="front_left" mode="targetbody" target="view_target" pos="-0.36 -0.56 0.42" fovy="30"/>
    <camera name="front_right" mode="targetbody" target="view_target" pos="0.36 -0.56 0.42" fovy="30"/>

    <!-- Suction tool: a mocap body, so lcagent moves it kinematically; it still pushes objects. -->
    <body name="tool" mocap="true" pos="0 0 0.3">
      <geom name="suction" type="cylinder" size="0.01 0.006" pos="0 0 0.006" rgba="0.15 0.15 0.15 1" mass="0.01"/>
      <geom name="tool_rod" type="cylinder" size="0.006 0.15" pos="0 0 0.162" rgba="0.6 0.6 0.62 1" contype="0" conaffinity="0"/>
      <!-- Holder geoms for the VLM's training-time variety (env/appearance_variety.h, vlm-data
           --holders): procedural palms, fingers and arms drawn in place of the tool. Never drawn
           in the plain scene (group 5, which cameras skip), no contact; the tool is a mocap body,
           so their mass changes nothing. -->
      <geom name="holder_0" class="holder"/>
      <geom name="holder_1" class="holder"/>
      <geom name="holder_2" class="holder"/>
      <geom name="holder_3" class="holder"/>
      <geom name="holder_4" class="holder"/>
      <geom name="holder_5" class="holder"/>
      <geom name="holder_6" class="holder"/>
      <geom name="holder_7" class="holder"/>
      <geom name="holder_8" class="holder"/>
      <geom name="holder_9" class="holder"/>
      <geom name="holder_10" class="holder"/>
      <geom name="holder_11" class="holder"/>
    </body>

    <body name="red" pos="-0.08 0 0.025">
      <freejoint name="red_joint"/>
      <geom name="red_geom" class="cube" rgba="0.85 0.1 0.1 1"/>
    </body>
    <body name="green" pos="0 0 0.025">
      <freejoint name="green_joint"/>
      <geom name="green_geom" class="cube" rgba="0.1 0.7 0.15 1"/>
    </body>
    <body name="blue" pos="0.08 0 0.025">
      <freejoint name="blue_joint"/>
      <geom name="blue_geom" class="cube" rgba="0.1 0.2 0.85 1"/>
    </body>
  </worldbody>

  <!-- Suction grasp: lcagent writes the tool-to-object relative pose into eq_data and switches
       one of these on at grasp, off at release. -->
  <equality>
    <weld name="grasp_red" body1="tool" body2="red" active="false" solref="0.01 1"/>
    <weld name="grasp_green" body1="tool" body2="green" active="false" solref="0.01 1"/>
    <weld name="grasp_blue" body1="tool" body2="blue" active="false" solref="0.01 1"/>
  </equality>
</mujoco>
