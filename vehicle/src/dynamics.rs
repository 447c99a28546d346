//! Rigid-body dynamics of the bicopter on SE(3), eqs. (4)-(7), and a Lie-group integrator.
//!
//! `xi_dot = v`, `m v_dot = -m g e3 + R F_b` (eqs. 4, 6); `R_dot = R hat(Omega)`,
//! `J Omega_dot = -Omega x J Omega + tau` (eqs. 5, 7), with the wrench of the actuators
//! from [`controller::allocation::forward`] (eqs. 2-3, 11).
//!
//! Integration is RKMK4 (Runge-Kutta-Munthe-Kaas of order 4): `R` is never integrated as
//! nine free numbers but written `R = R0 exp(hat(u))` over a step, with
//! `u_dot = dexp^-1_{-u}(Omega) = Omega + u x Omega / 2 + u x (u x Omega) / 12`;
//! `xi`, `v`, `Omega` and the actuator states are integrated by classical RK4 over the same
//! stages. Optional actuator models (servo rate limit and first-order lag, motor lag) are
//! off by default.

use controller::allocation::{forward, Actuators, Wrench};

use controller::params::Params;
use controller::so3::{exp, exp_apply, project, Mat3, Vec3};

/// The rigid-body state: position, velocity (inertial), attitude, body angular velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RigidBodyState {
    /// Position `xi` of the centre of mass, inertial NWU (m).
    pub xi: Vec3,
    /// Velocity `v`, inertial (m/s).
    pub v: Vec3,
    /// Attitude `R` (body to inertial).
    pub r: Mat3,
    /// Body angular velocity `Omega` (rad/s).
    pub omega: Vec3,
}

impl Default for RigidBodyState {
    fn default() -> Self {
        Self {
            xi: Vec3::zeros(),
            v: Vec3::zeros(),
            r: Mat3::identity(),
            omega: Vec3::zeros(),
        }
    }
}

impl RigidBodyState {
    /// All components finite.
    pub fn is_finite(&self) -> bool {
        self.xi
            .iter()
            .chain(self.v.iter())
            .chain(self.r.iter())
            .chain(self.omega.iter())
            .all(|x| x.is_finite())
    }

    /// Spatial (inertial-frame) angular momentum `R J Omega`, conserved without torque.
    pub fn spatial_angular_momentum(&self, inertia: &[f64; 3]) -> Vec3 {
        self.r * Vec3::from(*inertia).component_mul(&self.omega)
    }

    /// Rotational kinetic energy `Omega . J Omega / 2`.
    pub fn rotational_energy(&self, inertia: &[f64; 3]) -> f64 {
        0.5 * self
            .omega
            .dot(&Vec3::from(*inertia).component_mul(&self.omega))
    }
}

/// Optional actuator dynamics. All off (zero) by default: the command acts instantly.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default)
)]
pub struct ActuatorModel {
    /// Servo first-order time constant (s); 0 = none.
    pub servo_tau: f64,
    /// Servo slew-rate limit (rad/s); 0 = none. (AX-12A no load: 59 rpm = 6.2 rad/s.)
    /// A rate limit without a time constant uses a 1 ms lag that saturates at the rate.
    pub servo_rate_max: f64,
    /// Motor thrust first-order time constant (s); 0 = none.
    pub motor_tau: f64,
}

impl ActuatorModel {
    /// Whether any actuator dynamics is modelled.
    pub fn is_active(&self) -> bool {
        self.servo_tau > 0.0 || self.servo_rate_max > 0.0 || self.motor_tau > 0.0
    }
}

/// Constant disturbances: an inertial force and a body torque (both zero by default).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Disturbance {
    /// Force in the inertial frame (N).
    pub force_inertial: Vec3,
    /// Torque in the body frame (N m).
    pub torque_body: Vec3,
    /// Rotor drag, linear in the body-frame velocity: the body force
    /// `-m diag(d_x, d_y, d_z) R^T v` (coefficients mass-normalised, 1/s). Zero by default;
    /// the realistic profile sets it (Faessler, Franchi, Scaramuzza 2018, the rotor-drag
    /// model of a multirotor: `D = diag(d_x, d_y, d_z)`, eq. 2 there).
    pub drag: [f64; 3],
    /// The air's velocity (m/s, world): the drag acts on the air-relative velocity,
    /// `-m D R^T (v - wind)` (`crate::wind`).
    pub wind: Vec3,
}

