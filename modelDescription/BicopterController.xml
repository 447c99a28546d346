<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="BicopterController" guid="{38fa8ab3-3944-caf2-9b06-724e11068e2d}" description="Geometric attitude and altitude controller with exact control allocation for a tilt-rotor bicopter (Vundela &amp; Muralidharan 2024)" generationTool="bicopter fmu 0.1.0" variableNamingConvention="structured" numberOfEventIndicators="0">
  <CoSimulation modelIdentifier="BicopterController" needsExecutionTool="false" canHandleVariableCommunicationStepSize="true" canInterpolateInputs="false" maxOutputDerivativeOrder="0" canRunAsynchronuously="false" canBeInstantiatedOnlyOncePerProcess="false" canNotUseMemoryManagementFunctions="true" canGetAndSetFMUstate="true" canSerializeFMUstate="true" providesDirectionalDerivative="false"/>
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
    <Unit name="m/s3">
      <BaseUnit m="1" s="-3"/>
    </Unit>
    <Unit name="m/s4">
      <BaseUnit m="1" s="-4"/>
    </Unit>
    <Unit name="rad/s">
      <BaseUnit s="-1" rad="1"/>
    </Unit>
    <Unit name="rad/s2">
      <BaseUnit s="-2" rad="1"/>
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
    <Unit name="W">
      <BaseUnit kg="1" m="2" s="-3"/>
    </Unit>
    <Unit name="1/s2">
      <BaseUnit s="-2"/>
    </Unit>
    <Unit name="1/s">
      <BaseUnit s="-1"/>
    </Unit>
    <Unit name="1/s3">
      <BaseUnit s="-3"/>
    </Unit>
    <Unit name="m.s">
      <BaseUnit m="1" s="1"/>
    </Unit>
    <Unit name="Hz">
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
    <ScalarVariable name="k_R[1]" valueReference="7" description="Attitude gain k_R, diagonal (paper: 6, 7, 6), in (0, 1000]" causality="parameter" variability="fixed" initial="exact">
      <Real start="6.0" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_R[2]" valueReference="8" description="Attitude gain k_R, diagonal (paper: 6, 7, 6), in (0, 1000]" causality="parameter" variability="fixed" initial="exact">
      <Real start="7.0" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_R[3]" valueReference="9" description="Attitude gain k_R, diagonal (paper: 6, 7, 6), in (0, 1000]" causality="parameter" variability="fixed" initial="exact">
      <Real start="6.0" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_Omega[1]" valueReference="10" description="Angular-rate gain k_Omega, diagonal (paper: 2.5, 2, 2.5), in (0, 1000]" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.5" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_Omega[2]" valueReference="11" description="Angular-rate gain k_Omega, diagonal (paper: 2.5, 2, 2.5), in (0, 1000]" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.0" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_Omega[3]" valueReference="12" description="Angular-rate gain k_Omega, diagonal (paper: 2.5, 2, 2.5), in (0, 1000]" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.5" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_z" valueReference="13" description="Altitude gain of eq. 33 (paper: 2.5), in (0, 1000] 1/s2" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.5" unit="1/s2" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_v" valueReference="14" description="Vertical-velocity gain of eq. 33 (paper: 1.9), in (0, 1000] 1/s" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.9" unit="1/s" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_p" valueReference="15" description="Estimator: Complementary-filter attitude gain of eq. 46 (paper: 1.6 pi), in (0, 1000] rad/s" causality="parameter" variability="fixed" initial="exact">
      <Real start="5.026548245743669" unit="rad/s" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="k_b" valueReference="16" description="Estimator: Complementary-filter bias gain of eq. 46; 0: no bias estimate (paper: 0.05), in [0, 100]" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="f_min" valueReference="17" description="Minimum thrust per rotor; 2 f_min &lt; m g, in [0, 1000] N" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="N" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="f_max" valueReference="18" description="Maximum thrust per rotor, above f_min; 2 f_max &gt; m g (paper: 3.5 kgf = 34.3 N), in (0, 1000] N" causality="parameter" variability="fixed" initial="exact">
      <Real start="34.300000000000004" unit="N" min="0.0" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="beta_max" valueReference="19" description="Tilt limit |beta| &lt;= beta_max (the paper asks |beta| &lt; 90 deg; default 80 deg), in (0, 1.5708) rad" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.3962634015954636" unit="rad" min="0.0" max="1.5707963267948966"/>
    </ScalarVariable>
    <ScalarVariable name="c_t" valueReference="20" description="Propeller thrust coefficient (paper: 1.39e-6), in [1e-9, 0.001] N/rpm^2" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.39e-6" min="1e-9" max="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="c_d" valueReference="21" description="Propeller drag coefficient (paper: 6.567e-8), in [1e-12, 0.001] N.m/rpm^2" causality="parameter" variability="fixed" initial="exact">
      <Real start="6.567e-8" min="1e-12" max="0.001"/>
    </ScalarVariable>
    <ScalarVariable name="control_rate_hz" valueReference="22" description="Control-loop rate (paper: 50), in [1, 10000] Hz" causality="parameter" variability="fixed" initial="exact">
      <Real start="50.0" unit="Hz" min="1.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="min_cos_tilt" valueReference="23" description="Below this e3^T R e3 the altitude law (eq. 33) is undefined and F_z = 0, in (0, 1)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="acc_cutoff_hz" valueReference="24" description="Estimator: Accelerometer low-pass cut-off (absent: none), in (0, 10000] Hz; 0: none" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0" unit="Hz" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="gyro_cutoff_hz" valueReference="25" description="Estimator: Gyroscope low-pass cut-off (absent: none), in (0, 10000] Hz; 0: none" causality="parameter" variability="fixed" initial="exact">
      <Real start="40.0" unit="Hz" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="mag_cutoff_hz" valueReference="26" description="Estimator: Magnetometer low-pass cut-off (absent: none), in (0, 10000] Hz; 0: none" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0" unit="Hz" min="0.0" max="10000.0"/>
    </ScalarVariable>
    <ScalarVariable name="vertical_omega" valueReference="27" description="Estimator: Vertical filter crossover, in (0, 50] rad/s" causality="parameter" variability="fixed" initial="exact">
      <Real start="4.0" unit="rad/s" min="0.0" max="50.0"/>
    </ScalarVariable>
    <ScalarVariable name="calibration.duration_s" valueReference="28" description="Estimator: pre-arm calibration at rest (gyro bias averaged, R_hat by TRIAD; motors off until accepted): Length of the window at rest, in [0.2, 60] s; 0: off (filter from the first TRIAD, zero bias)" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.0" unit="s" min="0.0" max="60.0"/>
    </ScalarVariable>
    <ScalarVariable name="controller" valueReference="29" description="Attitude law: 0 geometric (eq. 27), 1 LMI baseline (eq. 42)" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="reference" valueReference="30" description="Reference: 0 external inputs, 1 paper trajectory (eq. 36) at altitude z_d, 2 hover at z_d, 3 position control on the flat reference x_d, v_d, a_d, jerk_d, snap_d, psi_ref, psi_rate, psi_accel (inputs), 4 position control on the built-in figure-eight about eight_center in eight_period" causality="parameter" variability="fixed" initial="exact">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="use_estimator" valueReference="31" description="Estimate R, Omega, z, v_z from acc, gyro, mag, lidar_h instead of using R, Omega, z, v_z" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="phase_continuous" valueReference="32" description="Reference 1: sin(omega (t - t_segment)) instead of the paper&apos;s absolute-time form" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="R[1,1]" valueReference="33" description="Attitude R (body to inertial), input, row 1 column 1" causality="input" variability="continuous">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[1,2]" valueReference="34" description="Attitude R (body to inertial), input, row 1 column 2" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[1,3]" valueReference="35" description="Attitude R (body to inertial), input, row 1 column 3" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[2,1]" valueReference="36" description="Attitude R (body to inertial), input, row 2 column 1" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[2,2]" valueReference="37" description="Attitude R (body to inertial), input, row 2 column 2" causality="input" variability="continuous">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[2,3]" valueReference="38" description="Attitude R (body to inertial), input, row 2 column 3" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[3,1]" valueReference="39" description="Attitude R (body to inertial), input, row 3 column 1" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[3,2]" valueReference="40" description="Attitude R (body to inertial), input, row 3 column 2" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R[3,3]" valueReference="41" description="Attitude R (body to inertial), input, row 3 column 3" causality="input" variability="continuous">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega[1]" valueReference="42" description="Body angular velocity, component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega[2]" valueReference="43" description="Body angular velocity, component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega[3]" valueReference="44" description="Body angular velocity, component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="z" valueReference="45" description="Altitude (NWU, up)" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_z" valueReference="46" description="Vertical velocity" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[1,1]" valueReference="47" description="Desired attitude R_d (reference 0), row 1 column 1" causality="input" variability="continuous">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[1,2]" valueReference="48" description="Desired attitude R_d (reference 0), row 1 column 2" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[1,3]" valueReference="49" description="Desired attitude R_d (reference 0), row 1 column 3" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[2,1]" valueReference="50" description="Desired attitude R_d (reference 0), row 2 column 1" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[2,2]" valueReference="51" description="Desired attitude R_d (reference 0), row 2 column 2" causality="input" variability="continuous">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[2,3]" valueReference="52" description="Desired attitude R_d (reference 0), row 2 column 3" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[3,1]" valueReference="53" description="Desired attitude R_d (reference 0), row 3 column 1" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[3,2]" valueReference="54" description="Desired attitude R_d (reference 0), row 3 column 2" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="R_d[3,3]" valueReference="55" description="Desired attitude R_d (reference 0), row 3 column 3" causality="input" variability="continuous">
      <Real start="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_d[1]" valueReference="56" description="Desired body angular velocity (reference 0), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_d[2]" valueReference="57" description="Desired body angular velocity (reference 0), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_d[3]" valueReference="58" description="Desired body angular velocity (reference 0), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_d_dot[1]" valueReference="59" description="Desired angular acceleration (reference 0), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_d_dot[2]" valueReference="60" description="Desired angular acceleration (reference 0), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="Omega_d_dot[3]" valueReference="61" description="Desired angular acceleration (reference 0), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="z_d" valueReference="62" description="Desired altitude (references 0, 1, 2)" causality="input" variability="continuous">
      <Real start="0.6" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_zd" valueReference="63" description="Desired vertical velocity (reference 0)" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="a_zd" valueReference="64" description="Desired vertical acceleration (reference 0)" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acc[1]" valueReference="65" description="Accelerometer specific force, body axes (estimator mode), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acc[2]" valueReference="66" description="Accelerometer specific force, body axes (estimator mode), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="acc[3]" valueReference="67" description="Accelerometer specific force, body axes (estimator mode), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="gyro[1]" valueReference="68" description="Gyroscope rate, body axes (estimator mode), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro[2]" valueReference="69" description="Gyroscope rate, body axes (estimator mode), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="gyro[3]" valueReference="70" description="Gyroscope rate, body axes (estimator mode), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="mag[1]" valueReference="71" description="Magnetometer field in gauss, body axes (estimator mode), component 1" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mag[2]" valueReference="72" description="Magnetometer field in gauss, body axes (estimator mode), component 2" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="mag[3]" valueReference="73" description="Magnetometer field in gauss, body axes (estimator mode), component 3" causality="input" variability="continuous">
      <Real start="0.0"/>
    </ScalarVariable>
    <ScalarVariable name="lidar_h" valueReference="74" description="Lidar range along body -z; negative means invalid (estimator mode)" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="f_l" valueReference="75" description="Left rotor thrust command" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="f_r" valueReference="76" description="Right rotor thrust command" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="beta_l" valueReference="77" description="Left tilt command" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="beta_r" valueReference="78" description="Right tilt command" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="tau[1]" valueReference="79" description="Requested torque tau_ext, component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau[2]" valueReference="80" description="Requested torque tau_ext, component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="tau[3]" valueReference="81" description="Requested torque tau_ext, component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="N.m"/>
    </ScalarVariable>
    <ScalarVariable name="F_z" valueReference="82" description="Requested vertical body force F_z (eq. 33)" causality="output" variability="continuous" initial="calculated">
      <Real unit="N"/>
    </ScalarVariable>
    <ScalarVariable name="e_R[1]" valueReference="83" description="Attitude error e_R = (R_e - R_e^T)^vee (eq. 22), component 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="e_R[2]" valueReference="84" description="Attitude error e_R = (R_e - R_e^T)^vee (eq. 22), component 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="e_R[3]" valueReference="85" description="Attitude error e_R = (R_e - R_e^T)^vee (eq. 22), component 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="e_Omega[1]" valueReference="86" description="Angular-velocity error e_Omega (eq. 18), component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="e_Omega[2]" valueReference="87" description="Angular-velocity error e_Omega (eq. 18), component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="e_Omega[3]" valueReference="88" description="Angular-velocity error e_Omega (eq. 18), component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="Psi" valueReference="89" description="Attitude error function Psi = tr(I - R_e) (eq. 21)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="phi_d" valueReference="90" description="Desired roll (ZYX)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="theta_d" valueReference="91" description="Desired pitch (ZYX)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="psi_d" valueReference="92" description="Desired yaw (ZYX)" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="P_l" valueReference="93" description="Left rotor power" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="P_r" valueReference="94" description="Right rotor power" causality="output" variability="continuous" initial="calculated">
      <Real unit="W"/>
    </ScalarVariable>
    <ScalarVariable name="saturated" valueReference="95" description="The allocator hit a thrust or tilt limit" causality="output" variability="discrete" initial="calculated">
      <Boolean/>
    </ScalarVariable>
    <ScalarVariable name="saturation_bits" valueReference="96" description="Which limits: 1 f_l&lt;min, 2 f_l&gt;max, 4 beta_l, 8 f_r&lt;min, 16 f_r&gt;max, 32 beta_r, 64 F_z&lt;=|tau_1|/l_m" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="faults" valueReference="97" description="1: altitude law undefined (body z not up), 2: LMI at the Euler singularity, 4: estimator mode, not flying yet (calibrating, or no lidar altitude: motors off), 8: estimator mode, the flight core stopped the motors after flying (a failsafe, or landed)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[1,1]" valueReference="98" description="Attitude used by the law (estimate in estimator mode), row 1 column 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[1,2]" valueReference="99" description="Attitude used by the law (estimate in estimator mode), row 1 column 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[1,3]" valueReference="100" description="Attitude used by the law (estimate in estimator mode), row 1 column 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[2,1]" valueReference="101" description="Attitude used by the law (estimate in estimator mode), row 2 column 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[2,2]" valueReference="102" description="Attitude used by the law (estimate in estimator mode), row 2 column 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[2,3]" valueReference="103" description="Attitude used by the law (estimate in estimator mode), row 2 column 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[3,1]" valueReference="104" description="Attitude used by the law (estimate in estimator mode), row 3 column 1" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[3,2]" valueReference="105" description="Attitude used by the law (estimate in estimator mode), row 3 column 2" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="R_hat[3,3]" valueReference="106" description="Attitude used by the law (estimate in estimator mode), row 3 column 3" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="b_hat[1]" valueReference="107" description="Gyro-bias estimate (estimator mode), component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="b_hat[2]" valueReference="108" description="Gyro-bias estimate (estimator mode), component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="b_hat[3]" valueReference="109" description="Gyro-bias estimate (estimator mode), component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="z_hat" valueReference="110" description="Altitude used by the law (estimate in estimator mode)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_z_hat" valueReference="111" description="Vertical velocity used by the law (estimate in estimator mode)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="prearm" valueReference="112" description="Estimator mode: 0 calibrated (flying), 1 calibrating, 2 refused: moved, 3 refused: gyro bias out of range, 4 refused: accelerometer norm, 5 refused: magnetic field, 6 degenerate vectors, 7 non-finite sample" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_x[1]" valueReference="113" description="Position gain per world axis (P10), in [0.001, 100] 1/s2 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="4.0" unit="1/s2" min="0.001" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_x[2]" valueReference="114" description="Position gain per world axis (P10), in [0.001, 100] 1/s2 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="4.0" unit="1/s2" min="0.001" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_x[3]" valueReference="115" description="Position gain per world axis (P10), in [0.001, 100] 1/s2 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.5" unit="1/s2" min="0.001" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_v[1]" valueReference="116" description="Velocity gain of the position law per world axis (P10); the altitude law&apos;s is the vehicle&apos;s k_v, in [0.001, 100] 1/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.0" unit="1/s" min="0.001" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_v[2]" valueReference="117" description="Velocity gain of the position law per world axis (P10); the altitude law&apos;s is the vehicle&apos;s k_v, in [0.001, 100] 1/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.0" unit="1/s" min="0.001" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_v[3]" valueReference="118" description="Velocity gain of the position law per world axis (P10); the altitude law&apos;s is the vehicle&apos;s k_v, in [0.001, 100] 1/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.9" unit="1/s" min="0.001" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_i[1]" valueReference="119" description="Position integral gain per world axis, below k_x k_v (P14); 0: no integral, in [0, 100] 1/s3 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4" unit="1/s3" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_i[2]" valueReference="120" description="Position integral gain per world axis, below k_x k_v (P14); 0: no integral, in [0, 100] 1/s3 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4" unit="1/s3" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.k_i[3]" valueReference="121" description="Position integral gain per world axis, below k_x k_v (P14); 0: no integral, in [0, 100] 1/s3 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4" unit="1/s3" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.i_max" valueReference="122" description="Anti-windup clamp |k_i int e_x| &lt;= i_max per axis (P14), in [0, 5] m/s2 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="2.0" unit="m/s2" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.i_zone" valueReference="123" description="The integral grows only on an axis whose velocity error is within this band (P14), in [0, 100] m/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.1" unit="m/s" min="0.0" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.tilt_max" valueReference="124" description="Largest tilt of the desired thrust axis, 1 to 60 deg (P12), in [0.0174533, 1.0472] rad (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.4363323129985824" unit="rad" min="0.017453292519943295" max="1.0471975511965976"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.min_thrust_to_weight" valueReference="125" description="Smallest vertical force / (m g), at least 2 f_min / (m g) (P12), in [0, 0.95] (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3" min="0.0" max="0.95"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.max_thrust_to_weight" valueReference="126" description="Largest total thrust / (m g): at least 1/cos(tilt_max), at most 0.95 * 2 f_max / (m g) (P12), in [1.05, 100] (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.3" min="1.05" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.fx_feedforward" valueReference="127" description="Subtract the reference&apos;s body-x force F_x = tau_2 / l_p (eq. 12) from the desired force (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="eight_center[1]" valueReference="128" description="Centre of the built-in figure-eight, 2 m x 1 m, period eight_period with a speed ramp of one period, heading 0 (reference 4), component 1" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="eight_center[2]" valueReference="129" description="Centre of the built-in figure-eight, 2 m x 1 m, period eight_period with a speed ramp of one period, heading 0 (reference 4), component 2" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="eight_center[3]" valueReference="130" description="Centre of the built-in figure-eight, 2 m x 1 m, period eight_period with a speed ramp of one period, heading 0 (reference 4), component 3" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.6" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi[1]" valueReference="131" description="Position xi (NWU), true state (references 3, 4), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi[2]" valueReference="132" description="Position xi (NWU), true state (references 3, 4), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi[3]" valueReference="133" description="Position xi (NWU), true state (references 3, 4), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v[1]" valueReference="134" description="Velocity (NWU), true state (references 3, 4), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[2]" valueReference="135" description="Velocity (NWU), true state (references 3, 4), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v[3]" valueReference="136" description="Velocity (NWU), true state (references 3, 4), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="x_d[1]" valueReference="137" description="Reference position of the flat output (reference 3); sent at rest (no derivatives), a jump is shaped into a segment smooth to snap (position.shaping), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x_d[2]" valueReference="138" description="Reference position of the flat output (reference 3); sent at rest (no derivatives), a jump is shaped into a segment smooth to snap (position.shaping), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="x_d[3]" valueReference="139" description="Reference position of the flat output (reference 3); sent at rest (no derivatives), a jump is shaped into a segment smooth to snap (position.shaping), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_d[1]" valueReference="140" description="Reference velocity (reference 3), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v_d[2]" valueReference="141" description="Reference velocity (reference 3), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v_d[3]" valueReference="142" description="Reference velocity (reference 3), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="a_d[1]" valueReference="143" description="Reference acceleration (reference 3), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_d[2]" valueReference="144" description="Reference acceleration (reference 3), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="a_d[3]" valueReference="145" description="Reference acceleration (reference 3), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s2"/>
    </ScalarVariable>
    <ScalarVariable name="psi_ref" valueReference="146" description="Reference heading of the flat output (reference 3; its rates are psi_rate and psi_accel). Not psi_d: that is the desired-yaw output" causality="input" variability="continuous">
      <Real start="0.0" unit="rad"/>
    </ScalarVariable>
    <ScalarVariable name="e_x[1]" valueReference="147" description="Position error e_x = xi - x_d (references 3, 4; 0 while the position law does not run: other references, on the ground, in the failsafe&apos;s descent), component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="e_x[2]" valueReference="148" description="Position error e_x = xi - x_d (references 3, 4; 0 while the position law does not run: other references, on the ground, in the failsafe&apos;s descent), component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="e_x[3]" valueReference="149" description="Position error e_x = xi - x_d (references 3, 4; 0 while the position law does not run: other references, on the ground, in the failsafe&apos;s descent), component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="e_v[1]" valueReference="150" description="Velocity error e_v = v - v_d (references 3, 4; 0 while the position law does not run, as e_x), component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="e_v[2]" valueReference="151" description="Velocity error e_v = v - v_d (references 3, 4; 0 while the position law does not run, as e_x), component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="e_v[3]" valueReference="152" description="Velocity error e_v = v - v_d (references 3, 4; 0 while the position law does not run, as e_x), component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="xi_d[1]" valueReference="153" description="Reference position the law used (references 3, 4; 0 while the position law does not run, as e_x), component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi_d[2]" valueReference="154" description="Reference position the law used (references 3, 4; 0 while the position law does not run, as e_x), component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xi_d[3]" valueReference="155" description="Reference position the law used (references 3, 4; 0 while the position law does not run, as e_x), component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="int_e_x[1]" valueReference="156" description="Position-error integral after this tick&apos;s update (references 3, 4), component 1" causality="output" variability="continuous" initial="calculated">
      <Real unit="m.s"/>
    </ScalarVariable>
    <ScalarVariable name="int_e_x[2]" valueReference="157" description="Position-error integral after this tick&apos;s update (references 3, 4), component 2" causality="output" variability="continuous" initial="calculated">
      <Real unit="m.s"/>
    </ScalarVariable>
    <ScalarVariable name="int_e_x[3]" valueReference="158" description="Position-error integral after this tick&apos;s update (references 3, 4), component 3" causality="output" variability="continuous" initial="calculated">
      <Real unit="m.s"/>
    </ScalarVariable>
    <ScalarVariable name="force_limit" valueReference="159" description="Limits that shaped the desired force (references 3, 4): 1 minimum thrust, 2 tilt, 4 maximum thrust" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.drag[1]" valueReference="160" description="Rotor drag D = diag(drag), mass-normalised, body axes, fed forward on the reference velocity (P10b); 0: none, in [0, 5] 1/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="1/s" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.drag[2]" valueReference="161" description="Rotor drag D = diag(drag), mass-normalised, body axes, fed forward on the reference velocity (P10b); 0: none, in [0, 5] 1/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="1/s" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.drag[3]" valueReference="162" description="Rotor drag D = diag(drag), mass-normalised, body axes, fed forward on the reference velocity (P10b); 0: none, in [0, 5] 1/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="1/s" min="0.0" max="5.0"/>
    </ScalarVariable>
    <ScalarVariable name="start_x" valueReference="163" description="Estimator mode, references 3 and 4: x where the vehicle stands when the flight core starts its position filter (on the ground, once the estimate is usable), finite within 1e4 m" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="start_y" valueReference="164" description="As start_x, for y" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="position.failsafe.timeout_s" valueReference="165" description="Estimator mode, references 3 and 4: A position source without an accepted fix for longer than this is lost: the failsafe lands, in [0.02, 10] s" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="s" min="0.02" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.failsafe.descent_rate" valueReference="166" description="Estimator mode, references 3 and 4: Descent rate of the failsafe landing, in [0.05, 2] m/s" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.3" unit="m/s" min="0.05" max="2.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.failsafe.landed_z" valueReference="167" description="Estimator mode, references 3 and 4: Below this altitude estimate the failsafe has landed: motors off (a cut from higher is a drop), in [0, 0.1] m" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.05" unit="m" min="0.0" max="0.1"/>
    </ScalarVariable>
    <ScalarVariable name="flow_rate[1]" valueReference="168" description="Optical flow about body x (FLU), rad/s, not compensated (estimator mode, references 3, 4)" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="flow_rate[2]" valueReference="169" description="Optical flow about body y (FLU), rad/s" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="flow_quality" valueReference="170" description="Flow quality 0..255: the flight core&apos;s gate is INAV&apos;s hysteresis, valid from 35 % (90) and invalid again at 10 % (25)" causality="input" variability="discrete">
      <Integer start="0"/>
    </ScalarVariable>
    <ScalarVariable name="flow_range" valueReference="171" description="Range along the flow module&apos;s axis (m); negative means invalid" causality="input" variability="continuous">
      <Real start="-1.0" unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="flow_valid" valueReference="172" description="The flow sample has a flow and a valid range" causality="input" variability="discrete">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="flow_time" valueReference="173" description="Time of the flow sample: a sample enters the flight core once, when this advances" causality="input" variability="continuous">
      <Real start="-1.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="failsafe" valueReference="174" description="Position failsafe (references 3, 4): 0 tracking (or on the ground), 1 descending (in estimator mode no accepted flow fix for position.failsafe.timeout_s; in either mode a thrust demand beyond position.gains.max_thrust_to_weight for position.failsafe.shortfall_s), 2 landed, motors off" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="xy_hat[1]" valueReference="175" description="Position filter: x estimate (estimator mode, references 3, 4; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="xy_hat[2]" valueReference="176" description="Position filter: y estimate" causality="output" variability="continuous" initial="calculated">
      <Real unit="m"/>
    </ScalarVariable>
    <ScalarVariable name="v_xy_hat[1]" valueReference="177" description="Position filter: x velocity estimate (estimator mode, references 3, 4; 0 otherwise)" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="v_xy_hat[2]" valueReference="178" description="Position filter: y velocity estimate" causality="output" variability="continuous" initial="calculated">
      <Real unit="m/s"/>
    </ScalarVariable>
    <ScalarVariable name="flow_fix_age" valueReference="179" description="Seconds since the last accepted flow fix (estimator mode, references 3, 4); -1 before the filter starts" causality="output" variability="continuous" initial="calculated">
      <Real unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="sensor_times" valueReference="180" description="Estimator mode: take an IMU sample only when imu_time advances and a lidar reading only when lidar_time advances (a time before the start time: none yet), as they arrive from the plant&apos;s profile 1 (connect its outputs of those names); off: every communication point carries an IMU sample, and lidar_h &gt;= 0 a lidar reading" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="false"/>
    </ScalarVariable>
    <ScalarVariable name="imu_time" valueReference="181" description="Arrival time of the IMU sample in acc, gyro, mag (with sensor_times; connect the plant&apos;s output of this name): at most the communication point, before the start time while none has arrived; the first must arrive within 1 s" causality="input" variability="continuous">
      <Real start="-1.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="lidar_time" valueReference="182" description="Arrival time of the lidar reading lidar_h (with sensor_times; connect the plant&apos;s output of this name): at most the communication point, before the start time while none has arrived" causality="input" variability="continuous">
      <Real start="-1.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="flight_mode" valueReference="183" description="Estimator mode: the flight core&apos;s mode, 0 disarmed (calibrating, or not yet armed), 1 armed (flying), 2 failsafe (motors stopped: a sensor stale, tilt beyond 45 deg, a non-finite estimate), 3 landed (motors stopped)" causality="output" variability="discrete" initial="calculated">
      <Integer/>
    </ScalarVariable>
    <ScalarVariable name="flow_rate_hz" valueReference="184" description="Estimator mode, references 3 and 4: The flow module&apos;s output rate: the interval its raw motion is accumulated over, in [1, 400] Hz; flow_rate is turned back into the module&apos;s raw counts over 1/flow_rate_hz, and arming waits until the flow samples arrive at this rate (within 20 %)" causality="parameter" variability="fixed" initial="exact">
      <Real start="100.0" unit="Hz" min="1.0" max="400.0"/>
    </ScalarVariable>
    <ScalarVariable name="flow_counts_per_deg" valueReference="185" description="Estimator mode, references 3 and 4: The flow module&apos;s raw motion counts per degree of flow (INAV&apos;s opflow_scale), in [0.1, 1000]" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.5" min="0.1" max="1000.0"/>
    </ScalarVariable>
    <ScalarVariable name="eight_period" valueReference="186" description="Period of the built-in figure-eight, with a speed ramp of one period (reference 4), finite in [0.5, 1e4] s; its peak acceleration must keep the tilt within position.gains.tilt_max (with the default 25 deg, periods from about 4.9 s)" causality="parameter" variability="fixed" initial="exact">
      <Real start="10.0" unit="s"/>
    </ScalarVariable>
    <ScalarVariable name="jerk_d[1]" valueReference="187" description="Reference jerk (reference 3; 0 unless set, and an input keeps the last value set): with snap_d it gives the commanded attitude&apos;s rate and acceleration, component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s3"/>
    </ScalarVariable>
    <ScalarVariable name="jerk_d[2]" valueReference="188" description="Reference jerk (reference 3; 0 unless set, and an input keeps the last value set): with snap_d it gives the commanded attitude&apos;s rate and acceleration, component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s3"/>
    </ScalarVariable>
    <ScalarVariable name="jerk_d[3]" valueReference="189" description="Reference jerk (reference 3; 0 unless set, and an input keeps the last value set): with snap_d it gives the commanded attitude&apos;s rate and acceleration, component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s3"/>
    </ScalarVariable>
    <ScalarVariable name="snap_d[1]" valueReference="190" description="Reference snap (reference 3; 0 unless set), component 1" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s4"/>
    </ScalarVariable>
    <ScalarVariable name="snap_d[2]" valueReference="191" description="Reference snap (reference 3; 0 unless set), component 2" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s4"/>
    </ScalarVariable>
    <ScalarVariable name="snap_d[3]" valueReference="192" description="Reference snap (reference 3; 0 unless set), component 3" causality="input" variability="continuous">
      <Real start="0.0" unit="m/s4"/>
    </ScalarVariable>
    <ScalarVariable name="psi_rate" valueReference="193" description="Rate of the reference heading psi_ref (reference 3; 0 unless set)" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s"/>
    </ScalarVariable>
    <ScalarVariable name="psi_accel" valueReference="194" description="Acceleration of the reference heading psi_ref (reference 3; 0 unless set)" causality="input" variability="continuous">
      <Real start="0.0" unit="rad/s2"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.hover_estimator" valueReference="195" description="Estimate the hover thrust online from the thrust applied and the vertical acceleration, and scale the desired force by it (references 3, 4); off: the model&apos;s mass m is taken as exact and only the integral trims a mass error" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.hover_noise" valueReference="196" description="Process noise of the hover-thrust ratio: how fast the estimate may follow a mass change (P16), in [1e-5, 1] 1/s0.5 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.005" min="1e-5" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.hover_acc_noise" valueReference="197" description="Noise of the vertical acceleration over one control period, for the hover-thrust estimate (P16), in [0.01, 10] m/s2 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="m/s2" min="0.01" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.failsafe.shortfall_s" valueReference="198" description="A thrust demand beyond the position law&apos;s cap for longer than this is a shortfall: the failsafe&apos;s descent, flown with the estimated hover thrust, in [0.1, 10] s (references 3, 4); motors off below position.failsafe.landed_z" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.5" unit="s" min="0.1" max="10.0"/>
    </ScalarVariable>
    <ScalarVariable name="hover_ratio" valueReference="199" description="The hover thrust as a ratio of the model&apos;s weight m g that the position law used: the online estimate, 1 with position.gains.hover_estimator off, and 1 until the vehicle is 0.15 m up (references 3, 4)" causality="output" variability="continuous" initial="calculated">
      <Real/>
    </ScalarVariable>
    <ScalarVariable name="position.shaping.enabled" valueReference="200" description="Shape position and heading setpoints that jump (a step of x_d or psi_ref sent at rest, the start from where the vehicle is) into segments smooth to snap within the vehicle&apos;s limits (references 3, 4; docs/position-control.md P17); a moving reference (any derivative set) is flown as sent; off: a step is flown as given" causality="parameter" variability="fixed" initial="exact">
      <Boolean start="true"/>
    </ScalarVariable>
    <ScalarVariable name="position.shaping.margin" valueReference="201" description="Share of each limit (tilt, thrust margin, tilt rate, servo speed) a shaped setpoint may use (P17), in (0, 1] (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.6" min="0.0" max="1.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.shaping.tilt_rate_max" valueReference="202" description="Fastest turn of the thrust axis a shaped setpoint asks for: |jerk| &lt;= g tilt_rate_max (P17), in [0.05, 20] rad/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="0.8" unit="rad/s" min="0.05" max="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.shaping.servo_rate_max" valueReference="203" description="Speed of the tilt servos (AX-12A: 6.18 rad/s, 59 rpm); bounds the fifth derivative of a shaped setpoint (P17), in [0.1, 50] rad/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="6.18" unit="rad/s" min="0.1" max="50.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.shaping.psi_rate_max" valueReference="204" description="Fastest heading change of a shaped heading setpoint (P17), in [0.05, 20] rad/s (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.5" unit="rad/s" min="0.05" max="20.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.shaping.psi_accel_max" valueReference="205" description="Largest heading acceleration of a shaped heading setpoint (P17), in [0.05, 100] rad/s2 (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="3.0" unit="rad/s2" min="0.05" max="100.0"/>
    </ScalarVariable>
    <ScalarVariable name="position.gains.xy_error_max" valueReference="206" description="Largest horizontal position error the law acts on: a longer one is scaled down to it, and the vehicle comes back at about k_x xy_error_max / k_v (P10c); at least g tan(tilt_max) / k_x; 0: no limit, in [0, 1000] m (references 3, 4)" causality="parameter" variability="fixed" initial="exact">
      <Real start="1.5" unit="m" min="0.0" max="1000.0"/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="76" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="77" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="78" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="79" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="80" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="81" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="82" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="83" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="84" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="85" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="86" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="87" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="88" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="89" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="90" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="91" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="92" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="93" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="94" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="95" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="96" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="97" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="98" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="99" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="100" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="101" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="102" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="103" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="104" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="105" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="106" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="107" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="108" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="109" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="110" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="111" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="112" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="113" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="148" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="149" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="150" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="151" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="152" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="153" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="154" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="155" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="156" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="157" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="158" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="159" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="160" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="175" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="176" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="177" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="178" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="179" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="180" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="184" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
      <Unknown index="200" dependencies="34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57 58 59 60 61 62 63 64 65 66 67 68 69 70 71 72 73 74 75 132 133 134 135 136 137 138 139 140 141 142 143 144 145 146 147 169 170 171 172 173 174 182 183 188 189 190 191 192 193 194 195" dependenciesKind="dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent dependent"/>
    </Outputs>
    <InitialUnknowns>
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
      <Unknown index="92"/>
      <Unknown index="93"/>
      <Unknown index="94"/>
      <Unknown index="95"/>
      <Unknown index="96"/>
      <Unknown index="97"/>
      <Unknown index="98"/>
      <Unknown index="99"/>
      <Unknown index="100"/>
      <Unknown index="101"/>
      <Unknown index="102"/>
      <Unknown index="103"/>
      <Unknown index="104"/>
      <Unknown index="105"/>
      <Unknown index="106"/>
      <Unknown index="107"/>
      <Unknown index="108"/>
      <Unknown index="109"/>
      <Unknown index="110"/>
      <Unknown index="111"/>
      <Unknown index="112"/>
      <Unknown index="113"/>
      <Unknown index="148"/>
      <Unknown index="149"/>
      <Unknown index="150"/>
      <Unknown index="151"/>
      <Unknown index="152"/>
      <Unknown index="153"/>
      <Unknown index="154"/>
      <Unknown index="155"/>
      <Unknown index="156"/>
      <Unknown index="157"/>
      <Unknown index="158"/>
      <Unknown index="159"/>
      <Unknown index="160"/>
      <Unknown index="175"/>
      <Unknown index="176"/>
      <Unknown index="177"/>
      <Unknown index="178"/>
      <Unknown index="179"/>
      <Unknown index="180"/>
      <Unknown index="184"/>
      <Unknown index="200"/>
    </InitialUnknowns>
  </ModelStructure>
</fmiModelDescription>
