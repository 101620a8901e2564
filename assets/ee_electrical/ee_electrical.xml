<!-- Electrical leaf-cutting end-effector (dissertation Section 3.4.1.1, Fig. 3.10): a chamber whose
     opening is closed by two sliding gates, one carrying a razor blade, driven by one servo through
     two gear-synchronised four-bar (slider-crank) linkages. Dimensions are reconstructed; see README.
     Frame of ee_base: origin on the arm's tool flange, +z out along the tool axis, +y toward the
     camera side (world up at the arm's home pose), +x along the opening's long side. -->
<mujoco model="ee_electrical">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <option integrator="implicitfast" timestep="0.002"/>

  <custom>
    <!-- FEETECH FT5335M at 7.4 V: stall torque 35 kg*cm [N*m], no-load speed 0.16 s/60 deg [rad/s]. -->
    <numeric name="servo_stall_torque" data="3.43"/>
    <numeric name="servo_no_load_speed" data="6.545"/>
    <!-- Servo commands [rad] for gates open and closed, and the gate travel [m] between them. -->
    <numeric name="servo_open" data="0"/>
    <numeric name="servo_closed" data="1.4756"/>
    <numeric name="gate_travel" data="0.011"/>
    <!-- Opening [m]: long side (x) and short side (y); chamber inner depth. -->
    <numeric name="opening_size" data="0.060 0.020"/>
    <numeric name="chamber_depth" data="0.154"/>
  </custom>

  <default>
    <default class="ee_electrical">
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" material="chamber"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" contype="1" conaffinity="15" rgba="0.5 0.5 0.5 0.3"/>
      </default>
      <!-- Linkage pins: small viscous loss, no stiffness. -->
      <joint damping="0.0005" armature="0.00001"/>
      <default class="gate">
        <joint type="slide" damping="0.5" frictionloss="0.05" range="-0.001 0.0118"/>
      </default>
      <!-- FT5335M: back-EMF damping = stall torque / no-load speed, reflected rotor inertia assumed;
           kp saturates the stall torque at about 5 deg of error, like a hobby servo's controller. -->
      <default class="servo">
        <joint axis="-1 0 0" damping="0.524" armature="0.005" frictionloss="0.02" range="-0.035 1.52"/>
        <position kp="40" forcerange="-3.43 3.43" ctrlrange="0 1.4756"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="adaptor" rgba="0.20 0.62 0.25 1" specular="0.3"/>
    <material name="chamber" rgba="0.28 0.29 0.31 1" specular="0.2"/>
    <material name="gate" rgba="0.15 0.35 0.80 1" specular="0.3"/>
    <material name="linkage" rgba="0.95 0.80 0.10 1" specular="0.4"/>
    <material name="servo" rgba="0.80 0.12 0.10 1" specular="0.3"/>
    <material name="steel" rgba="0.78 0.80 0.83 1" specular="0.9" shininess="0.9"/>
  </asset>

  <worldbody>
    <!-- gravcomp: the arm's actuatorgravcomp then carries the tool as a known payload, as the Kinova
         controller does with its payload setting. -->
    <body name="ee_base" childclass="ee_electrical" gravcomp="1">
      <!-- Adaptor plate on the Kinova flange (green in Fig. 3.10), aluminium, with its fasteners. -->
      <geom name="adaptor_plate_collision" class="collision" size="0.040 0.040 0.003" pos="0 0 0.003"
            mass="0.13"/>
      <geom name="adaptor_plate_visual" class="visual" size="0.040 0.040 0.003" pos="0 0 0.003"
            material="adaptor"/>

      <!-- Chamber: 3 mm walls around a 70 x 40 x 154 mm space that holds a leaf up to 150 mm long. -->
      <geom name="wall_left_collision" class="collision" size="0.0015 0.0215 0.077" pos="-0.0365 0 0.083"
            mass="0.035"/>
      <geom name="wall_right_collision" class="collision" size="0.0015 0.0215 0.077" pos="0.0365 0 0.083"
            mass="0.035"/>
      <geom name="wall_top_collision" class="collision" size="0.038 0.0015 0.077" pos="0 0.0215 0.083"
            mass="0.06"/>
      <geom name="wall_bottom_collision" class="collision" size="0.038 0.0015 0.077" pos="0 -0.0215 0.083"
            mass="0.06"/>
      <geom name="wall_left_visual" class="visual" size="0.0015 0.0215 0.077" pos="-0.0365 0 0.083"/>
      <geom name="wall_right_visual" class="visual" size="0.0015 0.0215 0.077" pos="0.0365 0 0.083"/>
      <geom name="wall_top_visual" class="visual" size="0.038 0.0015 0.077" pos="0 0.0215 0.083"/>
      <geom name="wall_bottom_visual" class="visual" size="0.038 0.0015 0.077" pos="0 -0.0215 0.083"/>

      <!-- Face plate (z 0.160-0.164) around the 60 x 20 mm opening. -->
      <geom name="face_top_collision" class="collision" size="0.038 0.0065 0.002" pos="0 0.0165 0.162"
            mass="0.006"/>
      <geom name="face_bottom_collision" class="collision" size="0.038 0.0065 0.002" pos="0 -0.0165 0.162"
            mass="0.006"/>
      <geom name="face_left_collision" class="collision" size="0.004 0.010 0.002" pos="-0.034 0 0.162"
            mass="0.002"/>
      <geom name="face_right_collision" class="collision" size="0.004 0.010 0.002" pos="0.034 0 0.162"
            mass="0.002"/>
      <geom name="face_top_visual" class="visual" size="0.038 0.0065 0.002" pos="0 0.0165 0.162"/>
      <geom name="face_bottom_visual" class="visual" size="0.038 0.0065 0.002" pos="0 -0.0165 0.162"/>
      <geom name="face_left_visual" class="visual" size="0.004 0.010 0.002" pos="-0.034 0 0.162"/>
      <geom name="face_right_visual" class="visual" size="0.004 0.010 0.002" pos="0.034 0 0.162"/>
      <geom name="gate_rail_visual" class="visual" type="cylinder" size="0.0015 0.032"
            pos="-0.0365 0 0.1655" quat="0.7071068 0.7071068 0 0" material="steel"/>

      <!-- FT5335M servo (40.5 x 20.2 x 38 mm) on the +x wall, output shaft along +x; with bracket. -->
      <geom name="servo_collision" class="collision" size="0.019 0.0101 0.02025" pos="0.058 0.030593 0.13975"
            mass="0.09"/>
      <geom name="servo_visual" class="visual" size="0.019 0.0101 0.02025" pos="0.058 0.030593 0.13975"
            material="servo"/>
      <geom name="idler_bracket_visual" class="visual" size="0.0015 0.006 0.006" pos="0.0785 -0.030593 0.150"
            mass="0.005"/>
      <geom name="idler_post_visual" class="visual" size="0.019 0.003 0.003" pos="0.058 -0.030593 0.150"
            mass="0.003"/>
      <!-- Gear train: crank gear - two idlers - crank gear, 10.2 mm pitch radius each, so the two
           cranks turn in opposite senses. -->
      <geom name="idler_top_visual" class="visual" type="cylinder" size="0.0102 0.001" pos="0.078 0.0102 0.150"
            quat="0.7071068 0 0.7071068 0" material="linkage" mass="0.003"/>
      <geom name="idler_bottom_visual" class="visual" type="cylinder" size="0.0102 0.001"
            pos="0.078 -0.0102 0.150" quat="0.7071068 0 0.7071068 0" material="linkage" mass="0.003"/>

      <!-- Camera bracket on top of the chamber, carrying the D435i at 45 deg. -->
      <geom name="camera_bracket_visual" class="visual" size="0.040 0.0035 0.0065" pos="-0.0075 0.0265 0.1415"
            mass="0.015"/>
      <geom name="camera_plate_visual" class="visual" size="0.045 0.0015 0.0104" pos="-0.0075 0.03645 0.14275"
            quat="0 0 -0.3826834 0.9238795" mass="0.01"/>

      <!-- Camera mount = D435i depth optical frame: z viewing direction = opening axis pitched 45 deg
           toward -y (down at home), x image right = -x of ee_base, y image down. -->
      <site name="camera_mount" pos="0.010 0.039 0.160" quat="0 0 -0.3826834 0.9238795" size="0.004"
            group="4"/>
      <!-- Centre of the opening at the front of the gate plane: z out along the approach, x along the
           60 mm side. -->
      <site name="opening" pos="0 0 0.167" size="0.004" group="4"/>
      <!-- Cutting plane: mid-plane of the gates, where the blade edge meets the other gate at y = 0. -->
      <site name="cutter" pos="0 0 0.1655" size="0.004" group="4"/>

      <!-- Top gate (carries the razor). Slides along -y to close; the pin at the end of its arm is
           driven by the servo crank through a coupler. -->
      <body name="gate_top" pos="0 0.018 0.1655">
        <joint name="gate_top_joint" class="gate" axis="0 -1 0"/>
        <geom name="gate_top_collision" class="collision" size="0.034 0.007 0.0015" mass="0.008"/>
        <geom name="gate_top_visual" class="visual" size="0.034 0.007 0.0015" material="gate"/>
        <geom name="gate_top_arm_visual" class="visual" size="0.0245 0.002 0.0015" pos="0.0585 0 0"
              material="gate" mass="0.002"/>
        <geom name="gate_top_post_visual" class="visual" size="0.0015 0.002 0.0085" pos="0.0815 0 -0.007"
              material="gate" mass="0.001"/>
        <!-- Razor blade along the lower edge, protruding 1.5 mm past it. -->
        <geom name="blade" class="collision" size="0.030 0.00125 0.0002" pos="0 -0.00725 0" mass="0.002"/>
        <geom name="blade_visual" class="visual" size="0.030 0.00125 0.0002" pos="0 -0.00725 0"
              material="steel"/>
      </body>
      <!-- Bottom gate, mirror image; its edge has a slot that takes the blade. -->
      <body name="gate_bottom" pos="0 -0.018 0.1655">
        <joint name="gate_bottom_joint" class="gate" axis="0 1 0"/>
        <geom name="gate_bottom_collision" class="collision" size="0.034 0.007 0.0015" mass="0.008"/>
        <geom name="gate_bottom_visual" class="visual" size="0.034 0.007 0.0015" material="gate"/>
        <geom name="gate_bottom_arm_visual" class="visual" size="0.0245 0.002 0.0015" pos="0.0585 0 0"
              material="gate" mass="0.002"/>
        <geom name="gate_bottom_post_visual" class="visual" size="0.0015 0.002 0.0085" pos="0.0815 0 -0.007"
              material="gate" mass="0.001"/>
        <geom name="blade_slot_visual" class="visual" size="0.031 0.0005 0.0016" pos="0 0.0068 0"
              material="chamber"/>
      </body>

      <!-- Top four-bar: servo horn (crank, 8 mm) - coupler (16 mm) - gate pin - slide. -->
      <body name="crank_top" pos="0.080 0.030593 0.150">
        <joint name="servo_joint" class="servo"/>
        <geom name="crank_top_visual" class="visual" type="capsule" fromto="0 0 0 0 0.001327 -0.007889"
              size="0.002" material="linkage" mass="0.003"/>
        <geom name="gear_top_visual" class="visual" type="cylinder" size="0.0102 0.001" pos="-0.002 0 0"
              quat="0.7071068 0 0.7071068 0" material="linkage" mass="0.003"/>
        <body name="coupler_top" pos="0 0.001327 -0.007889">
          <joint name="coupler_top_joint" axis="1 0 0"/>
          <geom name="coupler_top_visual" class="visual" type="capsule" fromto="0.001 0 0 0.001 -0.013920 0.007889"
                size="0.0015" material="linkage" mass="0.002"/>
        </body>
      </body>
      <!-- Bottom four-bar, mirror image; its crank is geared 1:1 to the servo horn. -->
      <body name="crank_bottom" pos="0.080 -0.030593 0.150">
        <joint name="crank_bottom_joint" axis="1 0 0"/>
        <geom name="crank_bottom_visual" class="visual" type="capsule" fromto="0 0 0 0 -0.001327 -0.007889"
              size="0.002" material="linkage" mass="0.003"/>
        <geom name="gear_bottom_visual" class="visual" type="cylinder" size="0.0102 0.001" pos="-0.002 0 0"
              quat="0.7071068 0 0.7071068 0" material="linkage" mass="0.003"/>
        <body name="coupler_bottom" pos="0 -0.001327 -0.007889">
          <joint name="coupler_bottom_joint" axis="-1 0 0"/>
          <geom name="coupler_bottom_visual" class="visual" type="capsule"
                fromto="0.001 0 0 0.001 0.013920 0.007889" size="0.0015" material="linkage" mass="0.002"/>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- The blade slides into the bottom gate's slot: the gates overlap by design when closed. -->
    <exclude name="gates" body1="gate_top" body2="gate_bottom"/>
  </contact>

  <equality>
    <!-- Gear train (four equal spur gears): the mirrored cranks turn by equal joint angles. -->
    <joint name="gear_train" joint1="crank_bottom_joint" joint2="servo_joint" polycoef="0 1 0 0 0"
           solref="0.005 1" solimp="0.99 0.999 0.001"/>
    <!-- Loop closures of the two four-bars: coupler end pinned to the gate's pin. -->
    <connect name="four_bar_top" body1="coupler_top" body2="gate_top" anchor="0.001 -0.013920 0.007889"
             solref="0.005 1" solimp="0.99 0.999 0.001"/>
    <connect name="four_bar_bottom" body1="coupler_bottom" body2="gate_bottom"
             anchor="0.001 0.013920 0.007889" solref="0.005 1" solimp="0.99 0.999 0.001"/>
  </equality>

  <actuator>
    <!-- Servo angle command [rad]: 0 = gates open, 1.4756 = gates closed. -->
    <position name="servo_joint" joint="servo_joint" class="servo"/>
  </actuator>

  <keyframe>
    <key name="home" qpos="0 0 0 0 0 0" ctrl="0"/>
  </keyframe>
</mujoco>