/// What drives the plant during a step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    /// Actuator commands `U_1` (through the actuator model and eq. 11).
    Actuators(Actuators),
    /// A body wrench applied directly (bypasses allocation and actuator limits; used to
    /// study the attitude dynamics alone, as in Proposition 2).
    Wrench(Wrench),
}

/// The bicopter plant: parameters, state, actuator model and state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plant {
    /// Physical parameters (`m`, `g`, `J`, `l_m`, `l_p` are used).
    pub params: Params,
    /// Rigid-body state.
    pub state: RigidBodyState,
    /// Actuator model.
    pub actuator_model: ActuatorModel,
    /// Actual actuator positions / thrusts (equal the command when the model is off).
    pub actuators: Actuators,
    /// Constant disturbances.
    pub disturbance: Disturbance,
    /// Optional ground plane `z = ground` (None: no ground, free fall below any height).
    /// On it, with net vertical force pointing down, the vehicle rests on its legs:
    /// position and attitude held, velocities zero.
    pub ground: Option<f64>,
    resting: bool,
}

/// An RK stage's attitude `R0 exp(hat(u))` (`u = None`: `R0`), applied to vectors.
struct Attitude<'a> {
    r0: &'a Mat3,
    u: Option<Vec3>,
}

impl Attitude<'_> {
    /// `R x`: a body vector in the inertial frame.
    fn to_inertial(&self, x: &Vec3) -> Vec3 {
        match &self.u {
            None => self.r0 * x,
            Some(u) => self.r0 * exp_apply(u, x),
        }
    }

    /// `R^T x = exp(-hat(u)) R0^T x`: an inertial vector in the body frame.
    fn to_body(&self, x: &Vec3) -> Vec3 {
        let b = self.r0.transpose() * x;
        match &self.u {
            None => b,
            Some(u) => exp_apply(&-u, &b),
        }
    }
}

/// The part of an RK stage's state its derivative needs: velocity, attitude, body rate.
struct Stage<'a> {
    v: Vec3,
    omega: Vec3,
    att: Attitude<'a>,
}

/// Time derivative of the full state at one RK stage.
#[derive(Clone, Copy)]
struct Deriv {
    xi: Vec3,
    v: Vec3,
    omega_body: Vec3, // R_dot = R hat(omega_body)
    omega: Vec3,
    act: [f64; 4],
}

impl Plant {
    /// A plant at `state` with actuators at rest.
    pub fn new(params: Params, state: RigidBodyState) -> Self {
        Self {
            params,
            state,
            actuator_model: ActuatorModel::default(),
            actuators: Actuators::default(),
            disturbance: Disturbance::default(),
            ground: None,
            resting: false,
        }
    }

    /// Whether the vehicle is resting on the ground (see [`Plant::ground`]).
    pub fn is_resting(&self) -> bool {
        self.resting
    }

    /// Applies the ground contact to the current state: on or below the ground with the net
    /// vertical force pointing down, the vehicle rests; lifting off releases it.
    pub fn settle(&mut self) {
        let Some(zg) = self.ground else {
            self.resting = false;
            return;
        };
        if self.state.xi.z > zg {
            self.resting = false;
            return;
        }
        let a = self.acceleration(&self.state, &self.wrench().force);
        self.state.xi.z = zg;
        if a.z <= 0.0 {
            self.state.v = Vec3::zeros();
            self.state.omega = Vec3::zeros();
            self.resting = true;
        } else {
            self.state.v.z = self.state.v.z.max(0.0);
            self.resting = false;
        }
    }

    /// What an IMU on the body senses now (the one home of it for every host): the attitude,
    /// the body rate, the angular acceleration of eq. (7) with the disturbance torque, and
    /// the inertial acceleration of eq. (6) with the disturbances and the rotor drag. At rest
    /// on the ground nothing moves.
    pub fn imu_truth(&self) -> crate::sensors::Truth {
        let s = &self.state;
        if self.resting {
            return crate::sensors::Truth {
                r: s.r,
                omega: Vec3::zeros(),
                omega_dot: Vec3::zeros(),
                accel: Vec3::zeros(),
            };
        }
        let w = self.wrench();
        let j = Vec3::from(self.params.inertia);
        let torque = w.torque + self.disturbance.torque_body;
        crate::sensors::Truth {
            r: s.r,
            omega: s.omega,
            omega_dot: (torque - s.omega.cross(&j.component_mul(&s.omega))).component_div(&j),
            accel: self.acceleration(s, &w.force),
        }
    }

    /// The body wrench the current actuator state produces (eq. 11).
    pub fn wrench(&self) -> Wrench {
        forward(&self.params, &self.actuators)
    }

