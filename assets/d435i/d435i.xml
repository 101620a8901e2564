<!-- Intel RealSense D435i depth camera. The root body frame is the depth optical frame (OpenCV
     convention: +z viewing direction, +x image right, +y image down) at the depth origin, the
     left-imager optical centre. Numbers from the hardware reference and realsense-ros
     _d435.urdf.xacro; see README.md. -->
<mujoco model="d435i">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>

  <custom>
    <!-- Intrinsics the MuJoCo cameras below are built from [px]: fx fy cx cy width height. -->
    <numeric name="depth_intrinsics" data="423 423 424 240 848 480"/>
    <numeric name="color_intrinsics" data="913 913 640 360 1280 720"/>
    <!-- Stereo baseline [m] and the depth-noise model's subpixel disparity error [px]. -->
    <numeric name="baseline" data="0.050"/>
    <numeric name="subpixel" data="0.08"/>
    <!-- Usable depth range at 848 x 480 [m]: the fx*B/126 minimum and the spec-sheet maximum. -->
    <numeric name="depth_range" data="0.17 3.0"/>
  </custom>

  <default>
    <default class="d435i">
      <default class="visual">
        <geom type="box" contype="0" conaffinity="0" group="2" density="0" material="aluminium"/>
      </default>
      <default class="collision">
        <geom type="box" group="3" contype="1" conaffinity="15" rgba="0.5 0.5 0.5 0.3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="aluminium" rgba="0.62 0.64 0.67 1" specular="0.6" shininess="0.5"/>
    <material name="front_glass" rgba="0.02 0.02 0.03 1" specular="0.9" shininess="0.9"/>
    <material name="lens" rgba="0.05 0.07 0.12 1" specular="1" shininess="1"/>
  </asset>

  <worldbody>
    <!-- gravcomp: when mounted on the arm the camera is part of the tool payload the arm's controller
         compensates (see the end-effector READMEs). -->
    <body name="d435i" childclass="d435i" gravcomp="1">
      <!-- Case 90 x 25 x 25.05 mm. Its centre is 17.5 mm to the image right of the depth origin and
           the front glass is 4.3 mm ahead of the optical centres (d435_zero_depth_to_glass 4.2 mm
           + d435_glass_to_front 0.1 mm). -->
      <geom name="case_collision" class="collision" size="0.045 0.0125 0.012525" pos="0.0175 0 -0.008225"
            mass="0.072"/>
      <!-- The visual case stops 0.3 mm behind the optical centres, so the cameras never render their
           own housing whatever znear a scene uses; the collision box keeps the true front. -->
      <geom name="case_visual" class="visual" size="0.045 0.0125 0.010225" pos="0.0175 0 -0.010525"/>
      <geom name="front_glass_visual" class="visual" size="0.0425 0.0105 0.0001" pos="0.0175 0 -0.0002"
            material="front_glass"/>
      <geom name="left_imager_visual" class="visual" type="cylinder" size="0.004 0.00003"
            pos="0 0 -0.00006" material="lens"/>
      <geom name="right_imager_visual" class="visual" type="cylinder" size="0.004 0.00003"
            pos="0.050 0 -0.00006" material="lens"/>
      <geom name="projector_visual" class="visual" type="cylinder" size="0.0035 0.00003"
            pos="0.029 0 -0.00006" material="lens"/>
      <geom name="color_imager_visual" class="visual" type="cylinder" size="0.0045 0.00003"
            pos="-0.015 0 -0.00006" material="lens"/>

      <!-- MuJoCo cameras look along their -z with +y up: a half turn about x maps that onto the
           optical frame. principalpixel is MuJoCo's offset of the principal point from the image
           centre, cx = width/2 - 0.5 - offset_x and cy = height/2 - 0.5 - offset_y with pixel
           centres at integers (verified by rendering; see README), so -0.5 -0.5 puts the principal
           point at (424, 240) and (640, 360) exactly. sensorsize only sets the units of the focal
           length: effective pixel pitch 4.528 um (depth: 3 um OV2740 pixels, 1280 -> 848) and
           2.1 um (colour: 1.4 um pixels, 1920 -> 1280). -->
      <camera name="depth" pos="0 0 0" quat="0 1 0 0" resolution="848 480" focalpixel="423 423"
              principalpixel="-0.5 -0.5" sensorsize="0.00384 0.0021736"/>
      <!-- Colour imager 15 mm from the depth origin toward the image left (realsense-ros
           d435_cam_depth_to_color_offset, +y of camera_link = -x optical). -->
      <camera name="color" pos="-0.015 0 0" quat="0 1 0 0" resolution="1280 720" focalpixel="913 913"
              principalpixel="-0.5 -0.5" sensorsize="0.002688 0.001512"/>

      <site name="depth_optical_frame" size="0.002" group="4"/>
      <site name="color_optical_frame" pos="-0.015 0 0" size="0.002" group="4"/>
      <!-- BMI055 IMU of the D435i, realsense-ros _d435i_imu_modules (-0.01174, -0.00552, 0.0051) in
           camera_link, here in the optical frame; axes kept parallel to the optical frame. -->
      <site name="imu" pos="0.00552 -0.0051 -0.01174" size="0.002" group="4"/>
    </body>
  </worldbody>

  <sensor>
    <gyro name="imu_gyro" site="imu"/>
    <accelerometer name="imu_accelerometer" site="imu"/>
  </sensor>
</mujoco>
