//! A lab motion-capture system (Vicon / OptiTrack class) as the drone sees it over UDP:
//! poses captured at a fixed rate, with white position and attitude noise, dropouts in
//! bursts, and a latency (constant + uniform jitter) between capture and arrival.
//!
//! Dropouts: a Gilbert-style two-state model. A captured sample starts a dropout burst with
//! probability `dropout_prob`; a burst's length (samples) is geometric with mean
//! `dropout_burst_mean`. Arrivals are delivered in order of arrival time (jitter can reorder
//! them when it exceeds the period, as UDP can).

use crate::profile::{check_range, FieldError};
use crate::rng::Rng;
use controller::so3::{exp, Mat3, Vec3};

/// Configuration of the motion-capture model.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default)
)]
pub struct MocapConfig {
    /// Capture rate (Hz), in [1, 1000]. Default 100.
    pub rate_hz: f64,
    /// Constant latency capture to arrival (s), in [0, 0.5]. Default 0.01.
    pub latency_s: f64,
    /// Extra latency, uniform in `[0, jitter_s)` (s), in [0, 0.1]. Default 0.002.
    pub jitter_s: f64,
    /// Position white noise per axis (m), in [0, 0.1]. Default 0.0005 (sub-millimetre, as
    /// lab systems quote).
    pub pos_sigma_m: f64,
    /// Attitude white noise per axis (rad, a small rotation applied on the body side), in
    /// [0, 0.1]. Default 0.002.
    pub att_sigma_rad: f64,
    /// Probability that a sample starts a dropout burst, in [0, 1]. Default 0.01.
    pub dropout_prob: f64,
    /// Mean burst length (samples), in [1, 1000]. Default 3.
    pub dropout_burst_mean: f64,
}

impl Default for MocapConfig {
    fn default() -> Self {
        Self {
            rate_hz: 100.0,
            latency_s: 0.01,
            jitter_s: 0.002,
            pos_sigma_m: 0.0005,
            att_sigma_rad: 0.002,
            dropout_prob: 0.01,
            dropout_burst_mean: 3.0,
        }
    }
}

impl MocapConfig {
    /// No noise, no latency, no dropout.
    pub fn ideal() -> Self {
        Self {
            latency_s: 0.0,
            jitter_s: 0.0,
            pos_sigma_m: 0.0,
            att_sigma_rad: 0.0,
            dropout_prob: 0.0,
            ..Self::default()
        }
    }

    /// Checks every field finite and in its documented range.
    pub fn validate(&self) -> Result<(), FieldError> {
        check_range("rate_hz", self.rate_hz, 1.0, 1000.0)?;
        check_range("latency_s", self.latency_s, 0.0, 0.5)?;
        check_range("jitter_s", self.jitter_s, 0.0, 0.1)?;
        check_range("pos_sigma_m", self.pos_sigma_m, 0.0, 0.1)?;
        check_range("att_sigma_rad", self.att_sigma_rad, 0.0, 0.1)?;
        check_range("dropout_prob", self.dropout_prob, 0.0, 1.0)?;
        check_range("dropout_burst_mean", self.dropout_burst_mean, 1.0, 1000.0)?;
        Ok(())
    }
}

/// One pose as delivered.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MocapSample {
    /// Capture time (s); the timestamp the system sends.
    pub t_capture: f64,
    /// Arrival time at the drone (s).
    pub t_arrival: f64,
    /// Position (m, NWU).
    pub position: Vec3,
    /// Attitude (body FLU to world NWU).
    pub r: Mat3,
}

/// The seeded model.
#[derive(Clone, Debug)]
pub struct MocapModel {
    cfg: MocapConfig,
    rng: Rng,
    /// The capture period and the next capture (us): the model keeps its clock in whole
    /// microseconds, as the flow module does, so that a host's step times an ulp apart
    /// (a sum of steps, or `k h`) capture and deliver the same samples.
    period_us: i64,
    next_capture_us: i64,
    burst_left: u64,
    /// Samples in flight, with their arrival time (us).
    in_flight: Vec<(i64, MocapSample)>,
    /// Samples dropped so far.
    pub dropped: u64,
    /// Samples captured (delivered or in flight) so far.
    pub captured: u64,
}

