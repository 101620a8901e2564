<!-- Kinova Gen-2 JACO 6-DOF, non-spherical wrist (j2n6s300), tool housing instead of the 3-finger hand.
     Kinematics from kinova-ros j2n6s300.xacro joint origins; see README.md for every number's source. -->
<mujoco model="j2n6s300">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <option integrator="implicitfast" timestep="0.002"/>

  <custom>
    <!-- Joint speed limits [rad/s] (36 deg/s joints 1-3, 48 deg/s joints 4-6) and the planner's
         acceleration limits [rad/s^2] (not published: chosen conservatively, see README). -->
    <numeric name="max_joint_velocity" data="0.6283185 0.6283185 0.6283185 0.8377580 0.8377580 0.8377580"/>
    <numeric name="max_joint_acceleration" data="1.0 1.0 1.0 1.5 1.5 1.5"/>
    <!-- The real joint_5 is limited to 65-295 deg (kinova-ros issue 444); scenes may apply it. -->
    <numeric name="joint_5_real_range" data="1.1344640 5.1487213"/>
  </custom>

  <default>
    <default class="j2n6s300">
      <joint axis="0 0 1" damping="0.5" armature="0.2" frictionloss="0.1" actuatorgravcomp="true"/>
      <position ctrllimited="false" kp="600" dampratio="1"/>
      <default class="visual">
        <geom type="capsule" contype="0" conaffinity="0" group="2" density="0" material="carbon"/>
      </default>
      <default class="collision">
        <geom type="capsule" group="3" contype="1" conaffinity="15" rgba="0.5 0.5 0.5 0.3"/>
      </default>
      <default class="large_joint">
        <joint armature="0.2"/>
        <position kp="600" forcerange="-40 40"/>
      </default>
      <default class="small_joint">
        <joint armature="0.08"/>
        <position kp="200" forcerange="-20 20"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="carbon" rgba="0.13 0.13 0.14 1" specular="0.4" shininess="0.5"/>
    <material name="ring" rgba="0.62 0.65 0.70 1" specular="0.6" shininess="0.6"/>
  </asset>

  <worldbody>
    <body name="base_link" childclass="j2n6s300">
      <geom name="base_visual" class="visual" type="cylinder" size="0.044 0.0775" pos="0 0 0.0775"/>
      <geom name="base_ring_visual" class="visual" type="cylinder" size="0.046 0.006" pos="0 0 0.150" material="ring"/>
      <geom name="base_collision" class="collision" type="cylinder" size="0.046 0.0775" pos="0 0 0.0775" mass="0.46784"/>
      <body name="link_1" pos="0 0 0.15675" quat="0 0 1 0" gravcomp="1">
        <joint name="joint_1"/>
        <geom name="link_1_visual" class="visual" fromto="0 0 -0.005 0 0 -0.105" size="0.042"/>
        <geom name="link_1_ring_visual" class="visual" type="cylinder" size="0.044 0.006" pos="0 0.0016 -0.11875" quat="0.7071068 0.7071068 0 0" material="ring"/>
        <geom name="link_1_collision" class="collision" fromto="0 0 -0.01 0 0 -0.10" size="0.044" mass="0.7477"/>
        <body name="link_2" pos="0 0.0016 -0.11875" quat="0 0 -0.7071067812 0.7071067812" gravcomp="1">
          <joint name="joint_2" range="0.8203047 5.4628806"/>
          <geom name="link_2_visual" class="visual" fromto="0 -0.04 0 0 -0.37 0" size="0.038"/>
          <geom name="link_2_ring_visual" class="visual" type="cylinder" size="0.04 0.006" pos="0 -0.41 0" material="ring"/>
          <geom name="link_2_collision" class="collision" fromto="0 -0.04 0 0 -0.37 0" size="0.040" mass="0.99"/>
          <body name="link_3" pos="0 -0.41 0" quat="0 0 1 0" gravcomp="1">
            <joint name="joint_3" range="0.3316126 5.9515727"/>
            <geom name="link_3_visual" class="visual" fromto="0 0.04 -0.0114 0 0.185 -0.0114" size="0.032"/>
            <geom name="link_3_collision" class="collision" fromto="0 0.04 -0.0114 0 0.185 -0.0114" size="0.034" mass="0.6763"/>
            <body name="link_4" pos="0 0.2073 -0.0114" quat="0 0 -0.7071067812 0.7071067812" gravcomp="1">
              <joint name="joint_4" class="small_joint"/>
              <geom name="link_4_visual" class="visual" fromto="0 0 -0.005 0 -0.030 -0.052" size="0.030"/>
              <geom name="link_4_ring_visual" class="visual" type="cylinder" size="0.032 0.005" pos="0 -0.03703 -0.06414" quat="0.8660254 -0.5 0 0" material="ring"/>
              <geom name="link_4_collision" class="collision" fromto="0 0 -0.01 0 -0.026 -0.046" size="0.031" mass="0.426"/>
              <body name="link_5" pos="0 -0.03703 -0.06414" quat="0 0 0.5 0.8660254038" gravcomp="1">
                <joint name="joint_5" class="small_joint"/>
                <geom name="link_5_visual" class="visual" fromto="0 0 -0.005 0 -0.030 -0.052" size="0.030"/>
                <geom name="link_5_collision" class="collision" fromto="0 0 -0.01 0 -0.026 -0.046" size="0.031" mass="0.426"/>
                <body name="link_6" pos="0 -0.03703 -0.06414" quat="0 0 0.5 0.8660254038" gravcomp="1">
                  <joint name="joint_6" class="small_joint"/>
                  <geom name="link_6_visual" class="visual" type="cylinder" fromto="0 0 -0.005 0 0 -0.150" size="0.034"/>
                  <geom name="flange_visual" class="visual" type="cylinder" fromto="0 0 -0.150 0 0 -0.160" size="0.036" material="ring"/>
                  <geom name="link_6_collision" class="collision" type="cylinder" fromto="0 0 -0.015 0 0 -0.160" size="0.036" mass="0.99"/>
                  <site name="attachment_site" pos="0 0 -0.16" quat="0 0.7071067812 0.7071067812 0" size="0.005" group="4"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <contact>
    <!-- Neighbours two links apart touch at the joints by construction, not by motion. -->
    <exclude body1="base_link" body2="link_1"/>
    <exclude body1="base_link" body2="link_2"/>
    <exclude body1="link_3" body2="link_5"/>
    <exclude body1="link_4" body2="link_6"/>
  </contact>

  <actuator>
    <position name="joint_1" joint="joint_1" class="large_joint"/>
    <position name="joint_2" joint="joint_2" class="large_joint" kp="1200" forcerange="-80 80"/>
    <position name="joint_3" joint="joint_3" class="large_joint"/>
    <position name="joint_4" joint="joint_4" class="small_joint"/>
    <position name="joint_5" joint="joint_5" class="small_joint"/>
    <position name="joint_6" joint="joint_6" class="small_joint"/>
  </actuator>

  <!-- The project's named arm poses (Kinova's angle convention); every driver reads them from here.
       home: Kinova's own home position.
       survey: wrist camera level over the Husky's front at canopy height, for indoor captures: found
         by minimising, with both end-effectors, the camera's distance from (0.62, 0, 1.0) m in the
         Husky frame, its view from +x and its image from upright, keeping joints 2-3 at least
         0.35 rad inside their limits and the robot free of self-contact.
       field_right: survey with joint_1 turned a quarter turn (+pi/2) toward the robot's right-hand
         side, the seed's field pose ("the robot arm is initialized turned toward the right-hand side of
         the mobile base", Section 3.4.2): the camera at the survey pose's height and distance from the
         arm base, looking along -y over the Husky's right side. The arm holds the tool as it does at
         the tree indoors, so the leaves the camera sees 0.2-0.5 m away lie in the arm's workspace as
         they do there (an earlier pose reached the camera 0.54 m out to the side, leaving the leaves
         it saw 1.2-1.3 m from the arm base, beyond the workspace for all but a few).
       stow: folded over the base for driving: joints 1 and 6 as at home, the upper arm leaning back,
         the forearm folded onto it (joint_3 0.27 rad off its limit), the wrist tucked in; the lowest
         profile of an 8 000-sample search over joints 2-5 (largest horizontal radius of the robot's
         collision geoms plus half their height) that keeps 12 mm clearance with either end-effector. -->
  <keyframe>
    <key name="home" qpos="4.8046852 2.92482 1.002 4.2031852 1.4458 1.3233"
         ctrl="4.8046852 2.92482 1.002 4.2031852 1.4458 1.3233"/>
    <key name="survey" qpos="4.1406 1.5196 0.6816 4.342 0.6255 0.7864"
         ctrl="4.1406 1.5196 0.6816 4.342 0.6255 0.7864"/>
    <key name="field_right" qpos="5.7114 1.5196 0.6816 4.342 0.6255 0.7864"
         ctrl="5.7114 1.5196 0.6816 4.342 0.6255 0.7864"/>
    <key name="stow" qpos="4.8047 3.3752 0.6061 3.7221 5.6615 1.3233"
         ctrl="4.8047 3.3752 0.6061 3.7221 5.6615 1.3233"/>
  </keyframe>
</mujoco>
