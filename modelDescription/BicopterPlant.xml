<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BicopterPlant" guid="{a71bf85e-14f1-5e00-fdd5-15e97bf96cd7}" description="Rigid-body dynamics of a tilt-rotor bicopter on SE(3) (eqs. 6-7), RKMK4 Lie-group integrator, with sensor outputs" generationTool="bicopter fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BicopterPlant" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
  <UnitDefinitions>
    <Unit name="kg">
      <BaseUnit kg="1"/>
    </Unit>
    <Unit name="m">
      <BaseUnit m="1"/>
    </Unit>
    <Unit name="s">
      <BaseUnit s="1"/>
    </Unit>
    <Unit name="rad">
      <BaseUnit rad="1"/>
    </Unit>
    <Unit name="m/s">
      <BaseUnit m="1" s="-1"/>
    </Unit>
    <Unit name="m/s2">
      <BaseUnit m="1" s="-2"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="N">
      <BaseUnit kg="1" m="1" s="-2"/>
    </Unit>
    <Unit name="N.m">
      <BaseUnit kg="1" m="2" s="-2"/>
    </Unit>
    <Unit name="kg.m2">
      <BaseUnit kg="1" m="2"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
  </UnitDefinitions>
  <LogCategories>
    <Category name="logEvents" description="Initialisation, steps, resets, state save and restore"/>
    <Category name="logStatusWarning" description="Warnings"/>
    <Category name="logStatusError" description="Errors (always logged)"/>
    <Category name="logCalls" description="Every FMI call"/>
  </LogCategories>
  <DefaultExperiment startTime="0" stopTime="60.0" stepSize="0.02"/>
  <ModelVariables>
    <ScalarVariable name="m" valueReference="0" description="Mass (paper: 4.7 kg), in (0, 100] kg" causality="parameter" variability="fixed" initial="exact">
      <Real start="4.7" unit="kg" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="g" valueReference="1" description="Gravity (paper: 9.8), in (0, 100] m/s2" causality="parameter" variability="fixed" initial="exact">
      <Real start="9.8" unit="m/s2" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="J[1]" valueReference="2" description="Principal inertia J = diag(J_x, J_y, J_z) (paper: 0.366, 0.171, 0.391), in (0, 100] kg.m2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.366" unit="kg.m2" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="J[2]" valueReference="3" description="Principal inertia J = diag(J_x, J_y, J_z) (paper: 0.366, 0.171, 0.391), in (0, 100] kg.m2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.171" unit="kg.m2" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="J[3]" valueReference="4" description="Principal inertia J = diag(J_x, J_y, J_z) (paper: 0.366, 0.171, 0.391), in (0, 100] kg.m2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.391" unit="kg.m2" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="l_m" valueReference="5" description="Lateral rotor arm: rotors at y = +/- l_m (paper: 0.2539 m), in (0, 2] m" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.2539" unit="m" min="0.0" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="l_p" valueReference="6" description="Vertical rotor arm: rotors l_p above the centre of mass (paper: 0.1483 m), in (0, 2] m" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1483" unit="m" min="0.0" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="xi0[1]" valueReference="7" description="Initial position, NWU, component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi0[2]" valueReference="8" description="Initial position, NWU, component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi0[3]" valueReference="9" description="Initial position, NWU, component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v0[1]" valueReference="10" description="Initial velocity, NWU, component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v0[2]" valueReference="11" description="Initial velocity, NWU, component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v0[3]" valueReference="12" description="Initial velocity, NWU, component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="phi0" valueReference="13" description="Initial roll (ZYX)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta0" valueReference="14" description="Initial pitch (ZYX)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="psi0" valueReference="15" description="Initial yaw (ZYX)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="Omega0[1]" valueReference="16" description="Initial body angular velocity, component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega0[2]" valueReference="17" description="Initial body angular velocity, component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega0[3]" valueReference="18" description="Initial body angular velocity, component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="h_max" valueReference="19" description="Largest internal RKMK4 step" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.001" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="servo_tau" valueReference="20" description="Servo first-order lag (0 = none)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="servo_rate_max" valueReference="21" description="Servo slew-rate limit (0 = none; AX-12A about 6.2)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="motor_tau" valueReference="22" description="Motor thrust first-order lag (0 = none)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="acc_sigma" valueReference="23" description="Accelerometer white noise per sample (0 = ideal)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_sigma" valueReference="24" description="Gyroscope white noise per sample (0 = ideal)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="mag_sigma" valueReference="25" description="Magnetometer white noise per sample, gauss (0 = ideal)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias[1]" valueReference="26" description="Initial gyro bias, component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias[2]" valueReference="27" description="Initial gyro bias, component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias[3]" valueReference="28" description="Initial gyro bias, component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_bias_walk" valueReference="29" description="Gyro bias random walk, rad/s per sqrt(s) (0 = constant)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="field[1]" valueReference="30" description="Local magnetic field, NWU, gauss, component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4"/>
    </ScalarVariable>
    <ScalarVariable name="field[2]" valueReference="31" description="Local magnetic field, NWU, gauss, component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="field[3]" valueReference="32" description="Local magnetic field, NWU, gauss, component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="-0.1"/>
    </ScalarVariable>
    <ScalarVariable name="hard_iron[1]" valueReference="33" description="Magnetometer hard-iron offset, gauss, component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hard_iron[2]" valueReference="34" description="Magnetometer hard-iron offset, gauss, component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="hard_iron[3]" valueReference="35" description="Magnetometer hard-iron offset, gauss, component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="lever_arm[1]" valueReference="36" description="IMU position from the centre of mass, body frame, component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="lever_arm[2]" valueReference="37" description="IMU position from the centre of mass, body frame, component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="lever_arm[3]" valueReference="38" description="IMU position from the centre of mass, body frame, component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="lidar_sigma" valueReference="39" description="Lidar range white noise (0 = ideal)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="seed" valueReference="40" description="Low 32 bits of the 64-bit seed of the sensor noise and the unit: (seed_hi mod 2^32) * 2^32 + (seed mod 2^32)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="1"/>
    </ScalarVariable>
    <ScalarVariable name="ground" valueReference="41" description="Model the ground z = 0: the vehicle rests on it until the thrust lifts it (off: free fall)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="drag[1]" valueReference="42" description="Rotor drag, mass-normalised, body axes: body force -m diag(drag) R^T v (0 = none), component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="drag[2]" valueReference="43" description="Rotor drag, mass-normalised, body axes: body force -m diag(drag) R^T v (0 = none), component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="drag[3]" valueReference="44" description="Rotor drag, mass-normalised, body axes: body force -m diag(drag) R^T v (0 = none), component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="1/s"/>
    </ScalarVariable>
    <ScalarVariable name="imu_latency" valueReference="45" description="IMU latency in [0, 0.1] s: acc, gyro and mag show the newest sample at least this old, on the communication grid (0 = none)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="lidar_latency" valueReference="46" description="Lidar latency in [0, 0.2] s, as imu_latency" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="profile" valueReference="47" description="0: ideal vehicle, with the sensor, actuator and drag parameters as set; 1: the realistic profile (docs/realistic-profile.md): a unit drawn from seed with LSM9DS1 datasheet errors (gyro turn-on bias up to 30 dps), rotor drag, motor lag, AX-12A servo speed, resolution and deadband, and ground contact, overriding those parameters" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="f_l" valueReference="48" description="Left rotor thrust" causality="input" variability="continuous">
      <Real start="0.0" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="f_r" valueReference="49" description="Right rotor thrust" causality="input" variability="continuous">
      <Real start="0.0" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="beta_l" valueReference="50" description="Left rotor tilt about body y" causality="input" variability="continuous">
      <Real start="0.0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="beta_r" valueReference="51" description="Right rotor tilt about body y" causality="input" variability="continuous">
      <Real start="0.0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="xi[1]" valueReference="52" description="Position of the centre of mass, NWU, component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi[2]" valueReference="53" description="Position of the centre of mass, NWU, component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi[3]" valueReference="54" description="Position of the centre of mass, NWU, component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v[1]" valueReference="55" description="Velocity, NWU, component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[2]" valueReference="56" description="Velocity, NWU, component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[3]" valueReference="57" description="Velocity, NWU, component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="58" description="Altitude xi[3]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_z" valueReference="59" description="Vertical velocity v[3]" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="R[1,1]" valueReference="60" description="Attitude R (body to inertial), row 1 column 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[1,2]" valueReference="61" description="Attitude R (body to inertial), row 1 column 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[1,3]" valueReference="62" description="Attitude R (body to inertial), row 1 column 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[2,1]" valueReference="63" description="Attitude R (body to inertial), row 2 column 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[2,2]" valueReference="64" description="Attitude R (body to inertial), row 2 column 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[2,3]" valueReference="65" description="Attitude R (body to inertial), row 2 column 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[3,1]" valueReference="66" description="Attitude R (body to inertial), row 3 column 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[3,2]" valueReference="67" description="Attitude R (body to inertial), row 3 column 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R[3,3]" valueReference="68" description="Attitude R (body to inertial), row 3 column 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="Omega[1]" valueReference="69" description="Body angular velocity, component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega[2]" valueReference="70" description="Body angular velocity, component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega[3]" valueReference="71" description="Body angular velocity, component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="phi" valueReference="72" description="Roll (ZYX)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta" valueReference="73" description="Pitch (ZYX)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="psi" valueReference="74" description="Yaw (ZYX)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="acc[1]" valueReference="75" description="Accelerometer: specific force at the IMU, body axes, component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acc[2]" valueReference="76" description="Accelerometer: specific force at the IMU, body axes, component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acc[3]" valueReference="77" description="Accelerometer: specific force at the IMU, body axes, component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="gyro[1]" valueReference="78" description="Gyroscope: body rate plus bias and noise, component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro[2]" valueReference="79" description="Gyroscope: body rate plus bias and noise, component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro[3]" valueReference="80" description="Gyroscope: body rate plus bias and noise, component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="mag[1]" valueReference="81" description="Magnetometer, body axes, gauss, component 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="mag[2]" valueReference="82" description="Magnetometer, body axes, gauss, component 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="mag[3]" valueReference="83" description="Magnetometer, body axes, gauss, component 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="lidar_h" valueReference="84" description="Lidar range along body -z to the ground z = 0; -1 when invalid" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="flow_rate[1]" valueReference="85" description="Optical flow about body x (FLU), rad/s: Omega_x + v_y / range plus noise, from the module&apos;s counts; 0 when flow_valid is false" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="flow_rate[2]" valueReference="86" description="Optical flow about body y (FLU), rad/s: Omega_y - v_x / range plus noise; 0 when flow_valid is false" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="flow_quality" valueReference="87" description="Flow quality 0..255 of the last flow sample (0: invalid; INAV uses it from 90, 35 %)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="flow_range" valueReference="88" description="Range along the flow module&apos;s axis (body -z) of the last sample; -1 when invalid" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="flow_valid" valueReference="89" description="The last flow sample has a flow (quality &gt; 0) and a valid range" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="flow_time" valueReference="90" description="Time of the last flow sample (100 Hz on the communication grid in profile 1, every communication point in profile 0); a consumer takes a sample once when this advances" causality="output" variability="continuous" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.gyro_turn_on_dps" valueReference="91" description="Profile 1: Gyro zero-rate level at turn-on, per axis uniform in +/- this (LSM9DS1: 30), in [0, 100] deg/s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="30.0" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.gyro_sigma" valueReference="92" description="Profile 1: Gyro white noise per sample, in [0, 1] rad/s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.01" unit="rad/s" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.gyro_bias_walk" valueReference="93" description="Profile 1: Gyro bias random walk, in [0, 0.1] rad/s/sqrt(s) (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0001" min="0.0" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.acc_sigma" valueReference="94" description="Profile 1: Accelerometer white noise per sample, in [0, 5] m/s2 (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.02" unit="m/s2" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.acc_offset_mg" valueReference="95" description="Profile 1: Accelerometer offset after bench calibration, per axis uniform in +/- this, in [0, 200] mg (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0" min="0.0" max="200.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.acc_scale_error" valueReference="96" description="Profile 1: Accelerometer scale error, per axis uniform in +/- this (fraction), in [0, 0.2] (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.01" min="0.0" max="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.mag_sigma" valueReference="97" description="Profile 1: Magnetometer white noise per sample, in [0, 0.5] gauss (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.003" min="0.0" max="0.5"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.imu_latency_s" valueReference="98" description="Profile 1: IMU latency: a sample of the motion at t arrives at t + this, plus the jitter, in [0, 0.1] s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.003" unit="s" min="0.0" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.imu_jitter_s" valueReference="99" description="Profile 1: Extra IMU delivery delay, uniform in [0, this] per sample, in [0, 0.05] s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.001" unit="s" min="0.0" max="0.05"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.lidar_latency_s" valueReference="100" description="Profile 1: Lidar latency, in [0, 0.2] s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.01" unit="s" min="0.0" max="0.2"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.drag[1]" valueReference="101" description="Profile 1: Rotor drag along body x, mass-normalised, in [0, 5] 1/s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="1/s" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.drag[2]" valueReference="102" description="Profile 1: Rotor drag along body y, mass-normalised, in [0, 5] 1/s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="1/s" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.drag[3]" valueReference="103" description="Profile 1: Rotor drag along body z, mass-normalised, in [0, 5] 1/s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="1/s" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.motor_tau" valueReference="104" description="Profile 1: Motor / ESC thrust time constant, in [0, 1] s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05" unit="s" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.servo_tau" valueReference="105" description="Profile 1: Servo first-order time constant, in [0, 1] s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.02" unit="s" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.servo_rate_max" valueReference="106" description="Profile 1: Servo speed limit (AX-12A no-load: 6.18), in [0, 100] rad/s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="6.178465552059927" unit="rad/s" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.servo_deadband_units" valueReference="107" description="Profile 1: Servo deadband, in AX-12A units of 0.29 deg, in [0, 20] (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.0" min="0.0" max="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="realistic.servo_bus_delay_s" valueReference="108" description="Profile 1: Servo bus round trip: a tilt command takes effect this long after it is sent, in [0, 0.1] s (docs/realistic-profile.md)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.002" unit="s" min="0.0" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="seed_hi" valueReference="109" description="High 32 bits of the 64-bit seed of the noise and the unit: (seed_hi mod 2^32) * 2^32 + (seed mod 2^32)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="imu_time" valueReference="110" description="Arrival time of the IMU sample that acc, gyro and mag show (profile 1: after latency and jitter; before the first arrival, the start time - 1 with the readings at the start; profile 0: the sample&apos;s time); a consumer takes a sample once when this advances" causality="output" variability="continuous" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="imu_count" valueReference="111" description="IMU samples that arrived at this communication point (profile 1; the outputs show the newest, an older one arriving with it is overwritten, as the native realistic loop reads them; profile 0: 1)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="lidar_time" valueReference="112" description="Arrival time of the lidar reading lidar_h (profile 1: 100 Hz at a 5 ms step, after its latency; the start time - 1 before the first; profile 0: the sample&apos;s time)" causality="output" variability="continuous" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="f_ext[1]" valueReference="113" description="External force on the centre of mass, inertial NWU, held over the step (wind, a push; the accelerometer senses it), each within +/-100 N, component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="f_ext[2]" valueReference="114" description="External force on the centre of mass, inertial NWU, held over the step (wind, a push; the accelerometer senses it), each within +/-100 N, component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="f_ext[3]" valueReference="115" description="External force on the centre of mass, inertial NWU, held over the step (wind, a push; the accelerometer senses it), each within +/-100 N, component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="tau_ext[1]" valueReference="116" description="External torque, body axes, held over the step, each within +/-10 N m, component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau_ext[2]" valueReference="117" description="External torque, body axes, held over the step, each within +/-10 N m, component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau_ext[3]" valueReference="118" description="External torque, body axes, held over the step, each within +/-10 N m, component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="N.m"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="53" dependencies=""/>
      <Unknown index="54" dependencies=""/>
      <Unknown index="55" dependencies=""/>
      <Unknown index="56" dependencies=""/>
      <Unknown index="57" dependencies=""/>
      <Unknown index="58" dependencies=""/>
      <Unknown index="59" dependencies=""/>
      <Unknown index="60" dependencies=""/>
      <Unknown index="61" dependencies=""/>
      <Unknown index="62" dependencies=""/>
      <Unknown index="63" dependencies=""/>
      <Unknown index="64" dependencies=""/>
      <Unknown index="65" dependencies=""/>
      <Unknown index="66" dependencies=""/>
      <Unknown index="67" dependencies=""/>
      <Unknown index="68" dependencies=""/>
      <Unknown index="69" dependencies=""/>
      <Unknown index="70" dependencies=""/>
      <Unknown index="71" dependencies=""/>
      <Unknown index="72" dependencies=""/>
      <Unknown index="73" dependencies=""/>
      <Unknown index="74" dependencies=""/>
      <Unknown index="75" dependencies=""/>
      <Unknown index="76" dependencies=""/>
      <Unknown index="77" dependencies=""/>
      <Unknown index="78" dependencies=""/>
      <Unknown index="79" dependencies=""/>
      <Unknown index="80" dependencies=""/>
      <Unknown index="81" dependencies=""/>
      <Unknown index="82" dependencies=""/>
      <Unknown index="83" dependencies=""/>
      <Unknown index="84" dependencies=""/>
      <Unknown index="85" dependencies=""/>
      <Unknown index="86" dependencies=""/>
      <Unknown index="87" dependencies=""/>
      <Unknown index="88" dependencies=""/>
      <Unknown index="89" dependencies=""/>
      <Unknown index="90" dependencies=""/>
      <Unknown index="91" dependencies=""/>
      <Unknown index="111" dependencies=""/>
      <Unknown index="112" dependencies=""/>
      <Unknown index="113" dependencies=""/>
    </Outputs>
    <InitialUnknowns>
      <Unknown index="53"/>
      <Unknown index="54"/>
      <Unknown index="55"/>
      <Unknown index="56"/>
      <Unknown index="57"/>
      <Unknown index="58"/>
      <Unknown index="59"/>
      <Unknown index="60"/>
      <Unknown index="61"/>
      <Unknown index="62"/>
      <Unknown index="63"/>
      <Unknown index="64"/>
      <Unknown index="65"/>
      <Unknown index="66"/>
      <Unknown index="67"/>
      <Unknown index="68"/>
      <Unknown index="69"/>
      <Unknown index="70"/>
      <Unknown index="71"/>
      <Unknown index="72"/>
      <Unknown index="73"/>
      <Unknown index="74"/>
      <Unknown index="75"/>
      <Unknown index="76"/>
      <Unknown index="77"/>
      <Unknown index="78"/>
      <Unknown index="79"/>
      <Unknown index="80"/>
      <Unknown index="81"/>
      <Unknown index="82"/>
      <Unknown index="83"/>
      <Unknown index="84"/>
      <Unknown index="85"/>
      <Unknown index="86"/>
      <Unknown index="87"/>
      <Unknown index="88"/>
      <Unknown index="89"/>
      <Unknown index="90"/>
      <Unknown index="91"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
