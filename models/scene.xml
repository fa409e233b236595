<!-- The quadrotor with a floor and a sky, for looking at: python -m mujoco.viewer --mjcf models/scene.xml
     The floor sits 1 m below the start (the paper's runs start at z = 0); contacts stay disabled. -->
<mujoco model="btsmc_scene">
  <include file="quadrotor.xml"/>
  <asset>
    <texture type="skybox" builtin="gradient" rgb1="0.4 0.6 0.8" rgb2="0 0 0" width="512" height="512"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.15 0.2" width="512" height="512"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.1"/>
  </asset>
  <worldbody>
    <geom name="floor" type="plane" pos="0 0 -1" size="10 10 0.1" material="grid"/>
  </worldbody>
</mujoco>