    /// Inertial acceleration `v_dot` for a body force (eq. 6), plus the disturbances and the
    /// rotor drag.
    pub fn acceleration(&self, state: &RigidBodyState, body_force: &Vec3) -> Vec3 {
        self.acceleration_at(
            &state.v,
            &Attitude {
                r0: &state.r,
                u: None,
            },
            body_force,
        )
    }

    /// [`Plant::acceleration`] at velocity `v` and attitude `att`.
    #[inline]
    fn acceleration_at(&self, v: &Vec3, att: &Attitude, body_force: &Vec3) -> Vec3 {
        let p = &self.params;
        let force = if self.disturbance.drag == [0.0; 3] {
            *body_force // no drag: the term is zero
        } else {
            let d = Vec3::from(self.disturbance.drag);
            body_force - d.component_mul(&att.to_body(&(v - self.disturbance.wind))) * p.m
        };
        (att.to_inertial(&force) + self.disturbance.force_inertial) / p.m - Vec3::new(0.0, 0.0, p.g)
    }

    /// The body wrench of actuator state `act` under `input` (eq. 11, or the input itself).
    fn wrench_of(&self, act: &[f64; 4], input: &Input) -> Wrench {
        match input {
            Input::Wrench(w) => *w,
            Input::Actuators(_) => {
                let a = Actuators {
                    f_l: act[0],
                    f_r: act[1],
                    beta_l: act[2],
                    beta_r: act[3],
                };
                forward(&self.params, &a)
            }
        }
    }

    /// The state derivative at a stage (velocity, attitude, body rate) with actuator state
    /// `act` and its wrench `w`.
    #[inline]
    fn deriv(&self, s: &Stage, act: &[f64; 4], w: &Wrench, input: &Input) -> Deriv {
        let p = &self.params;
        let act_dot = match input {
            Input::Wrench(_) => [0.0; 4],
            Input::Actuators(cmd) => self.actuator_rates(cmd, act),
        };
        let j = Vec3::from(p.inertia);
        let torque = w.torque + self.disturbance.torque_body;
        // (7): J Omega_dot = -Omega x J Omega + tau
        let omega_dot = (torque - s.omega.cross(&j.component_mul(&s.omega))).component_div(&j);
        Deriv {
            xi: s.v,
            v: self.acceleration_at(&s.v, &s.att, &w.force),
            omega_body: s.omega,
            omega: omega_dot,
            act: act_dot,
        }
    }

    fn actuator_rates(&self, cmd: &Actuators, act: &[f64; 4]) -> [f64; 4] {
        let m = &self.actuator_model;
        let motor = |c: f64, x: f64| {
            if m.motor_tau > 0.0 {
                (c - x) / m.motor_tau
            } else {
                0.0
            }
        };
        let servo = |c: f64, x: f64| {
            let r = if m.servo_tau > 0.0 {
                (c - x) / m.servo_tau
            } else {
                0.0
            };
            if m.servo_rate_max > 0.0 {
                r.max(-m.servo_rate_max).min(m.servo_rate_max)
            } else {
                r
            }
        };
        [
            motor(cmd.f_l, act[0]),
            motor(cmd.f_r, act[1]),
            servo(cmd.beta_l, act[2]),
            servo(cmd.beta_r, act[3]),
        ]
    }

