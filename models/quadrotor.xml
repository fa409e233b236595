<!--
  BTSMC testbed quadrotor: the vehicle of Zhu, Long & Yuan (2025), Table 1, as a MuJoCo model.

  This file is the single source of truth for the vehicle's parameters; btsmc/vehicle.py reads every
  one of them from here (docs/model.md#the-mjcf-vehicle, docs/architecture.md#the-seams).

  Layout (docs/model.md#rotor-layout: plus configuration, z up, x forward, y left), arm length
  d = 0.225 m:
    rotor 1 right (-y), spins clockwise seen from above      (yaw reaction +C_d w1^2)
    rotor 2 front (+x), spins counter-clockwise               (yaw reaction -C_d w2^2)
    rotor 3 left  (+y), spins clockwise                       (yaw reaction +C_d w3^2)
    rotor 4 rear  (-x), spins counter-clockwise               (yaw reaction -C_d w4^2)

  Actuators rotor1..rotor4: control = rotor speed squared w_i^2 [rad^2/s^2]; gear (0 0 K_P 0 0 +-C_d)
  on a site of the frame at the rotor hub, so the thrust K_P w^2 [N] and the yaw drag torque
  C_d w^2 [N m] of Table 1 live in the model (Eq. 4, 7, 10). ctrlrange [0, omega_max^2].

  The rotors are bodies of spin inertia J_r (thin discs: J_r/2 about the transverse axes) on hinge
  joints spin1..spin4, driven by velocity servos spin1..spin4 (motor time constant J_r/kv = 2.8 ms).
  The gyroscopic coupling (Eq. 9) and the spin-up reaction torque come out of the rigid-body physics.

  Mass and inertia: Table 1 gives the whole vehicle (m = 1.4 kg, J = diag(0.0211, 0.0219, 0.0366)
  kg m^2). The frame body carries Table 1 minus the four rotor discs (4 * J_r/2 about x and y,
  4 * J_r about z), so that the composite vehicle equals Table 1 exactly; the rotors' mass (1e-9 kg
  each) is negligible. tests/unit/test_vehicle.py holds the composite to Table 1.

  Drag (Eq. 5 and 8) is applied by the plant each step from the custom fields K_fd and K_fa.
  omega_max (Table 1 gives none) is our choice: 60 rad/s, a thrust-to-weight ratio of 3.1 with
  Table 1's K_P (hover at 34.0 rad/s, 57 % of omega_max). See docs/model.md#table-1-parameters.
-->
<mujoco model="btsmc_quadrotor">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="1e-4" gravity="0 0 -9.81" integrator="RK4" density="0" viscosity="0">
    <flag contact="disable"/>
  </option>

  <custom>
    <!-- translational drag K_fdx, K_fdy, K_fdz [N s/m] (Table 1, Eq. 5) -->
    <numeric name="K_fd" data="5.3270e-4 5.3270e-4 6.6840e-4"/>
    <!-- rotational friction K_fax, K_fay, K_faz [N m/(rad/s)^2] (Table 1, Eq. 8) -->
    <numeric name="K_fa" data="5.3270e-4 5.3270e-4 6.6840e-4"/>
    <!-- rotor speed limit [rad/s] (our choice, Table 1 gives none) -->
    <numeric name="omega_max" data="60"/>
    <!-- the rotors' first-order time constant tau_m [s] under `rotors` actuation: each w_i^2
         follows its command as d(w^2)/dt = (w_cmd^2 - w^2) / tau_m (our choice; 0: at once) -->
    <numeric name="motor_time_constant_s" data="0.01"/>
  </custom>

  <default>
    <geom contype="0" conaffinity="0" density="0"/>
    <default class="rotor">
      <geom type="cylinder" size="0.1 0.004" rgba="0.2 0.2 0.2 0.6"/>
    </default>
  </default>

  <visual>
    <global offwidth="1280" offheight="720"/>
  </visual>

  <worldbody>
    <light pos="0 0 3" dir="0 0 -1" directional="true"/>
    <body name="base_link" pos="0 0 0">
      <freejoint name="root"/>
      <!-- Table 1 minus the rotor discs: see the header comment -->
      <inertial pos="0 0 0" mass="1.4" diaginertia="0.02104327 0.02184327 0.03648654"/>
      <geom name="hub" type="box" size="0.06 0.06 0.02" rgba="0.8 0.3 0.1 1"/>
      <geom name="arm_x" type="box" size="0.225 0.012 0.008" rgba="0.3 0.3 0.3 1"/>
      <geom name="arm_y" type="box" size="0.012 0.225 0.008" rgba="0.3 0.3 0.3 1"/>
      <geom name="nose" type="sphere" pos="0.225 0 0.02" size="0.015" rgba="0.9 0.1 0.1 1"/>
      <site name="thrust1" pos="0 -0.225 0.02"/>
      <site name="thrust2" pos="0.225 0 0.02"/>
      <site name="thrust3" pos="0 0.225 0.02"/>
      <site name="thrust4" pos="-0.225 0 0.02"/>
      <site name="imu" pos="0 0 0"/>
      <body name="rotor1" pos="0 -0.225 0.02">
        <joint name="spin1" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="1e-9" diaginertia="1.41825e-5 1.41825e-5 2.8365e-5"/>
        <geom class="rotor" rgba="0.1 0.4 0.9 0.6"/>
      </body>
      <body name="rotor2" pos="0.225 0 0.02">
        <joint name="spin2" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="1e-9" diaginertia="1.41825e-5 1.41825e-5 2.8365e-5"/>
        <geom class="rotor" rgba="0.9 0.2 0.2 0.6"/>
      </body>
      <body name="rotor3" pos="0 0.225 0.02">
        <joint name="spin3" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="1e-9" diaginertia="1.41825e-5 1.41825e-5 2.8365e-5"/>
        <geom class="rotor" rgba="0.1 0.4 0.9 0.6"/>
      </body>
      <body name="rotor4" pos="-0.225 0 0.02">
        <joint name="spin4" type="hinge" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="1e-9" diaginertia="1.41825e-5 1.41825e-5 2.8365e-5"/>
        <geom class="rotor" rgba="0.2 0.2 0.2 0.6"/>
      </body>
    </body>
  </worldbody>

  <actuator>
    <!-- control: w_i^2 [rad^2/s^2]; force K_P w^2 along the hub axis, reaction torque +-C_d w^2 -->
    <motor name="rotor1" site="thrust1" gear="0 0 2.9742e-3 0 0 3.4320e-2" ctrlrange="0 3600"/>
    <motor name="rotor2" site="thrust2" gear="0 0 2.9742e-3 0 0 -3.4320e-2" ctrlrange="0 3600"/>
    <motor name="rotor3" site="thrust3" gear="0 0 2.9742e-3 0 0 3.4320e-2" ctrlrange="0 3600"/>
    <motor name="rotor4" site="thrust4" gear="0 0 2.9742e-3 0 0 -3.4320e-2" ctrlrange="0 3600"/>
    <!-- rotor spin servos: control = signed spin rate about +z [rad/s]; 1 and 3 clockwise (negative) -->
    <velocity name="spin1" joint="spin1" kv="0.01"/>
    <velocity name="spin2" joint="spin2" kv="0.01"/>
    <velocity name="spin3" joint="spin3" kv="0.01"/>
    <velocity name="spin4" joint="spin4" kv="0.01"/>
  </actuator>
</mujoco>
