//! The realistic vehicle's links between the airframe and the flight computer, part of the
//! one vehicle assembly ([`crate::assembly`]) of the native realistic loop
//! (`bicopter-sim --profile realistic`), the plant FMU's `profile = 1` and the SIL, so that
//! each delivers the same samples at the same instants:
//!
//! * IMU samples reach the computer `imu_latency_s + U(0, imu_jitter_s)` after they are
//!   taken (one uniform draw per sample), in order;
//! * the lidar (TFmini-S: whole centimetres, about 5 mm noise, 0..12 m, only while
//!   `R[3,3] > 0.5`) is read at every second IMU sample and arrives `lidar_latency_s` later;
//! * tilt commands reach the servos `servo_bus_delay_s` after they are sent.
//!
//! The jitter and the lidar noise come from one stream, `Rng::new(seed ^ 0xA5A5)`, drawn in
//! sample order (jitter, then the lidar's normal when it is read).

use crate::dynamics::RigidBodyState;
use crate::profile::{DelayLine, Unit};
use crate::rng::Rng;
use crate::sensors::Readings;

/// Entries each delay line holds: a delay that would need more is refused
/// ([`LinkFull`]), never a sample silently dropped.
pub const LINE_CAPACITY: usize = 64;

/// Numbers in a saved [`Links`] (see [`Links::save`]).
pub const SAVED_LEN: usize =
    1 + 6 + 2 + (1 + 10 * LINE_CAPACITY) + (1 + 2 * LINE_CAPACITY) + (1 + 3 * LINE_CAPACITY);

/// TFmini-S range reading of a vehicle at height `z` (m) with `R[3,3] = c`, plus the
/// noise `n` (a standard normal): `None` when tilted beyond 60 degrees (`c <= 0.5`).
pub fn tfmini_reading(z: f64, c: f64, n: f64) -> Option<f64> {
    (c > 0.5).then(|| {
        ((z.max(0.0) / c + 0.005 * n) * 100.0)
            .round()
            .clamp(0.0, 1200.0)
            / 100.0
    })
}

/// A delay line ran out of room: the delay spans more than [`LINE_CAPACITY`] pushes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LinkFull(pub &'static str);

impl core::fmt::Display for LinkFull {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "the {} link holds more than {LINE_CAPACITY} samples in flight: its delay is too long for this step (use a longer step or a shorter delay)",
            self.0
        )
    }
}

impl std::error::Error for LinkFull {}

/// The three links of one unit (see the module documentation).
#[derive(Clone, Debug)]
pub struct Links {
    rng: Rng,
    imu: DelayLine<Readings, LINE_CAPACITY>,
    lidar: DelayLine<f64, LINE_CAPACITY>,
    servo: DelayLine<(f64, f64), LINE_CAPACITY>,
    goal: (f64, f64),
    samples: u64,
    imu_latency: f64,
    imu_jitter: f64,
    lidar_latency: f64,
    bus_delay: f64,
}

impl Links {
    /// The links of `unit`, their noise stream from `seed` (the unit's seed); servo goals
    /// start centred.
    pub fn new(unit: &Unit, seed: u64) -> Self {
        Self {
            rng: Rng::new(seed ^ 0xA5A5),
            imu: DelayLine::default(),
            lidar: DelayLine::default(),
            servo: DelayLine::default(),
            goal: (0.0, 0.0),
            samples: 0,
            imu_latency: unit.imu_latency_s,
            imu_jitter: unit.imu_jitter_s,
            lidar_latency: unit.lidar_latency_s,
            bus_delay: unit.servo_bus_delay_s,
        }
    }

    /// Whether each line has room for one more entry: checked before a step, so that a step
    /// that passes it cannot fail half-way ([`Links::send_tilt`] and [`Links::sample`] add
    /// at most one entry to each line).
    pub fn room(&self) -> Result<(), LinkFull> {
        for (len, name) in [
            (self.imu.len(), "IMU"),
            (self.lidar.len(), "lidar"),
            (self.servo.len(), "servo bus"),
        ] {
            if len == LINE_CAPACITY {
                return Err(LinkFull(name));
            }
        }
        Ok(())
    }