    /// Advances the plant by `h` seconds under `input` with one RKMK4 step.
    pub fn step(&mut self, input: &Input, h: f64) {
        let m = self.actuator_model;
        // Without a lag the actuator follows its command at once; a pure rate limit
        // (no time constant) is modelled as a very fast lag that saturates at the rate.
        let mut model = m;
        if let Input::Actuators(cmd) = input {
            if m.motor_tau <= 0.0 {
                self.actuators.f_l = cmd.f_l;
                self.actuators.f_r = cmd.f_r;
            }
            if m.servo_tau <= 0.0 && m.servo_rate_max <= 0.0 {
                self.actuators.beta_l = cmd.beta_l;
                self.actuators.beta_r = cmd.beta_r;
            } else if m.servo_tau <= 0.0 {
                model.servo_tau = 1e-3;
            }
        }
        let saved = self.actuator_model;
        self.actuator_model = model;

        let s0 = self.state;
        let a0 = [
            self.actuators.f_l,
            self.actuators.f_r,
            self.actuators.beta_l,
            self.actuators.beta_r,
        ];
        // a stage's attitude is R0 exp(hat(u)); its derivative needs it only applied to
        // vectors, so no stage matrix is formed
        let stage = |u: Vec3, d: &Deriv, c: f64| -> (Stage, [f64; 4]) {
            let mut an = a0;
            for (x, dx) in an.iter_mut().zip(d.act) {
                *x += dx * c;
            }
            let st = Stage {
                v: s0.v + d.v * c,
                omega: s0.omega + d.omega * c,
                att: Attitude {
                    r0: &s0.r,
                    u: Some(u),
                },
            };
            (st, an)
        };
        let dexpinv = |u: &Vec3, w: &Vec3| -> Vec3 {
            let uw = u.cross(w);
            w + uw * 0.5 + u.cross(&uw) / 12.0
        };

        // the wrench of the step's actuator state, reused by the stages whose actuator
        // state equals it (every stage, when the actuators are settled or instant)
        let w0 = self.wrench_of(&a0, input);
        let wrench = |a: &[f64; 4]| {
            if *a == a0 {
                w0
            } else {
                self.wrench_of(a, input)
            }
        };
        let st1 = Stage {
            v: s0.v,
            omega: s0.omega,
            att: Attitude { r0: &s0.r, u: None },
        };
        let d1 = self.deriv(&st1, &a0, &w0, input);
        let k1 = d1.omega_body; // u = 0
        let u2 = k1 * (h / 2.0);
        let (s2, a2) = stage(u2, &d1, h / 2.0);
        let d2 = self.deriv(&s2, &a2, &wrench(&a2), input);
        let k2 = dexpinv(&u2, &d2.omega_body);
        let u3 = k2 * (h / 2.0);
        let (s3, a3) = stage(u3, &d2, h / 2.0);
        let d3 = self.deriv(&s3, &a3, &wrench(&a3), input);
        let k3 = dexpinv(&u3, &d3.omega_body);
        let u4 = k3 * h;
        let (s4, a4) = stage(u4, &d3, h);
        let d4 = self.deriv(&s4, &a4, &wrench(&a4), input);
        let k4 = dexpinv(&u4, &d4.omega_body);

        let w = h / 6.0;
        let u = (k1 + (k2 + k3) * 2.0 + k4) * w;
        let comb = |a: Vec3, b: Vec3, c: Vec3, d: Vec3| (a + (b + c) * 2.0 + d) * w;
        let mut r = s0.r * exp(&u);
        // exp keeps R on SO(3) to rounding; re-project only if rounding has accumulated
        // (|R^T R - I|_F > 1e-12, from the six distinct entries of the symmetric R^T R)
        if orthogonality_sq(&r) > 1e-24 {
            r = project(&r);
        }
        self.state = RigidBodyState {
            xi: s0.xi + comb(d1.xi, d2.xi, d3.xi, d4.xi),
            v: s0.v + comb(d1.v, d2.v, d3.v, d4.v),
            r,
            omega: s0.omega + comb(d1.omega, d2.omega, d3.omega, d4.omega),
        };
        if let Input::Actuators(_) = input {
            let mut a = a0;
            for (i, x) in a.iter_mut().enumerate() {
                *x += w * (d1.act[i] + 2.0 * (d2.act[i] + d3.act[i]) + d4.act[i]);
            }
            self.actuators = Actuators {
                f_l: a[0],
                f_r: a[1],
                beta_l: a[2],
                beta_r: a[3],
            };
        }
        self.actuator_model = saved;
        self.settle();
    }

    /// Advances by `dt` in `n = ceil(dt / h_max)` equal sub-steps under a held input.
    /// This is the sample-and-hold rule shared by the native simulator and the plant FMU.
    pub fn advance(&mut self, input: &Input, dt: f64, h_max: f64) {
        let n = substeps(dt, h_max);
        let h = dt / n as f64;
        for _ in 0..n {
            self.step(input, h);
        }
    }
}

/// `|R^T R - I|_F^2`, from the upper triangle of the symmetric `R^T R`.
fn orthogonality_sq(r: &Mat3) -> f64 {
    let c = [r.column(0), r.column(1), r.column(2)];
    let mut sum = 0.0;
    for i in 0..3 {
        let d = c[i].dot(&c[i]) - 1.0;
        sum += d * d;
        for j in i + 1..3 {
            let o = c[i].dot(&c[j]);
            sum += 2.0 * o * o;
        }
    }
    sum
}

