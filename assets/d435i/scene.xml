<mujoco model="d435i scene">
  <include file="d435i.xml"/>

  <!-- The camera sits at the origin looking up (+z); a checker target 0.5 m above it fills the
       depth view. Frame buffer large enough for the 1280 x 720 colour stream. -->
  <statistic center="0 0 0.25" extent="0.6"/>

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <global azimuth="120" elevation="-20" offwidth="1280" offheight="720"/>
  </visual>

  <asset>
    <texture name="groundplane" type="2d" builtin="checker" mark="edge" rgb1="0.2 0.3 0.4"
             rgb2="0.1 0.2 0.3" markrgb="0.8 0.8 0.8" width="300" height="300"/>
    <material name="groundplane" texture="groundplane" texuniform="true" texrepeat="5 5" reflectance="0.2"/>
    <texture name="target" type="2d" builtin="checker" rgb1="0.9 0.9 0.9" rgb2="0.1 0.1 0.1" width="512"
             height="512"/>
    <material name="target" texture="target" texrepeat="8 8"/>
  </asset>

  <worldbody>
    <light name="sun" pos="0 0 2" dir="0 0 -1" directional="true"/>
    <geom name="floor" pos="0 0 -0.1" size="0 0 0.05" type="plane" material="groundplane"/>
    <geom name="target" type="box" pos="0 0 0.5" size="0.6 0.4 0.005" material="target" contype="0"
          conaffinity="0"/>
  </worldbody>
</mujoco>