impl MocapModel {
    /// A model from a validated configuration and a seed.
    pub fn new(cfg: MocapConfig, seed: u64) -> Result<Self, FieldError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            rng: Rng::new(seed),
            period_us: (1e6 / cfg.rate_hz).round() as i64,
            next_capture_us: 0,
            burst_left: 0,
            in_flight: Vec::new(),
            dropped: 0,
            captured: 0,
        })
    }

    /// Its configuration.
    pub fn config(&self) -> &MocapConfig {
        &self.cfg
    }

    /// Advances to time `t` (s) with the true pose: captures when a capture is due (unless
    /// dropped) and appends to `out` every sample whose arrival time is `<= t`, in arrival
    /// order. Call it at least at the capture rate; at most one capture happens per call.
    /// What is in flight is bounded by `(latency + jitter) * rate + 2` samples.
    pub fn step(&mut self, t: f64, position: Vec3, r: Mat3, out: &mut Vec<MocapSample>) {
        let us = |s: f64| (s * 1e6).round() as i64;
        let t_us = us(t);
        if t_us >= self.next_capture_us {
            self.next_capture_us +=
                self.period_us * ((t_us - self.next_capture_us) / self.period_us + 1);
            if self.drop_this() {
                self.dropped += 1;
            } else {
                self.captured += 1;
                let c = self.cfg;
                let n = |rng: &mut Rng, s: f64| {
                    Vec3::new(s * rng.normal(), s * rng.normal(), s * rng.normal())
                };
                let p = position + n(&mut self.rng, c.pos_sigma_m);
                let dr = exp(&n(&mut self.rng, c.att_sigma_rad));
                let lat = c.latency_s + c.jitter_s * self.rng.uniform();
                let arrival_us = t_us + us(lat);
                self.in_flight.push((
                    arrival_us,
                    MocapSample {
                        t_capture: t_us as f64 * 1e-6,
                        t_arrival: arrival_us as f64 * 1e-6,
                        position: p,
                        r: r * dr,
                    },
                ));
            }
        }
        self.in_flight.sort_by_key(|(a, _)| *a);
        let due = self.in_flight.partition_point(|(a, _)| *a <= t_us);
        out.extend(self.in_flight.drain(..due).map(|(_, s)| s));
    }

    fn drop_this(&mut self) -> bool {
        if self.burst_left > 0 {
            self.burst_left -= 1;
            return true;
        }
        if self.cfg.dropout_prob > 0.0 && self.rng.uniform() < self.cfg.dropout_prob {
            // geometric length >= 1 with mean m: continue with probability 1 - 1/m
            let cont = 1.0 - 1.0 / self.cfg.dropout_burst_mean;
            let mut len = 1u64;
            while len < 100_000 && self.rng.uniform() < cont {
                len += 1;
            }
            self.burst_left = len - 1;
            return true;
        }
        false
    }

    /// Samples in flight (captured, not yet arrived).
    pub fn in_flight(&self) -> usize {
        self.in_flight.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use controller::so3::{log, rot_z};

    #[test]
    fn ideal_model_delivers_every_pose_at_once() {
        let mut m = MocapModel::new(MocapConfig::ideal(), 1).unwrap();
        let mut out = Vec::new();
        for k in 0..1000 {
            let t = k as f64 * 0.001;
            m.step(t, Vec3::new(t, 0.0, 1.0), rot_z(t), &mut out);
        }
        assert_eq!(out.len(), 100);
        for s in &out {
            assert_eq!(s.t_arrival, s.t_capture);
            // captured at the step's time, stamped in whole microseconds
            assert!((s.position - Vec3::new(s.t_capture, 0.0, 1.0)).norm() < 1e-12);
            assert!((s.r - rot_z(s.t_capture)).norm() < 1e-12);
        }
    }

    /// Step times an ulp apart (a sum of 5 ms steps, as the native loop's clock, or `k h`,
    /// as the SIL's) capture and deliver the same samples: the model's clock is in whole
    /// microseconds (with a float clock, a capture due exactly at a step fell on either side).
    #[test]
    fn step_times_an_ulp_apart_deliver_the_same_samples() {
        let cfg = MocapConfig {
            jitter_s: 0.0,
            ..MocapConfig::default()
        };
        let (mut a, mut b) = (
            MocapModel::new(cfg, 7).unwrap(),
            MocapModel::new(cfg, 7).unwrap(),
        );
        let (mut oa, mut ob) = (Vec::new(), Vec::new());
        let (mut sum, mut ulp_apart) = (0.0, 0);
        for k in 0..20_000 {
            let kh = k as f64 * 0.005;
            ulp_apart += (sum != kh) as u32;
            a.step(sum, Vec3::zeros(), Mat3::identity(), &mut oa);
            b.step(kh, Vec3::zeros(), Mat3::identity(), &mut ob);
            assert_eq!(oa.len(), ob.len(), "step {k}");
            sum += 0.005;
        }
        assert!(
            ulp_apart > 1000,
            "the two clocks differ at {ulp_apart} steps"
        );
        assert_eq!(oa, ob);
        assert!(oa.len() > 9_000);
    }

    #[test]
    fn latency_noise_and_dropout_statistics() {
        let cfg = MocapConfig {
            dropout_prob: 0.05,
            dropout_burst_mean: 4.0,
            ..MocapConfig::default()
        };
        let mut m = MocapModel::new(cfg, 3).unwrap();
        let mut out = Vec::new();
        let n_steps = 200_000;
        for k in 0..n_steps {
            let t = k as f64 * 0.001;
            m.step(t, Vec3::new(1.0, 2.0, 3.0), Mat3::identity(), &mut out);
            assert!(m.in_flight() <= 4);
        }
        let total = (m.dropped + m.captured) as f64;
        assert!((total - 20_000.0).abs() <= 1.0);
        // fraction dropped: p L / (1 + p L) with p = 0.05, L = 4 -> 1/6
        let frac = m.dropped as f64 / total;
        assert!((frac - 1.0 / 6.0).abs() < 0.02, "{frac}");
        let lat: Vec<f64> = out.iter().map(|s| s.t_arrival - s.t_capture).collect();
        let mean_lat = lat.iter().sum::<f64>() / lat.len() as f64;
        assert!((mean_lat - 0.011).abs() < 1e-4, "{mean_lat}");
        // in whole microseconds
        assert!(lat
            .iter()
            .all(|&l| (0.01 - 1e-9..=0.012 + 1e-9).contains(&l)));
        let var_x = out
            .iter()
            .map(|s| (s.position[0] - 1.0).powi(2))
            .sum::<f64>()
            / out.len() as f64;
        assert!((var_x.sqrt() - 0.0005).abs() < 2e-5, "{}", var_x.sqrt());
        let ang = out.iter().map(|s| log(&s.r).norm_squared()).sum::<f64>() / out.len() as f64;
        // three axes of 0.002 rad
        assert!((ang.sqrt() - 0.002 * 3f64.sqrt()).abs() < 1e-4);
        let bad = MocapConfig {
            dropout_prob: 1.5,
            ..MocapConfig::default()
        };
        assert_eq!(MocapModel::new(bad, 0).unwrap_err().field, "dropout_prob");
    }
}
