//! One control step of fig. 2 (minus estimation): attitude law (geometric, eq. 27, or the
//! LMI baseline, eq. 42), altitude law (eq. 33), allocation (eqs. 13-17) and power.
//! Allocation-free; this is what the simulator, the FMU and the flight loop call.

use crate::allocation::{inverse, Allocation};
use crate::altitude::altitude;
use crate::attitude::{errors, geometric, AttitudeErrors};
use crate::lmi;
use crate::params::Params;
use crate::power::{rotor_power, RotorPower};
use crate::reference::Desired;
use crate::so3::{Mat3, Vec3};
use core::fmt;

/// Which attitude law.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum AttitudeLaw {
    /// The paper's geometric law, eq. (27).
    #[default]
    Geometric,
    /// The LMI state feedback `tau_ext = K X`, eq. (42).
    Lmi,
}

/// The measured (or estimated) state the controller sees.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Measured {
    /// Attitude `R`.
    pub r: Mat3,
    /// Body angular velocity `Omega` (rad/s).
    pub omega: Vec3,
    /// Altitude `z` (m).
    pub z: f64,
    /// Vertical velocity `v_z` (m/s).
    pub v_z: f64,
}

/// Conditions under which a law is undefined; the step still returns a finite command.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Faults(pub u8);

impl Faults {
    /// `e3^T R e3 <= min_cos_tilt`: eq. (33) undefined; `F_z` is set to 0.
    pub const ALTITUDE_UNDEFINED: u8 = 1;
    /// LMI law at the ZYX singularity (`|theta| = pi/2`); torque set to 0.
    pub const EULER_SINGULAR: u8 = 2;
    /// Not a law's: the estimator is not ready yet (the hosts of the flight core report it
    /// before the first usable estimate; the motors are off).
    pub const ESTIMATOR_NOT_READY: u8 = 4;
    /// Not a law's: the flight core stopped the motors after flying (a failsafe, or
    /// landed). A host reports it while the motors stay off.
    pub const MOTORS_STOPPED: u8 = 8;

    /// No fault.
    pub fn is_none(self) -> bool {
        self.0 == 0
    }
}

/// Everything a control step produces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControlOutput {
    /// Requested torque `tau_ext` (N m).
    pub tau: Vec3,
    /// Requested vertical body force `F_z` (N).
    pub f_z: f64,
    /// Actuator command, achieved wrench and saturation bits.
    pub allocation: Allocation,
    /// `e_R`, `e_Omega`, `Psi` (computed for both laws, for comparison).
    pub errors: AttitudeErrors,
    /// Power of the left rotor at the commanded thrust.
    pub power_l: RotorPower,
    /// Power of the right rotor at the commanded thrust.
    pub power_r: RotorPower,
    /// Undefined-law conditions met in this step.
    pub faults: Faults,
}

/// The measurement or the reference held a NaN or infinity.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NonFiniteInput(pub &'static str);

impl fmt::Display for NonFiniteInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "control input `{}` is not finite", self.0)
    }
}

impl core::error::Error for NonFiniteInput {}

fn finite<'a, I: IntoIterator<Item = &'a f64>>(it: I) -> bool {
    it.into_iter().all(|x| x.is_finite())
}

/// Torque of the chosen attitude law.
pub fn attitude_torque(
    p: &Params,
    law: AttitudeLaw,
    m: &Measured,
    d: &Desired,
) -> (Vec3, AttitudeErrors, Faults) {
    match law {
        AttitudeLaw::Geometric => {
            let c = geometric(p, &m.r, &m.omega, &d.attitude);
            (c.tau, c.errors, Faults::default())
        }
        AttitudeLaw::Lmi => {
            let e = errors(&m.r, &m.omega, &d.attitude);
            let x_d = lmi::Vec6::new(
                d.euler.phi,
                d.euler.theta,
                d.euler.psi,
                d.euler_rate.x,
                d.euler_rate.y,
                d.euler_rate.z,
            );
            match lmi::state(&m.r, &m.omega) {
                Some(x) => (lmi::torque(&lmi::paper_k(), &x, &x_d), e, Faults::default()),
                None => (Vec3::zeros(), e, Faults(Faults::EULER_SINGULAR)),
            }
        }
    }
}

/// One control step: attitude torque, altitude force, allocation, power.
pub fn step(
    p: &Params,
    law: AttitudeLaw,
    m: &Measured,
    d: &Desired,
) -> Result<ControlOutput, NonFiniteInput> {
    if !finite(m.r.iter()) {
        return Err(NonFiniteInput("R"));
    }
    if !finite(m.omega.iter()) {
        return Err(NonFiniteInput("Omega"));
    }
    if !(m.z.is_finite() && m.v_z.is_finite()) {
        return Err(NonFiniteInput("z / v_z"));
    }
    let a = &d.attitude;
    if !(finite(a.r_d.iter()) && finite(a.omega_d.iter()) && finite(a.omega_d_dot.iter())) {
        return Err(NonFiniteInput("R_d / Omega_d / Omega_d_dot"));
    }
    let h = &d.altitude;
    if !(h.z_d.is_finite() && h.v_zd.is_finite() && h.a_zd.is_finite()) {
        return Err(NonFiniteInput("z_d / v_zd / a_zd"));
    }
    let (tau, errors, mut faults) = attitude_torque(p, law, m, d);
    let f_z = match altitude(p, &m.r, m.z, m.v_z, h, tau.y) {
        Ok(f) => f,
        Err(_) => {
            faults.0 |= Faults::ALTITUDE_UNDEFINED;
            0.0
        }
    };
    // Finite inputs give finite tau and F_z unless the numbers overflow.
    allocate(p, tau, f_z, errors, faults).ok_or(NonFiniteInput("tau / F_z (overflow)"))
}

/// The tail of every control step (this one and the position law's): the exact allocation
/// (eqs. 13-17) of `tau` and `F_z`, and the rotors' power. `None` if the numbers overflow.
pub fn allocate(
    p: &Params,
    tau: Vec3,
    f_z: f64,
    errors: AttitudeErrors,
    faults: Faults,
) -> Option<ControlOutput> {
    let allocation = inverse(p, &tau, f_z).ok()?;
    let cmd = allocation.actuators;
    Some(ControlOutput {
        tau,
        f_z,
        allocation,
        errors,
        power_l: rotor_power(cmd.f_l, p.c_t, p.c_d),
        power_r: rotor_power(cmd.f_r, p.c_t, p.c_d),
        faults,
    })
}
