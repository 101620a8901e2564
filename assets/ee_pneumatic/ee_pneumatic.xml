<!-- Pneumatic leaf-cutting end-effector (dissertation Section 3.4.1.2, Fig. 3.13): a resin body with
     an internal cavity behind a leaf-sized opening, a razor slider on linear rails pulled across the
     opening by a pneumatic piston through strings and pulleys and returned by springs, and a suction
     port at the back of the cavity. Dimensions are reconstructed; see README.
     Frame of ee_base: origin on the arm's tool flange, +z out along the tool axis, +y toward the
     camera side (world up at the arm's home pose), +x along the opening's long side. -->
<mujoco model="ee_pneumatic">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <option integrator="implicitfast" timestep="0.002"/>

  <custom>
    <!-- Assumed cylinder: 10 mm bore [m], working pressure [Pa] (the tank's switch opens above
         120 psi = 0.83 MPa), full-pressure force [N] = pressure * bore area, stroke [m]. -->
    <numeric name="piston_bore" data="0.010"/>
    <numeric name="supply_pressure" data="700000"/>
    <numeric name="piston_force" data="55"/>
    <numeric name="piston_stroke" data="0.025"/>
    <!-- Valve commands for the piston actuator: 0 = vented (springs return the cutter), 1 = pressurised. -->
    <numeric name="piston_released" data="0"/>
    <numeric name="piston_pressurised" data="1"/>
    <!-- Opening [m]: long side (x) and short side (y); cavity inner depth to the cutting plane. -->
    <numeric name="opening_size" data="0.060 0.020"/>
    <numeric name="cavity_depth" data="0.1035"/>
  </custom>

  <default>
    <default class="ee_pneumatic">
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" material="resin"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" contype="1" conaffinity="15" rgba="0.5 0.5 0.5 0.3"/>
      </default>
      <site size="0.002" group="4" rgba="0.9 0.8 0.1 1"/>
      <!-- Stops and strings act on grams of moving mass against tens of newtons: the stiffest safe
           limit (time constant 2 timesteps, impedance 0.99-0.999) keeps them within 0.1 mm. -->
      <joint solreflimit="0.004 1" solimplimit="0.99 0.999 0.001"/>
      <tendon width="0.0006" rgba="0.95 0.85 0.15 1"/>
      <!-- Strings held at their rest length (the springs keep them taut), equally stiff. -->
      <equality solref="0.004 1" solimp="0.99 0.999 0.001"/>
    </default>
  </default>

  <asset>
    <material name="adaptor" rgba="0.20 0.62 0.25 1" specular="0.3"/>
    <material name="resin" rgba="0.22 0.45 0.85 1" specular="0.4" shininess="0.5"/>
    <material name="cutter" rgba="0.85 0.12 0.10 1" specular="0.3"/>
    <material name="piston" rgba="0.55 0.56 0.58 1" specular="0.6" shininess="0.6"/>
    <material name="pulley" rgba="0.82 0.83 0.85 1" specular="0.5"/>
    <material name="connector" rgba="0.95 0.50 0.08 1" specular="0.3"/>
    <material name="steel" rgba="0.78 0.80 0.83 1" specular="0.9" shininess="0.9"/>
    <material name="duct" rgba="0.05 0.05 0.06 1"/>
  </asset>

  <worldbody>
    <!-- gravcomp: the arm's actuatorgravcomp then carries the tool as a known payload, as the Kinova
         controller does with its payload setting. -->
    <body name="ee_base" childclass="ee_pneumatic" gravcomp="1">
      <!-- Adaptor plate on the Kinova flange (green in Fig. 3.13), aluminium, with its fasteners. -->
      <geom name="adaptor_plate_collision" class="collision" size="0.035 0.035 0.003" pos="0 0 0.003"
            mass="0.13"/>
      <geom name="adaptor_plate_visual" class="visual" size="0.035 0.035 0.003" pos="0 0 0.003"
            material="adaptor"/>

      <!-- Resin body (SLA, blue). Back block with the suction duct, then the cavity: 4 mm walls round
           a 60 x 20 mm section, 103.5 mm deep to the cutting plane (an average 91 mm blade fits). -->
      <geom name="back_block_collision" class="collision" size="0.034 0.014 0.007" pos="0 0 0.013"
            mass="0.06"/>
      <geom name="back_block_visual" class="visual" size="0.034 0.014 0.007" pos="0 0 0.013"/>
      <geom name="duct_visual" class="visual" type="cylinder" size="0.005 0.0001" pos="0 0 0.02005"
            material="duct"/>
      <geom name="wall_left_collision" class="collision" size="0.002 0.014 0.04925" pos="-0.032 0 0.06925"
            mass="0.02"/>
      <geom name="wall_right_collision" class="collision" size="0.002 0.014 0.04925" pos="0.032 0 0.06925"
            mass="0.02"/>
      <geom name="wall_top_collision" class="collision" size="0.030 0.002 0.04925" pos="0 0.012 0.06925"
            mass="0.04"/>
      <geom name="wall_bottom_collision" class="collision" size="0.030 0.002 0.04925" pos="0 -0.012 0.06925"
            mass="0.04"/>
      <geom name="wall_left_visual" class="visual" size="0.002 0.014 0.04925" pos="-0.032 0 0.06925"/>
      <geom name="wall_right_visual" class="visual" size="0.002 0.014 0.04925" pos="0.032 0 0.06925"/>
      <geom name="wall_top_visual" class="visual" size="0.030 0.002 0.04925" pos="0 0.012 0.06925"/>
      <geom name="wall_bottom_visual" class="visual" size="0.030 0.002 0.04925" pos="0 -0.012 0.06925"/>

      <!-- Cutter housing, z 0.1185-0.132: rear frame and nose frame round the opening, with the
           4 mm slot between them (z 0.1235-0.1275) in which the slider runs. Below the opening the
           slot is the cavity that encloses the blade when the cutter closes. -->
      <geom name="rear_frame_top_collision" class="collision" size="0.040 0.0135 0.0025" pos="0 0.0235 0.121"
            mass="0.01"/>
      <geom name="rear_frame_bottom_collision" class="collision" size="0.040 0.005 0.0025" pos="0 -0.015 0.121"
            mass="0.004"/>
      <geom name="rear_frame_left_collision" class="collision" size="0.005 0.010 0.0025" pos="-0.035 0 0.121"
            mass="0.002"/>
      <geom name="rear_frame_right_collision" class="collision" size="0.005 0.010 0.0025" pos="0.035 0 0.121"
            mass="0.002"/>
      <geom name="nose_top_collision" class="collision" size="0.040 0.0135 0.00225" pos="0 0.0235 0.12975"
            mass="0.009"/>
      <geom name="nose_bottom_collision" class="collision" size="0.040 0.005 0.00225" pos="0 -0.015 0.12975"
            mass="0.004"/>
      <geom name="nose_left_collision" class="collision" size="0.005 0.010 0.00225" pos="-0.035 0 0.12975"
            mass="0.002"/>
      <geom name="nose_right_collision" class="collision" size="0.005 0.010 0.00225" pos="0.035 0 0.12975"
            mass="0.002"/>
      <geom name="slot_side_left_collision" class="collision" size="0.001 0.0285 0.002" pos="-0.039 0.0085 0.1255"
            mass="0.001"/>
      <geom name="slot_side_right_collision" class="collision" size="0.001 0.0285 0.002" pos="0.039 0.0085 0.1255"
            mass="0.001"/>
      <geom name="rear_frame_top_visual" class="visual" size="0.040 0.0135 0.0025" pos="0 0.0235 0.121"/>
      <geom name="rear_frame_bottom_visual" class="visual" size="0.040 0.005 0.0025" pos="0 -0.015 0.121"/>
      <geom name="rear_frame_left_visual" class="visual" size="0.005 0.010 0.0025" pos="-0.035 0 0.121"/>
      <geom name="rear_frame_right_visual" class="visual" size="0.005 0.010 0.0025" pos="0.035 0 0.121"/>
      <geom name="nose_top_visual" class="visual" size="0.040 0.0135 0.00225" pos="0 0.0235 0.12975"/>
      <geom name="nose_bottom_visual" class="visual" size="0.040 0.005 0.00225" pos="0 -0.015 0.12975"/>
      <geom name="nose_left_visual" class="visual" size="0.005 0.010 0.00225" pos="-0.035 0 0.12975"/>
      <geom name="nose_right_visual" class="visual" size="0.005 0.010 0.00225" pos="0.035 0 0.12975"/>
      <geom name="slot_side_left_visual" class="visual" size="0.001 0.0285 0.002" pos="-0.039 0.0085 0.1255"/>
      <geom name="slot_side_right_visual" class="visual" size="0.001 0.0285 0.002" pos="0.039 0.0085 0.1255"/>
      <!-- Linear rails of the cutter slider. -->
      <geom name="rail_left_visual" class="visual" type="cylinder" size="0.0012 0.0265" pos="-0.037 0.0085 0.1255"
            quat="0.7071068 0.7071068 0 0" material="steel" mass="0.003"/>
      <geom name="rail_right_visual" class="visual" type="cylinder" size="0.0012 0.0265" pos="0.037 0.0085 0.1255"
            quat="0.7071068 0.7071068 0 0" material="steel" mass="0.003"/>

      <!-- Pulleys (light grey) at the bottom of the housing turn the strings from the piston (along
           z under the body) up into the slot to the slider. -->
      <geom name="pulley_left_visual" class="visual" type="cylinder" size="0.004 0.0015" pos="-0.0335 -0.020 0.1215"
            quat="0.7071068 0 0.7071068 0" material="pulley" mass="0.002"/>
      <geom name="pulley_right_visual" class="visual" type="cylinder" size="0.004 0.0015" pos="0.0335 -0.020 0.1215"
            quat="0.7071068 0 0.7071068 0" material="pulley" mass="0.002"/>
      <site name="pulley_left_in" pos="-0.0335 -0.024 0.1215"/>
      <site name="pulley_left_out" pos="-0.0335 -0.020 0.1255"/>
      <site name="pulley_right_in" pos="0.0335 -0.024 0.1215"/>
      <site name="pulley_right_out" pos="0.0335 -0.020 0.1255"/>

      <!-- Pneumatic cylinder (grey) under the body, 10 mm bore, rod toward the pulleys. -->
      <geom name="cylinder_collision" class="collision" type="cylinder" size="0.008 0.025" pos="0 -0.024 0.065"
            mass="0.045"/>
      <geom name="cylinder_visual" class="visual" type="cylinder" size="0.008 0.025" pos="0 -0.024 0.065"
            material="piston"/>
      <geom name="cylinder_mount_visual" class="visual" size="0.006 0.002 0.02" pos="0 -0.015 0.065"
            material="piston" mass="0.005"/>

      <!-- Suction tube connector (orange) on the underside of the back block, 12 mm across for a
           3/8" suction hose; the duct (10 mm bore, reconstruction: README, "Suction") opens into the
           back of the cavity. -->
      <geom name="suction_connector_collision" class="collision" type="cylinder" size="0.006 0.008"
            pos="0 -0.022 0.013" quat="0.7071068 0.7071068 0 0" mass="0.008"/>
      <geom name="suction_connector_visual" class="visual" type="cylinder" size="0.006 0.008"
            pos="0 -0.022 0.013" quat="0.7071068 0.7071068 0 0" material="connector"/>
      <!-- Where the duct meets the cavity (its back wall centre); z points into the cavity, toward the
           opening, so the sucked air flows along -z. -->
      <site name="suction_port" pos="0 0 0.020" size="0.003" group="4"/>

      <!-- Camera bracket on top of the body, carrying the D435i at 45 deg above the housing. -->
      <geom name="camera_bracket_visual" class="visual" size="0.020 0.013 0.008" pos="0 0.027 0.108"
            mass="0.015"/>
      <geom name="camera_plate_visual" class="visual" size="0.045 0.0015 0.0104" pos="0 0.04845 0.11075"
            quat="0 0 -0.3826834 0.9238795" mass="0.01"/>

      <!-- Camera mount = D435i depth optical frame: z viewing direction = opening axis pitched 45 deg
           toward -y (down at home), x image right = -x of ee_base, y image down. -->
      <site name="camera_mount" pos="0.0175 0.051 0.128" quat="0 0 -0.3826834 0.9238795" size="0.004"/>
      <!-- Centre of the opening on the nose face: z out along the approach, x along the 60 mm side. -->
      <site name="opening" pos="0 0 0.132" size="0.004"/>
      <!-- Cutting plane: mid-plane of the slot, swept by the blade edge along -y. -->
      <site name="cutter" pos="0 0 0.1255" size="0.004"/>

      <!-- Cutter slider (red) on the rails. Open: the blade edge is 2 mm above the opening; it
           travels 25 mm along -y to 3 mm below it. Springs (joint stiffness, preloaded toward open)
           return it and, through the strings, the piston. -->
      <body name="cutter" pos="0 0.024 0.1255">
        <joint name="cutter_slide" type="slide" axis="0 -1 0" range="0 0.026" stiffness="300" springref="-0.015"
               damping="1" frictionloss="0.2" armature="0.05"/>
        <geom name="cutter_collision" class="collision" size="0.0355 0.0105 0.0015" mass="0.012"/>
        <geom name="cutter_visual" class="visual" size="0.0355 0.0105 0.0015" material="cutter"/>
        <!-- Razor along the lower edge, protruding 1.5 mm past it. -->
        <geom name="blade" class="collision" size="0.031 0.00125 0.0002" pos="0 -0.01075 0" mass="0.002"/>
        <geom name="blade_visual" class="visual" size="0.031 0.00125 0.0002" pos="0 -0.01075 0" material="steel"/>
        <site name="cutter_anchor_left" pos="-0.0335 -0.0105 0"/>
        <site name="cutter_anchor_right" pos="0.0335 -0.0105 0"/>
      </body>

      <!-- Piston rod and yoke. The joint is the retraction: positive pulls the strings. Damping
           stands for the flow-limited speed of the valve and line (about 0.9 m/s at full force). The
           armatures here and on the slider (rod, pulleys, displaced air; assumed) keep the stiff
           strings and stops stable at a 2 ms step; the motion is damping-dominated. -->
      <body name="piston_rod" pos="0 -0.024 0.100">
        <joint name="piston" type="slide" axis="0 0 -1" range="0 0.025" damping="50" frictionloss="1"
               armature="0.1"/>
        <geom name="piston_rod_visual" class="visual" type="cylinder" fromto="0 0 0 0 0 -0.012" size="0.002"
              material="steel" mass="0.005"/>
        <geom name="yoke_visual" class="visual" type="capsule" fromto="-0.0335 0 0 0.0335 0 0" size="0.0015"
              material="piston" mass="0.004"/>
        <site name="rod_anchor_left" pos="-0.0335 0 0"/>
        <site name="rod_anchor_right" pos="0.0335 0 0"/>
      </body>
    </body>
  </worldbody>

  <tendon>
    <!-- Rod -> pulley -> slider, rest length 0.0215 + 0.0057 (pulley) + 0.0335 = 0.0607 m. -->
    <spatial name="string_left" class="ee_pneumatic">
      <site site="rod_anchor_left"/>
      <site site="pulley_left_in"/>
      <site site="pulley_left_out"/>
      <site site="cutter_anchor_left"/>
    </spatial>
    <spatial name="string_right" class="ee_pneumatic">
      <site site="rod_anchor_right"/>
      <site site="pulley_right_in"/>
      <site site="pulley_right_out"/>
      <site site="cutter_anchor_right"/>
    </spatial>
  </tendon>

  <equality>
    <!-- Inextensible strings over the pulleys: rod retraction = slider travel (1:1), held as a joint
         coupling (the two spatial tendons draw the strings). A string could only pull, but the spring
         preload keeps it in tension. A tendon equality would say the same, but MuJoCo cannot put a
         model with tendon equalities to sleep, and the twin's resting leaves sleep. -->
    <joint name="strings_taut" class="ee_pneumatic" joint1="cutter_slide" joint2="piston"
           polycoef="0 1 0 0 0"/>
  </equality>

  <actuator>
    <!-- Solenoid valve command 0..1; the line pressure follows with a 30 ms lag (filter) and pulls the
         rod with up to 55 N. -->
    <general name="piston" joint="piston" ctrlrange="0 1" dyntype="filterexact" dynprm="0.03" gainprm="55"
             forcerange="0 55"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0" ctrl="0" act="0"/>
  </keyframe>
</mujoco>