    /// Sends the tilt command `(beta_l, beta_r)` at time `t`.
    pub fn send_tilt(&mut self, t: f64, beta: (f64, f64)) -> Result<(), LinkFull> {
        push(&mut self.servo, t + self.bus_delay, beta, "servo bus")
    }

    /// The tilt goal the servos hold at time `t`: the newest command arrived by then.
    pub fn tilt_goal(&mut self, t: f64) -> (f64, f64) {
        while let Some(g) = self.servo.pop_due(t) {
            self.goal = g;
        }
        self.goal
    }

    /// Takes the IMU sample `readings` at time `t` of a vehicle in `state` (and the lidar
    /// reading, at every second sample).
    pub fn sample(
        &mut self,
        t: f64,
        readings: Readings,
        state: &RigidBodyState,
    ) -> Result<(), LinkFull> {
        let arrival = t + self.imu_latency + self.imu_jitter * self.rng.uniform();
        push(&mut self.imu, arrival, readings, "IMU")?;
        if self.samples % 2 == 1 {
            let c = state.r[(2, 2)];
            if c > 0.5 {
                let h = tfmini_reading(state.xi.z, c, self.rng.normal()).expect("c > 0.5");
                push(&mut self.lidar, t + self.lidar_latency, h, "lidar")?;
            }
        }
        self.samples += 1;
        Ok(())
    }

    /// The next lidar reading arrived by time `t`, oldest first.
    pub fn lidar_due(&mut self, t: f64) -> Option<f64> {
        self.lidar.pop_due(t)
    }

    /// The IMU samples arrived by time `t`, as the flight computer reads them: the newest,
    /// and how many arrived (samples arriving together, a latency plus jitter straddling a
    /// step, overwrite one another as in an IMU's output registers).
    pub fn imu_arrived(&mut self, t: f64) -> (Option<Readings>, u32) {
        let (mut newest, mut count) = (None, 0);
        while let Some(r) = self.imu.pop_due(t) {
            newest = Some(r);
            count += 1;
        }
        (newest, count)
    }

    /// Appends the links' dynamic state, [`SAVED_LEN`] numbers: the sample count, the
    /// noise stream (4 words as bit patterns, spare flag, spare word), the servo goal, then
    /// each line (IMU, lidar, servo) as its entry count and [`LINE_CAPACITY`] slots of
    /// (arrival time, value), unused slots zero.
    pub fn save(&self, out: &mut Vec<f64>) {
        out.push(self.samples as f64);
        out.extend(self.rng.state().iter().map(|w| f64::from_bits(*w)));
        out.push(self.rng.spare().is_some() as u8 as f64);
        out.push(f64::from_bits(self.rng.spare().unwrap_or(0)));
        out.extend_from_slice(&[self.goal.0, self.goal.1]);
        save_line(&self.imu, 10, out, |r| {
            let mut v = [0.0; 9];
            v[..3].copy_from_slice(r.acc.as_slice());
            v[3..6].copy_from_slice(r.gyro.as_slice());
            v[6..].copy_from_slice(r.mag.as_slice());
            v.to_vec()
        });
        save_line(&self.lidar, 2, out, |h| vec![*h]);
        save_line(&self.servo, 3, out, |g| vec![g.0, g.1]);
    }

