//! What a tick takes from the inbox: each reading dated as the flight binary can date it
//! (`inbox`), into the estimator, the position filter and the flow module's bookkeeping.

use super::flow::{self, flow_rates_body};
use super::inbox::imu_time;
use super::{BoardEvent, FlightCore, FlowMessage, Mode, Note, Source};
use crate::estimation::filter::ImuSample;
use crate::estimation::lidar::LidarInvalid;
use crate::estimation::position::{flow_body_velocity, FlowFix, MocapFix};
use crate::so3::Vec3;

impl FlightCore {
    /// Takes what arrived since the last tick, dated for the tick at `t` (see `inbox`).
    /// The host's auto-arm comes after the sensors (it waits for a usable estimate) and
    /// before the board (a pilot's switch has the last word).
    pub(super) fn take_inbox(&mut self, t: f64) {
        // after the last tick; the first tick (or a second one at the same time) takes one
        // period, not reaching back before the newest sample taken
        let t_prev = match self.last_tick {
            Some(p) if p < t => p,
            _ => (t - self.cfg.vehicle.control_period()).max(self.last_imu.min(t)),
        };
        // item by item (a copy of each reading, not of the inbox): the takers do not stage
        for k in 0..self.inbox.lidar.as_slice().len() {
            let r = self.inbox.lidar.as_slice()[k];
            self.take_lidar(t, r);
        }
        let n = self.inbox.imu.as_slice().len();
        for k in 0..n {
            let s = self.inbox.imu.as_slice()[k];
            self.take_imu(&ImuSample {
                t: imu_time(k, n, t_prev, t),
                acc: s.acc,
                gyro: s.gyro,
                mag: s.mag,
            });
        }
        for k in 0..self.inbox.flow.as_slice().len() {
            let m = self.inbox.flow.as_slice()[k];
            self.take_flow(t, m);
        }
        if let Some(p) = self.inbox.mocap {
            self.take_mocap(t, p);
        }
        self.auto_arm_request();
        for k in 0..self.inbox.board.as_slice().len() {
            let e = self.inbox.board.as_slice()[k];
            self.take_board(t, e);
        }
        self.inbox.clear();
    }

    /// An IMU sample taken at `s.t`. A sample the estimator rejects (time not advancing,
    /// non-finite gyro) is dropped and does not count as fresh. Once the estimate is usable
    /// it also predicts the position filter, and accumulates the bias-corrected rate for
    /// the next optical-flow interval.
    fn take_imu(&mut self, s: &ImuSample) {
        let Ok(verdict) = self.est.imu(s) else {
            return;
        };
        self.last_imu = s.t;
        if let Some(pc) = self.position.as_mut() {
            if self.est.not_ready().is_none() {
                let r_hat = self.est.r_hat();
                pc.pf.predict(s.t, &r_hat, &s.acc, self.cfg.vehicle.g);
                if pc.is_flow() {
                    pc.gyro_sum += s.gyro - self.est.b_hat();
                    pc.gyro_n += 1;
                }
            }
        }
        match verdict {
            Some(Ok(c)) => self.note(Note::Calibrated(c)),
            Some(Err(r)) => self.note(Note::CalibrationRefused(r)),
            None => {}
        }
    }

    /// A lidar reading dated `t`; invalid readings are counted, not used. The ground offset
    /// is subtracted.
    fn take_lidar(&mut self, t: f64, reading: Result<f64, LidarInvalid>) {
        match reading {
            Ok(h) if h.is_finite() => {
                // not `max(0.0)`: it may return either zero for -0.0, and does differ
                // between builds, so the tick would not be the same on every host
                let h = h - self.cfg.lidar_offset_m;
                let h = if h > 0.0 { h } else { 0.0 };
                self.lidar_h = Some(h);
                self.est.lidar(t, h);
                self.last_lidar = t;
            }
            _ => self.lidar_invalid += 1,
        }
    }