/// Number of equal sub-steps no longer than `h_max` that cover `dt` (at least 1).
/// A relative slack of 1e-9 keeps `dt = k h_max` from rounding up to `k + 1`.
pub fn substeps(dt: f64, h_max: f64) -> usize {
    let n = libm::ceil(dt / h_max * (1.0 - 1e-9));
    if n < 1.0 {
        1
    } else {
        n as usize
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use controller::so3::Euler;

    #[test]
    fn a_stage_attitude_applied_to_vectors_is_the_stage_matrix() {
        // R0 exp(hat(u)) applied to vectors (RKMK4's stages) against the matrix, with drag
        // (which needs R^T v) and without, for stage rotations both sides of exp's switch
        let mut plant = Plant::new(
            Params::PAPER,
            RigidBodyState {
                r: Euler::new(0.4, -0.3, 1.1).to_rotation(),
                v: Vec3::new(1.5, -0.7, 0.4),
                ..Default::default()
            },
        );
        let f = Vec3::new(2.0, 0.0, 45.0);
        for drag in [[0.0; 3], [0.5, 0.5, 0.1]] {
            plant.disturbance.drag = drag;
            for t in [0.0, 1e-4, 0.015, 0.05] {
                let u = Vec3::new(0.6, 0.0, -0.8) * t;
                let s = plant.state;
                let stage = Attitude {
                    r0: &s.r,
                    u: Some(u),
                };
                let matrix = RigidBodyState {
                    r: s.r * exp(&u),
                    ..s
                };
                let a = plant.acceleration_at(&s.v, &stage, &f);
                let b = plant.acceleration(&matrix, &f);
                assert!((a - b).norm() < 1e-14, "drag {drag:?}, t {t}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn the_imu_truth_is_the_motion_the_integrator_produces() {
        // a spinning, tilted vehicle under a disturbance torque and force, the actuators held
        // (wrench input, no lag): the angular and linear accelerations the IMU is told must
        // be the rates of change of the integrated body rate and velocity (central
        // differences over +/- 10 us), the disturbance torque included
        let mut plant = Plant::new(
            Params::PAPER,
            RigidBodyState {
                r: Euler::new(0.3, -0.2, 0.9).to_rotation(),
                v: Vec3::new(0.4, -0.3, 0.2),
                omega: Vec3::new(0.5, -0.8, 0.3),
                ..Default::default()
            },
        );
        plant.disturbance.torque_body = Vec3::new(0.2, -0.1, 0.05);
        plant.disturbance.force_inertial = Vec3::new(0.3, 0.0, -0.2);
        let w = Wrench {
            force: Vec3::new(1.0, 0.0, 48.0),
            torque: Vec3::new(0.1, 0.3, -0.2),
        };
        plant.actuators = controller::allocation::inverse(&Params::PAPER, &w.torque, w.force.z)
            .expect("a finite wrench")
            .actuators;
        let held = plant.wrench();
        let truth = plant.imu_truth();
        // forward differences over h and h/2, extrapolated (Richardson)
        let rate = |h: f64| {
            let mut p = Plant::new(Params::PAPER, plant.state);
            p.actuators = plant.actuators;
            p.disturbance = plant.disturbance;
            p.step(&Input::Wrench(held), h);
            (
                (p.state.omega - plant.state.omega) / h,
                (p.state.v - plant.state.v) / h,
            )
        };
        let h = 1e-6;
        let ((w1, v1), (w2, v2)) = (rate(h), rate(h / 2.0));
        let omega_dot = (w2 * 4.0 - w1) / 3.0;
        let v_dot = (v2 * 4.0 - v1) / 3.0;
        // measured: 8e-8 and 2e-6, the differences' own error
        assert!(
            (truth.omega_dot - omega_dot).norm() < 1e-5,
            "{} vs {omega_dot}",
            truth.omega_dot
        );
        assert!(
            (truth.accel - v_dot).norm() < 1e-5,
            "{} vs {v_dot}",
            truth.accel
        );
        // without the disturbance torque the angular acceleration differs by J^-1 tau_d
        let j = Vec3::from(Params::PAPER.inertia);
        let tau_d = plant.disturbance.torque_body.component_div(&j);
        assert!(
            tau_d.norm() > 0.5,
            "the disturbance's share {tau_d} is what the test tells apart"
        );
        // at rest on the ground nothing moves
        let mut resting = Plant::new(Params::PAPER, RigidBodyState::default());
        resting.ground = Some(0.0);
        resting.settle();
        let t = resting.imu_truth();
        assert_eq!(
            (t.omega, t.omega_dot, t.accel),
            (Vec3::zeros(), Vec3::zeros(), Vec3::zeros())
        );
    }
}