    /// Restores a state [`Links::save`] wrote (the delays stay this instance's), after
    /// checking it: the length, the count a whole number below 2^53, times and values
    /// finite, entry counts whole and at most [`LINE_CAPACITY`], the spare flag 0 or 1 and
    /// a cached normal finite.
    pub fn load(&mut self, d: &[f64]) -> Result<(), String> {
        if d.len() != SAVED_LEN {
            return Err(format!("links: {} numbers, expected {SAVED_LEN}", d.len()));
        }
        let whole = |x: f64, hi: f64| x >= 0.0 && x <= hi && x.fract() == 0.0;
        if !whole(d[0], 9.0e15) {
            return Err(format!(
                "links: sample count {} is not a whole number",
                d[0]
            ));
        }
        if !(d[5] == 0.0 || d[5] == 1.0) {
            return Err(format!("links: noise flag {} must be 0 or 1", d[5]));
        }
        if d[5] == 1.0 && !d[6].is_finite() {
            return Err(format!("links: the cached normal {} is not finite", d[6]));
        }
        if !(d[7].is_finite() && d[8].is_finite()) {
            return Err("links: servo goal not finite".into());
        }
        let mut at = 9;
        let mut lines: [(usize, &[f64]); 3] = [(0, &[]); 3];
        for (k, (name, width)) in [("IMU", 10), ("lidar", 2), ("servo", 3)]
            .into_iter()
            .enumerate()
        {
            let n = d[at];
            if !whole(n, LINE_CAPACITY as f64) {
                return Err(format!(
                    "links: {name} line count {n} is not a whole number in [0, {LINE_CAPACITY}]"
                ));
            }
            let slots = &d[at + 1..at + 1 + width * LINE_CAPACITY];
            let used = &slots[..width * n as usize];
            if let Some(x) = used.iter().find(|x| !x.is_finite()) {
                return Err(format!("links: {name} line entry {x} is not finite"));
            }
            lines[k] = (width, used);
            at += 1 + width * LINE_CAPACITY;
        }
        self.samples = d[0] as u64;
        let words = [
            d[1].to_bits(),
            d[2].to_bits(),
            d[3].to_bits(),
            d[4].to_bits(),
        ];
        self.rng = Rng::from_state(words, (d[5] != 0.0).then(|| d[6].to_bits()));
        self.goal = (d[7], d[8]);
        let v3 = |s: &[f64]| controller::so3::Vec3::new(s[0], s[1], s[2]);
        self.imu = DelayLine::default();
        for e in lines[0].1.chunks_exact(lines[0].0) {
            let r = Readings {
                acc: v3(&e[1..4]),
                gyro: v3(&e[4..7]),
                mag: v3(&e[7..10]),
            };
            self.imu.push(e[0], r);
        }
        self.lidar = DelayLine::default();
        for e in lines[1].1.chunks_exact(lines[1].0) {
            self.lidar.push(e[0], e[1]);
        }
        self.servo = DelayLine::default();
        for e in lines[2].1.chunks_exact(lines[2].0) {
            self.servo.push(e[0], (e[1], e[2]));
        }
        Ok(())
    }
}

fn push<T: Copy>(
    line: &mut DelayLine<T, LINE_CAPACITY>,
    t: f64,
    value: T,
    name: &'static str,
) -> Result<(), LinkFull> {
    if line.len() == LINE_CAPACITY {
        return Err(LinkFull(name));
    }
    line.push(t, value);
    Ok(())
}