    /// A reading of the flow module dated `t`: the optical flow is kept until the range
    /// reading that follows it; the pair, compensated for the bias-corrected body
    /// rates averaged since the previous pair (E5) and through INAV's quality hysteresis,
    /// corrects the position filter (E6) once the vehicle is armed.
    fn take_flow(&mut self, t: f64, msg: FlowMessage) {
        let armed = self.mode == Mode::Armed;
        let lidar_h = self.lidar_h;
        let r_hat = self.est.r_hat();
        let v_z = self.est.vertical().v_z;
        let last_omega = self.est.measured().map(|m| m.omega);
        let Some(pc) = self.position.as_mut() else {
            return;
        };
        let Source::Flow {
            rate_hz,
            counts_per_deg,
        } = pc.config.source
        else {
            return;
        };
        pc.last_frame = Some(t);
        let rf = match msg {
            FlowMessage::OpticalFlow(of) => {
                pc.counters.flow_frames += 1;
                pc.pending_flow = Some(of);
                pc.flow_rate.count(t, pc.fs.config.timeout_s);
                return;
            }
            FlowMessage::Rangefinder(rf) => rf,
        };
        let Some(of) = pc.pending_flow.take() else {
            return;
        };
        let good = pc.gate.update(&of);
        let Ok(range) = rf.distance_m() else {
            pc.counters.range_invalid += 1;
            return;
        };
        if !good {
            pc.counters.flow_low_quality += 1;
            return;
        }
        let omega = if pc.gyro_n > 0 {
            pc.gyro_sum / pc.gyro_n as f64
        } else {
            last_omega.unwrap_or_else(Vec3::zeros)
        };
        pc.gyro_sum = Vec3::zeros();
        pc.gyro_n = 0;
        let Ok(rate) = flow_rates_body(&of, 1.0 / rate_hz, counts_per_deg) else {
            return;
        };
        if !armed || !pc.pf.is_started() {
            return;
        }
        if !flow::range_plausible(range, lidar_h) {
            // a range the lidar contradicts would scale the flow into a wrong velocity; fixes
            // that stop coming age the source into its failsafe
            pc.counters.range_implausible += 1;
            return;
        }
        let was_stuck = pc.stuck.is_stuck();
        if pc.stuck.update(&of, &omega, 1.0 / rate_hz, counts_per_deg) {
            // a frozen module reads as no motion: its fixes would hold the estimate still
            // while the vehicle drifts; without them the source ages into its failsafe
            pc.counters.flow_stuck += 1;
            let (frames, spread_counts) = pc.stuck.run();
            if !was_stuck {
                self.note(Note::FlowStuck {
                    frames,
                    spread_counts,
                });
            }
            return;
        }
        let fix = FlowFix {
            t,
            v_body: flow_body_velocity(rate, &omega, range),
            range,
            r_hat,
            v_z,
        };
        match pc.pf.correct(&fix) {
            Ok(()) => pc.counters.fixes += 1,
            Err(_) => pc.counters.fixes_rejected += 1,
        }
    }

    /// A motion-capture position received at `t`: dated the source's latency earlier (E4);
    /// the first one starts the filter there.
    fn take_mocap(&mut self, t: f64, position: Vec3) {
        let Some(pc) = self.position.as_mut() else {
            return;
        };
        let Source::Mocap { latency_s } = pc.config.source else {
            return;
        };
        if !(position.iter().all(|c| c.is_finite()) && t.is_finite()) {
            pc.counters.mocap_invalid += 1;
            return;
        }
        if !pc.pf.is_started() {
            pc.pf.start(t, [position.x, position.y], 0.01);
            return;
        }
        match pc.pf.correct(&MocapFix {
            t_meas: t - latency_s,
            position,
        }) {
            Ok(()) => pc.counters.fixes += 1,
            Err(_) => pc.counters.fixes_rejected += 1,
        }
    }

    /// A board event dated `t`.
    fn take_board(&mut self, t: f64, e: BoardEvent) {
        self.last_hb = t;
        if let BoardEvent::ArmSwitch(arm) = e {
            self.arm_request = arm;
        }
    }
}
