//! Checks and restores of the plant FMU's saved state (`fmi2DeSerializeFMUstate`): the
//! flow block, the links block and the base numbers (see `BicopterPlant::save`).

use super::{vr, BicopterPlant, HISTORY, MAX_FLOW_US, STATE_LEN};
use crate::model::Model;
use controller::allocation::Actuators;
use controller::so3::{Mat3, Vec3};
use vehicle::dynamics::RigidBodyState;
use vehicle::link::Links;

impl BicopterPlant {
    /// The flow block of a saved state (see `save`): `t0`, rates, range and time finite,
    /// the quality a whole number in [0, 255], the range -1 or >= 0, the flags 0 or 1, the
    /// sensor flag 1 exactly in profile 1, the schedule's times whole and in [0, 9e15] us.
    /// The noise-stream words are raw bit patterns.
    pub(super) fn validate_flow(values: &[f64], f: &[f64]) -> Result<(), String> {
        if let Some((i, x)) = f[..7].iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(format!("plant state: flow entry {i} = {x} is not finite"));
        }
        let flag = |x: f64| x == 0.0 || x == 1.0;
        let whole = |x: f64, hi: f64| x >= 0.0 && x <= hi && x.fract() == 0.0;
        if !whole(f[3], 255.0) {
            return Err(format!(
                "plant state: flow quality = {} must be a whole number in [0, 255]",
                f[3]
            ));
        }
        if !(f[4] == -1.0 || f[4] >= 0.0) {
            return Err(format!(
                "plant state: flow range = {} must be -1 (invalid) or >= 0",
                f[4]
            ));
        }
        if !(flag(f[5]) && flag(f[7]) && flag(f[12]) && flag(f[15])) {
            return Err("plant state: a flow flag is not 0 or 1".into());
        }
        if f[12] == 1.0 && !f[13].is_finite() {
            return Err(format!(
                "plant state: the flow noise stream's cached normal {} is not finite",
                f[13]
            ));
        }
        let profile = values.get(vr::PROFILE).copied().unwrap_or(0.0);
        if (f[7] == 1.0) != (profile == 1.0) {
            return Err(format!(
                "plant state: flow module flag {} does not match profile = {profile}",
                f[7]
            ));
        }
        if !(whole(f[14], MAX_FLOW_US) && whole(f[16], MAX_FLOW_US)) {
            return Err(format!(
                "plant state: flow schedule ({}, {}) us must be whole numbers in [0, {MAX_FLOW_US:e}]",
                f[14], f[16]
            ));
        }
        Ok(())
    }

    /// The links block of a saved state (see `save`): the flag 1 exactly in profile 1, what
    /// arrived finite (the count a whole number below 2^32, lidar_h -1 or >= 0), and in
    /// profile 1 the links as `Links::load` checks them.
    pub(super) fn validate_links(values: &[f64], k: &[f64]) -> Result<(), String> {
        let profile = values.get(vr::PROFILE).copied().unwrap_or(0.0);
        if !((k[0] == 1.0) == (profile == 1.0) && (k[0] == 0.0 || k[0] == 1.0)) {
            return Err(format!(
                "plant state: links flag {} does not match profile = {profile}",
                k[0]
            ));
        }
        if let Some(x) = k[1..14].iter().find(|x| !x.is_finite()) {
            return Err(format!(
                "plant state: arrived sample entry {x} is not finite"
            ));
        }
        if !(k[11] >= 0.0 && k[11] < 4.0e9 && k[11].fract() == 0.0) {
            return Err(format!(
                "plant state: IMU arrival count {} is not a whole number",
                k[11]
            ));
        }
        if !(k[13] == -1.0 || k[13] >= 0.0) {
            return Err(format!(
                "plant state: arrived lidar_h = {} must be -1 (invalid) or >= 0",
                k[13]
            ));
        }
        if k[0] == 1.0 {
            Links::new(&vehicle::profile::Unit::ideal(), 0)
                .load(&k[14..])
                .map_err(|e| format!("plant state: {e}"))?;
        }
        Ok(())
    }

    pub(super) fn load_base(&mut self, values: &[f64], d: &[f64]) -> Result<(), String> {
        if d.len() < STATE_LEN + 2 {
            return Err("plant state: wrong length".into());
        }
        let mut v = values.to_vec();
        self.initialize(0.0, &mut v)?;
        self.vehicle.plant.state = RigidBodyState {
            xi: Vec3::new(d[0], d[1], d[2]),
            v: Vec3::new(d[3], d[4], d[5]),
            r: Mat3::from_row_slice(&d[6..15]),
            omega: Vec3::new(d[15], d[16], d[17]),
        };
        self.vehicle.plant.actuators = Actuators {
            f_l: d[18],
            f_r: d[19],
            beta_l: d[20],
            beta_r: d[21],
        };
        self.held = Actuators {
            f_l: d[22],
            f_r: d[23],
            beta_l: d[24],
            beta_r: d[25],
        };
        self.lidar_h = d[26];
        self.vehicle
            .sensors
            .set_gyro_bias(Vec3::new(d[27], d[28], d[29]));
        for k in 0..3 {
            self.readings[k] = Vec3::new(d[30 + 3 * k], d[31 + 3 * k], d[32 + 3 * k]);
        }
        let words = [
            d[39].to_bits(),
            d[40].to_bits(),
            d[41].to_bits(),
            d[42].to_bits(),
        ];
        let spare = (d[43] != 0.0).then(|| d[44].to_bits());
        self.vehicle
            .sensors
            .set_rng(vehicle::rng::Rng::from_state(words, spare));
        self.initialized = d[45] != 0.0;
        self.t_now = d[STATE_LEN];
        self.history.clear();
        for e in d[STATE_LEN + 2..].chunks_exact(11).take(HISTORY) {
            self.history.push_back(e.try_into().expect("chunks of 11"));
        }
        Ok(())
    }
}