fn save_line<T: Copy>(
    line: &DelayLine<T, LINE_CAPACITY>,
    width: usize,
    out: &mut Vec<f64>,
    values: impl Fn(&T) -> Vec<f64>,
) {
    out.push(line.len() as f64);
    let start = out.len();
    for (t, v) in line.entries() {
        out.push(t);
        out.extend(values(&v));
    }
    out.resize(start + width * LINE_CAPACITY, 0.0);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::Realistic;
    use controller::so3::Vec3;

    fn readings(x: f64) -> Readings {
        Readings {
            acc: Vec3::new(x, 0.0, 9.8),
            gyro: Vec3::new(0.0, x, 0.0),
            mag: Vec3::new(0.2, 0.0, x),
        }
    }

    #[test]
    fn samples_arrive_after_latency_plus_jitter_and_the_lidar_every_second_sample() {
        let unit = Realistic::default().unit(9.8, 3);
        let mut l = Links::new(&unit, 3);
        let mut s = RigidBodyState::default();
        s.xi.z = 0.4;
        let (mut imu, mut lidar) = (Vec::new(), Vec::new());
        for k in 0..200 {
            let t = k as f64 * 0.005;
            l.sample(t, readings(t), &s).unwrap();
            let te = t; // polled at the sample instants
            while let Some(h) = l.lidar_due(te) {
                lidar.push((te, h));
            }
            let (newest, count) = l.imu_arrived(te);
            assert!(count <= 1, "{count} at {te}");
            if let Some(r) = newest {
                imu.push((te, r.acc.x));
            }
        }
        // 3 ms + U(0, 1 ms) < 5 ms: each sample arrives at the next instant
        assert_eq!(imu.len(), 199);
        for (te, x) in &imu {
            assert!((te - x - 0.005).abs() < 1e-12, "{te} {x}");
        }
        // the lidar: every second sample, 10 ms later, on the 5 ms grid -> 2 instants later
        assert_eq!(lidar.len(), 99);
        for (_, h) in &lidar {
            assert!((h - 0.4).abs() <= 0.03, "{h}");
            assert_eq!((h * 100.0).round(), h * 100.0);
        }
    }

    #[test]
    fn tilt_commands_take_effect_after_the_bus_delay() {
        let unit = Realistic::default().unit(9.8, 1);
        let mut l = Links::new(&unit, 1);
        l.send_tilt(0.0, (0.1, -0.1)).unwrap();
        assert_eq!(l.tilt_goal(0.0), (0.0, 0.0));
        assert_eq!(l.tilt_goal(0.0019), (0.0, 0.0));
        assert_eq!(l.tilt_goal(0.002), (0.1, -0.1));
    }

    #[test]
    fn a_saved_state_restores_the_same_future() {
        let unit = Realistic::default().unit(9.8, 5);
        let mut a = Links::new(&unit, 5);
        let s = RigidBodyState::default();
        for k in 0..7 {
            a.sample(k as f64 * 0.001, readings(k as f64), &s).unwrap();
            a.send_tilt(k as f64 * 0.001, (k as f64, 0.0)).unwrap();
        }
        let mut saved = Vec::new();
        a.save(&mut saved);
        assert_eq!(saved.len(), SAVED_LEN);
        let mut b = Links::new(&unit, 99);
        b.load(&saved).unwrap();
        for k in 7..40 {
            let t = k as f64 * 0.001;
            for l in [&mut a, &mut b] {
                l.sample(t, readings(t), &s).unwrap();
            }
            assert_eq!(a.tilt_goal(t), b.tilt_goal(t));
            assert_eq!(a.imu_arrived(t), b.imu_arrived(t));
            assert_eq!(a.lidar_due(t), b.lidar_due(t));
        }
        let mut bad = saved.clone();
        bad[9] = 65.0;
        assert!(b.load(&bad).unwrap_err().contains("IMU line count"));
        bad = saved.clone();
        bad[10] = f64::NAN;
        assert!(b.load(&bad).unwrap_err().contains("not finite"));
        bad = saved;
        bad[5] = 1.0;
        bad[6] = f64::INFINITY;
        assert!(b.load(&bad).unwrap_err().contains("cached normal"));
    }

    #[test]
    fn a_delay_longer_than_the_line_is_refused() {
        let mut unit = Realistic::default().unit(9.8, 1);
        unit.imu_latency_s = 0.1;
        let mut l = Links::new(&unit, 1);
        let s = RigidBodyState::default();
        let mut err = None;
        for k in 0..100 {
            if let Err(e) = l.sample(k as f64 * 0.001, readings(0.0), &s) {
                err = Some(e);
                break;
            }
        }
        assert_eq!(err, Some(LinkFull("IMU")));
        assert!(err.unwrap().to_string().contains("more than 64"));
        assert_eq!(l.room(), Err(LinkFull("IMU")));
    }
}
