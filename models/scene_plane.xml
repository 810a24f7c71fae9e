<mujoco model="hopper_scene">
  <compiler angle="radian"/>

  <option timestep="2.7e-05" impratio="10" gravity="0 0 -9.8" integrator="RK4" cone="elliptic">
    <flag constraint="disable" warmstart="disable"/>
  </option>

  <size nkey="1"/>

  <extension>
    <plugin plugin="hopper.suction">
      <instance name="suction"/>
    </plugin>
  </extension>

  <asset>
    <material name="foam" rgba="0.95 0.55 0.65 1"/>
    <material name="metal" specular="0.8" rgba="0.7 0.7 0.72 1"/>
    <material name="brass" rgba="0.8 0.65 0.3 1"/>
    <material name="tape" rgba="0.85 0.85 0.8 1"/>
    <material name="led_glow" emission="1" rgba="0.2 0.4 1 1"/>
    <material name="bed_poppy" rgba="0.12 0.13 0.18 1"/>
  </asset>

  <worldbody>
    <geom name="bed" size="2 2 0.01" type="plane" contype="0" conaffinity="0" friction="0.7 0 0" solref="0.000141842 2.25481" material="bed_poppy"/>
    <light name="sun" pos="0 -0.3 0.5" dir="0 0.447214 -0.894427" type="directional"/>
    <body name="platform" pos="0 0 0.0028">
      <joint name="root" type="free"/>
      <geom name="base" size="0.02 0.02 0.0025" type="box" friction="0.7 0 0" solref="0.000141842 2.25481" mass="0.0001664" material="foam"/>
      <geom name="mount_pos" size="0.004 0.001 0.004" pos="0 0.0025 0.0065" type="box" contype="0" conaffinity="0" mass="0.0002018" material="tape"/>
      <geom name="mount_neg" size="0.004 0.001 0.004" pos="0 -0.0025 0.0065" type="box" contype="0" conaffinity="0" mass="8.18e-05" material="tape"/>
      <geom name="led_lamp" size="0.0015 0.002" pos="0 -0.006 0.004" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" mass="5e-05" material="led_glow"/>
      <site name="led" size="0.0004" pos="0 -0.008 0.004" rgba="0.6 0.8 1 1"/>
      <camera name="side" quat="0.707107 0.707107 0 0" pos="0 -0.15 0" mode="trackcom"/>
      <body name="motor" pos="0 0 0.0075">
        <geom name="motor_case" size="0.005 0.0015" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" mass="0.000732" material="metal"/>
        <body name="rotor">
          <joint name="rotor_hinge" armature="1.239e-05" axis="0 1 0"/>
          <geom name="eccentric" size="0.0015 0.0009" pos="0 0 0.0025" quat="0.707107 0.707107 0 0" type="cylinder" contype="0" conaffinity="0" mass="0.000168" material="brass"/>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general name="rotor_drive" joint="rotor_hinge" actlimited="true" actrange="-1000000000 1000000000" dyntype="integrator" biastype="affine" gainprm="0.0619562" biasprm="0 -0.0619562 -0.00123912"/>
  </actuator>

  <sensor>
    <framepos objtype="xbody" objname="platform" name="platform_pos"/>
    <framequat objtype="xbody" objname="platform" name="platform_quat"/>
    <framelinvel objtype="xbody" objname="platform" name="platform_linvel"/>
    <frameangvel objtype="xbody" objname="platform" name="platform_angvel"/>
    <framepos objtype="site" objname="led" name="led_pos"/>
    <jointpos joint="rotor_hinge" name="rotor_phase"/>
    <jointvel joint="rotor_hinge" name="rotor_rate"/>
    <contact geom1="bed" subtree2="platform" data="found force" reduce="netforce" name="bed_contact"/>
  </sensor>

  <custom>
    <numeric name="hopper_aero" size="342" data="4 1 0 16 0.0014 1790.71 1.76955 0 0.0003 1 0.54541 -1 1 64 12284 18.7013 0.7 10.7808 0.0175 0.0175 -0.0025 -0.0025 -0.015 -0.015 -0.0025 0.0625 -0.015 -0.005 -0.0025 0.0625 -0.015 0.005 -0.0025 0.0625 -0.015 0.015 -0.0025 0.0625 -0.005 -0.015 -0.0025 0.0625 -0.005 -0.005 -0.0025 0.0625 -0.005 0.005 -0.0025 0.0625 -0.005 0.015 -0.0025 0.0625 0.005 -0.015 -0.0025 0.0625 0.005 -0.005 -0.0025 0.0625 0.005 0.005 -0.0025 0.0625 0.005 0.015 -0.0025 0.0625 0.015 -0.015 -0.0025 0.0625 0.015 -0.005 -0.0025 0.0625 0.015 0.005 -0.0025 0.0625 0.015 0.015 -0.0025 0.0625 -0.0175 -0.0175 -0.0025 0.015625 -0.0175 -0.0125 -0.0025 0.015625 -0.0175 -0.0075 -0.0025 0.015625 -0.0175 -0.0025 -0.0025 0.015625 -0.0175 0.0025 -0.0025 0.015625 -0.0175 0.0075 -0.0025 0.015625 -0.0175 0.0125 -0.0025 0.015625 -0.0175 0.0175 -0.0025 0.015625 -0.0125 -0.0175 -0.0025 0.015625 -0.0125 -0.0125 -0.0025 0.015625 -0.0125 -0.0075 -0.0025 0.015625 -0.0125 -0.0025 -0.0025 0.015625 -0.0125 0.0025 -0.0025 0.015625 -0.0125 0.0075 -0.0025 0.015625 -0.0125 0.0125 -0.0025 0.015625 -0.0125 0.0175 -0.0025 0.015625 -0.0075 -0.0175 -0.0025 0.015625 -0.0075 -0.0125 -0.0025 0.015625 -0.0075 -0.0075 -0.0025 0.015625 -0.0075 -0.0025 -0.0025 0.015625 -0.0075 0.0025 -0.0025 0.015625 -0.0075 0.0075 -0.0025 0.015625 -0.0075 0.0125 -0.0025 0.015625 -0.0075 0.0175 -0.0025 0.015625 -0.0025 -0.0175 -0.0025 0.015625 -0.0025 -0.0125 -0.0025 0.015625 -0.0025 -0.0075 -0.0025 0.015625 -0.0025 -0.0025 -0.0025 0.015625 -0.0025 0.0025 -0.0025 0.015625 -0.0025 0.0075 -0.0025 0.015625 -0.0025 0.0125 -0.0025 0.015625 -0.0025 0.0175 -0.0025 0.015625 0.0025 -0.0175 -0.0025 0.015625 0.0025 -0.0125 -0.0025 0.015625 0.0025 -0.0075 -0.0025 0.015625 0.0025 -0.0025 -0.0025 0.015625 0.0025 0.0025 -0.0025 0.015625 0.0025 0.0075 -0.0025 0.015625 0.0025 0.0125 -0.0025 0.015625 0.0025 0.0175 -0.0025 0.015625 0.0075 -0.0175 -0.0025 0.015625 0.0075 -0.0125 -0.0025 0.015625 0.0075 -0.0075 -0.0025 0.015625 0.0075 -0.0025 -0.0025 0.015625 0.0075 0.0025 -0.0025 0.015625 0.0075 0.0075 -0.0025 0.015625 0.0075 0.0125 -0.0025 0.015625 0.0075 0.0175 -0.0025 0.015625 0.0125 -0.0175 -0.0025 0.015625 0.0125 -0.0125 -0.0025 0.015625 0.0125 -0.0075 -0.0025 0.015625 0.0125 -0.0025 -0.0025 0.015625 0.0125 0.0025 -0.0025 0.015625 0.0125 0.0075 -0.0025 0.015625 0.0125 0.0125 -0.0025 0.015625 0.0125 0.0175 -0.0025 0.015625 0.0175 -0.0175 -0.0025 0.015625 0.0175 -0.0125 -0.0025 0.015625 0.0175 -0.0075 -0.0025 0.015625 0.0175 -0.0025 -0.0025 0.015625 0.0175 0.0025 -0.0025 0.015625 0.0175 0.0075 -0.0025 0.015625 0.0175 0.0125 -0.0025 0.015625 0.0175 0.0175 -0.0025 0.015625"/>
  </custom>

  <keyframe>
    <key name="start" qvel="-0.401822 8.57674e-07 0 0.000130326 -20.5729 -0.281116 1790.71" act="35.8142" ctrl="1790.71"/>
  </keyframe>
</mujoco>
