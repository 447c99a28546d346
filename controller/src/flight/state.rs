//! The flight core's state as numbers, for hosts that save and restore it (an FMU's
//! `fmi2SerializeFMUstate`): [`FlightCore::state`] and the checked [`FlightCore::set_state`].
//! The settings are not part of it (the host rebuilds the core from them first), nor the
//! notes not yet reported by a tick (log lines only).

use super::flow::{FlowRateMeter, FlowStuckDetector, FlowWindow, OpticalFlow, Rangefinder};
use super::inbox::{Inbox, BOARD_CAP, FLOW_CAP, IMU_CAP, LIDAR_CAP};
use super::position::{Applied, Shortfall};
use super::types::{Cause, Mode, PositionCounters, PositionPhase};
use super::{BoardEvent, FlightCore, FlowMessage, ImuReading};
use crate::estimation::lidar::LidarInvalid;
use crate::estimation::position::{PositionFilter, POSITION_STATE_LEN, STATE_TIME_SLACK_S};
use crate::estimation::state::{StateEstimator, STATE_LEN};
use crate::flat::{Shaper, SHAPER_STATE_LEN};
use crate::position::{FailsafeState, HoverThrustEstimator};
use crate::so3::Vec3;

/// Numbers of the position block of [`CORE_STATE_LEN`].
const POSITION_LEN: usize = POSITION_STATE_LEN
    + 3 // the law's integral
    + 4 // the failsafe
    + 5 // the take-off
    + 1 // the phase
    + 1 // the quality gate
    + 8 // the stuck-flow detector
    + 4 // the pending flow frame
    + 3 // the gyro sum
    + 1 // its count
    + 2 // the last frame
    + 4 // the flow-rate window
    + 2 // its complete rate
    + 8 // the counters
    + 4 // the linear acceleration (E7)
    + 4 // the last fresh velocity (E7)
    + 3 // the hover-thrust estimate
    + 7 // the last applied command
    + 4 // the thrust shortfall
    + SHAPER_STATE_LEN;
/// Numbers before the position block.
const HEAD_LEN: usize = 1 + STATE_LEN + 4 + 3 + 2 + 2 + 2 + 1 + 2 + 1 + 4 + 2;
/// Where the position block starts in [`FlightCore::state`]: the position filter's
/// state ([`POSITION_STATE_LEN`] numbers), the law's integral (3), the failsafe (kind 0
/// tracking, 1 descending, 2 landed, then `t0, z0, psi` or `t`), then the take-off,
/// phase, flow bookkeeping and counters.
pub const CORE_POSITION_AT: usize = HEAD_LEN;
/// The altitudes a failsafe descent may start from (m): the lidar's range, and a little
/// below the ground for an estimate's noise.
const DESCENT_FROM_M: (f64, f64) = (-1.0, 12.0);
/// Numbers of the inbox block: the last tick, the auto-arm switch, the drop count, then
/// each queue's length and its readings (IMU 9 numbers each, lidar and board 2, flow 4,
/// the motion capture's newest pose 4).
const INBOX_LEN: usize = 2
    + 1
    + 1
    + (1 + IMU_CAP * 9)
    + (1 + LIDAR_CAP * 2)
    + (1 + FLOW_CAP * 4)
    + 4
    + (1 + BOARD_CAP * 2);
/// Where the inbox block starts in [`FlightCore::state`] (after the position block, whether
/// or not it is used): the last tick (flag, time), the auto-arm switch, the drop count, then
/// what waits for the next tick, each queue as its length and its readings.
pub const CORE_INBOX_AT: usize = HEAD_LEN + POSITION_LEN;
const INBOX_AT: usize = CORE_INBOX_AT;
/// Length of [`FlightCore::state`].
pub const CORE_STATE_LEN: usize = HEAD_LEN + POSITION_LEN + INBOX_LEN;

struct Writer<'a> {
    out: &'a mut [f64; CORE_STATE_LEN],
    at: usize,
}

impl Writer<'_> {
    fn put(&mut self, x: f64) {
        self.out[self.at] = x;
        self.at += 1;
    }
    fn all(&mut self, xs: &[f64]) {
        for &x in xs {
            self.put(x);
        }
    }
    fn opt(&mut self, o: Option<f64>) {
        self.put(o.is_some() as u8 as f64);
        self.put(o.unwrap_or(0.0));
    }
    fn opt3(&mut self, o: Option<Vec3>) {
        self.put(o.is_some() as u8 as f64);
        self.all(o.unwrap_or_default().as_slice());
    }
}

struct Reader<'a> {
    d: &'a [f64; CORE_STATE_LEN],
    at: usize,
}

type Check<T> = Result<T, &'static str>;

impl Reader<'_> {
    fn take(&mut self) -> f64 {
        self.at += 1;
        self.d[self.at - 1]
    }
    fn finite(&mut self) -> Check<f64> {
        let x = self.take();
        x.is_finite()
            .then_some(x)
            .ok_or("flight core state: a value is not finite")
    }
    /// A time that may be `-inf` (never).
    fn time(&mut self) -> Check<f64> {
        let x = self.take();
        (x.is_finite() || x == f64::NEG_INFINITY)
            .then_some(x)
            .ok_or("flight core state: a time is not finite")
    }
    fn flag(&mut self) -> Check<bool> {
        match self.take() {
            0.0 => Ok(false),
            1.0 => Ok(true),
            _ => Err("flight core state: a flag is not 0 or 1"),
        }
    }
    fn count(&mut self, max: f64) -> Check<f64> {
        let x = self.take();
        (x >= 0.0 && x <= max && libm::trunc(x) == x)
            .then_some(x)
            .ok_or("flight core state: a count is not a whole number in range")
    }
    fn opt(&mut self) -> Check<Option<f64>> {
        let some = self.flag()?;
        let x = self.finite()?;
        Ok(some.then_some(x))
    }
    fn vec3(&mut self) -> Check<Vec3> {
        Ok(Vec3::new(self.finite()?, self.finite()?, self.finite()?))
    }
    /// Three numbers as they are (a staged reading, checked when it is taken).
    fn raw3(&mut self) -> Vec3 {
        Vec3::new(self.take(), self.take(), self.take())
    }
    fn opt3(&mut self) -> Check<Option<Vec3>> {
        let some = self.flag()?;
        let v = self.vec3()?;
        Ok(some.then_some(v))
    }
    fn slice<const N: usize>(&mut self) -> &[f64; N] {
        let s = self.d[self.at..self.at + N]
            .try_into()
            .expect("fixed length");
        self.at += N;
        s
    }
}

fn mode_code(m: Mode) -> (f64, f64) {
    match m {
        Mode::Disarmed => (0.0, 0.0),
        Mode::Armed => (1.0, 0.0),
        Mode::Failsafe(c) => (2.0, c as u8 as f64),
        Mode::Landed => (3.0, 0.0),
    }
}

fn mode_of(code: f64, cause: f64) -> Check<Mode> {
    let cause = match cause {
        1.0 => Cause::ImuStale,
        2.0 => Cause::LidarStale,
        3.0 => Cause::HeartbeatLost,
        4.0 => Cause::TiltLimit,
        5.0 => Cause::NonFiniteEstimate,
        6.0 => Cause::Signal,
        _ => Cause::NonFiniteEstimate,
    };
    Ok(match code {
        0.0 => Mode::Disarmed,
        1.0 => Mode::Armed,
        2.0 => Mode::Failsafe(cause),
        3.0 => Mode::Landed,
        _ => return Err("flight core state: unknown mode"),
    })
}

/// A failsafe's state as numbers: kind (0 tracking, 1 descending, 2 landed), then
/// `t0, z0, psi` or `t`.
fn failsafe_parts(s: FailsafeState) -> [f64; 4] {
    match s {
        FailsafeState::Tracking => [0.0; 4],
        FailsafeState::Descending { t0, z0, psi } => [1.0, t0, z0, psi],
        FailsafeState::Landed { t } => [2.0, t, 0.0, 0.0],
    }
}

/// [`failsafe_parts`] back, checked: a known kind, not later than the state's clock, a
/// descent from within the lidar's range.
fn failsafe_of(
    [kind, a, b, c]: [f64; 4],
    not_later: &impl Fn(f64) -> bool,
) -> Check<FailsafeState> {
    if (kind == 1.0 || kind == 2.0) && !not_later(a) {
        return Err("flight core state: the failsafe started later than the state's clock");
    }
    if kind == 1.0 && !(DESCENT_FROM_M.0..=DESCENT_FROM_M.1).contains(&b) {
        return Err("flight core state: the failsafe descends from beyond the lidar's 12 m");
    }
    Ok(match kind {
        0.0 => FailsafeState::Tracking,
        1.0 => FailsafeState::Descending {
            t0: a,
            z0: b,
            psi: c,
        },
        2.0 => FailsafeState::Landed { t: a },
        _ => return Err("flight core state: unknown failsafe state"),
    })
}

fn phase_of(x: f64) -> Check<PositionPhase> {
    Ok(match x {
        0.0 => PositionPhase::Ground,
        1.0 => PositionPhase::Tracking,
        2.0 => PositionPhase::Descending,
        3.0 => PositionPhase::FailsafeLanded,
        4.0 => PositionPhase::MissionLanded,
        _ => return Err("flight core state: unknown position phase"),
    })
}

impl FlightCore {
    /// The state as numbers: [`FlightCore::set_state`] on a core built from the same
    /// settings continues bit for bit.
    pub fn state(&self) -> [f64; CORE_STATE_LEN] {
        let mut out = [0.0; CORE_STATE_LEN];
        let mut w = Writer {
            out: &mut out,
            at: 0,
        };
        w.put(self.position.is_some() as u8 as f64);
        w.all(&self.est.state());
        w.opt3(self.est.linear_acceleration());
        w.all(&[self.last_imu, self.last_lidar, self.last_hb]);
        w.opt(self.lidar_h);
        let (code, cause) = mode_code(self.mode);
        w.all(&[code, cause]);
        w.all(&[
            self.arm_request as u8 as f64,
            self.refused_request as u8 as f64,
        ]);
        w.put(self.psi_hold);
        w.opt(self.t_arm);
        w.put(self.lidar_invalid as f64);
        w.all(&failsafe_parts(self.tilt.fs.state()));
        w.opt(self.tilt.over_since);
        if let Some(pc) = &self.position {
            w.all(&pc.pf.state());
            w.all(pc.law.integral().as_slice());
            w.all(&failsafe_parts(pc.fs.state()));
            let (t0, xy, psi) = pc.takeoff.unwrap_or_default();
            w.all(&[pc.takeoff.is_some() as u8 as f64, t0, xy[0], xy[1], psi]);
            w.put(pc.phase as u8 as f64);
            w.put(pc.gate.is_valid() as u8 as f64);
            w.all(&pc.stuck.parts());
            let f = pc.pending_flow.unwrap_or(OpticalFlow {
                quality: 0,
                motion_x: 0,
                motion_y: 0,
            });
            w.all(&[
                pc.pending_flow.is_some() as u8 as f64,
                f.quality as f64,
                f.motion_x as f64,
                f.motion_y as f64,
            ]);
            w.all(pc.gyro_sum.as_slice());
            w.put(pc.gyro_n as f64);
            w.opt(pc.last_frame);
            let (window, complete) = pc.flow_rate.parts();
            let win = window.unwrap_or(FlowWindow {
                first: 0.0,
                last: 0.0,
                frames: 0,
            });
            w.all(&[
                window.is_some() as u8 as f64,
                win.first,
                win.last,
                win.frames as f64,
            ]);
            w.opt(complete);
            let c = pc.counters;
            for n in [
                c.flow_frames,
                c.flow_low_quality,
                c.range_invalid,
                c.range_implausible,
                c.flow_stuck,
                c.mocap_invalid,
                c.fixes,
                c.fixes_rejected,
            ] {
                w.put(n as f64);
            }
            w.opt3(pc.linear_acc);
            let (tv, v) = pc.last_v.unwrap_or((0.0, [0.0; 2]));
            w.all(&[pc.last_v.is_some() as u8 as f64, tv, v[0], v[1]]);
            w.all(&pc.hover.parts());
            w.put(pc.hover_started as u8 as f64);
            let a = pc.applied.unwrap_or(Applied {
                t: 0.0,
                v_z: 0.0,
                z: 0.0,
                f_up: 0.0,
                f_body: [0.0; 2],
            });
            w.put(pc.applied.is_some() as u8 as f64);
            w.all(&[a.t, a.v_z, a.z, a.f_up, a.f_body[0], a.f_body[1]]);
            let sf = pc.shortfall.unwrap_or(Shortfall {
                since: 0.0,
                demand_n: 0.0,
                cap_n: 0.0,
            });
            w.put(pc.shortfall.is_some() as u8 as f64);
            w.all(&[sf.since, sf.demand_n, sf.cap_n]);
            w.all(&pc.shaper.parts());
        }
        w.at = INBOX_AT;
        w.opt(self.last_tick);
        w.put(self.auto_arm as u8 as f64);
        write_inbox(&mut w, &self.inbox);
        out
    }

    /// Restores what [`FlightCore::state`] returned, after checking every number: finite
    /// (times may be `-inf`: never), flags 0 or 1, counts whole, codes known, the estimator's
    /// and the position filter's states valid, the integral within its clamp. On an error
    /// nothing changes.
    pub fn set_state(&mut self, d: &[f64; CORE_STATE_LEN]) -> Result<(), &'static str> {
        let mut next = self.clone();
        next.load(d)?;
        *self = next;
        Ok(())
    }

    fn load(&mut self, d: &[f64; CORE_STATE_LEN]) -> Check<()> {
        let mut r = Reader { d, at: 0 };
        if r.flag()? != self.position.is_some() {
            return Err("flight core state: position control differs from this core's");
        }
        let est: &[f64; STATE_LEN] = r.slice();
        StateEstimator::validate_state(est)?;
        self.est.set_state(est);
        let lin = r.opt3()?;
        self.est.set_linear_acceleration(lin);
        self.last_imu = r.time()?;
        self.last_lidar = r.time()?;
        self.last_hb = r.time()?;
        self.lidar_h = r.opt()?;
        let (code, cause) = (r.take(), r.take());
        self.mode = mode_of(code, cause)?;
        self.arm_request = r.flag()?;
        self.refused_request = r.flag()?;
        self.psi_hold = r.finite()?;
        self.t_arm = r.opt()?;
        self.lidar_invalid = r.count(1e15)? as u64;
        let tilt_fs = [r.take(), r.finite()?, r.finite()?, r.finite()?];
        // (restored below, once the state's clock is known)
        let over_since = r.opt()?;
        self.notes = [None; 2];
        let mut ri = Reader { d, at: INBOX_AT };
        self.last_tick = ri.opt()?;
        self.auto_arm = ri.flag()?;
        self.inbox = read_inbox(&mut ri)?;
        // the clock the state was saved at: its newest sensor time or tick; nothing in it
        // is later
        let now = self
            .last_imu
            .max(self.last_lidar)
            .max(self.last_hb)
            .max(self.last_tick.unwrap_or(f64::NEG_INFINITY));
        let not_later = |t: f64| t <= now + STATE_TIME_SLACK_S;
        if self.t_arm.is_some_and(|t| !not_later(t)) {
            return Err("flight core state: the arming time is later than the state's clock");
        }
        self.tilt.fs.restore(failsafe_of(tilt_fs, &not_later)?)?;
        if over_since.is_some_and(|t| !not_later(t)) {
            return Err("flight core state: the tilt excursion is later than the state's clock");
        }
        self.tilt.over_since = over_since;
        let Some(pc) = self.position.as_mut() else {
            return Ok(());
        };
        let pf: &[f64; POSITION_STATE_LEN] = r.slice();
        // the position filter's clock and last fix (see `PositionFilter::state`)
        if (pf[24] == 1.0 && !not_later(pf[25])) || (pf[26] == 1.0 && !not_later(pf[27])) {
            return Err("flight core state: a position fix is later than the state's clock");
        }
        PositionFilter::validate_state(pf)?;
        pc.pf.set_state(pf)?;
        let integral = r.vec3()?;
        pc.law
            .set_integral(integral)
            .map_err(|_| "flight core state: the position integral is beyond its clamp")?;
        let fs = failsafe_of(
            [r.take(), r.finite()?, r.finite()?, r.finite()?],
            &not_later,
        )?;
        pc.fs.restore(fs)?;
        let has_takeoff = r.flag()?;
        let takeoff = (r.finite()?, [r.finite()?, r.finite()?], r.finite()?);
        if has_takeoff && !not_later(takeoff.0) {
            return Err("flight core state: the take-off is later than the state's clock");
        }
        pc.takeoff = has_takeoff.then_some(takeoff);
        pc.phase = phase_of(r.take())?;
        pc.gate.set_valid(r.flag()?);
        pc.stuck = FlowStuckDetector::from_parts(r.slice::<8>())
            .ok_or("flight core state: the flow module's stuck detector is not valid")?;
        let has_flow = r.flag()?;
        let quality = r.count(255.0)? as u8;
        let (mx, my) = (r.finite()?, r.finite()?);
        let whole = |x: f64| libm::trunc(x) == x && x.abs() <= i32::MAX as f64;
        if !(whole(mx) && whole(my)) {
            return Err("flight core state: flow motion counts are not whole numbers");
        }
        pc.pending_flow = has_flow.then_some(OpticalFlow {
            quality,
            motion_x: mx as i32,
            motion_y: my as i32,
        });
        pc.gyro_sum = r.vec3()?;
        pc.gyro_n = r.count(u32::MAX as f64)? as u32;
        pc.last_frame = r.opt()?;
        let has_window = r.flag()?;
        let window = FlowWindow {
            first: r.finite()?,
            last: r.finite()?,
            frames: r.count(u32::MAX as f64)? as u32,
        };
        let complete = r.opt()?;
        pc.flow_rate = FlowRateMeter::from_parts(has_window.then_some(window), complete);
        let mut n = [0u64; 8];
        for x in n.iter_mut() {
            *x = r.count(1e15)? as u64;
        }
        pc.counters = PositionCounters {
            flow_frames: n[0],
            flow_low_quality: n[1],
            range_invalid: n[2],
            range_implausible: n[3],
            flow_stuck: n[4],
            mocap_invalid: n[5],
            fixes: n[6],
            fixes_rejected: n[7],
        };
        pc.linear_acc = r.opt3()?;
        let has_v = r.flag()?;
        let last_v = (r.finite()?, [r.finite()?, r.finite()?]);
        if has_v && !not_later(last_v.0) {
            return Err("flight core state: the last velocity is later than the state's clock");
        }
        pc.last_v = has_v.then_some(last_v);
        pc.hover = HoverThrustEstimator::from_parts([r.finite()?, r.finite()?])
            .ok_or("flight core state: the hover thrust estimate is out of its range")?;
        pc.hover_started = r.flag()?;
        let has_applied = r.flag()?;
        let a = Applied {
            t: r.finite()?,
            v_z: r.finite()?,
            z: r.finite()?,
            f_up: r.finite()?,
            f_body: [r.finite()?, r.finite()?],
        };
        if has_applied && !not_later(a.t) {
            return Err(
                "flight core state: the last applied command is later than the state's clock",
            );
        }
        pc.applied = has_applied.then_some(a);
        let has_shortfall = r.flag()?;
        let sf = Shortfall {
            since: r.finite()?,
            demand_n: r.finite()?,
            cap_n: r.finite()?,
        };
        if has_shortfall && !not_later(sf.since) {
            return Err("flight core state: the thrust shortfall is later than the state's clock");
        }
        pc.shortfall = has_shortfall.then_some(sf);
        pc.shaper = Shaper::from_parts(r.slice::<SHAPER_STATE_LEN>())
            .ok_or("flight core state: the setpoint shaper's state is not valid")?;
        Ok(())
    }
}

fn lidar_code(r: &Result<f64, LidarInvalid>) -> [f64; 2] {
    match *r {
        Ok(h) => [0.0, h],
        Err(LidarInvalid::WeakSignal) => [1.0, 0.0],
        Err(LidarInvalid::StrengthSaturated) => [2.0, 0.0],
        Err(LidarInvalid::AmbientSaturated) => [3.0, 0.0],
        Err(LidarInvalid::OutOfRange(cm)) => [4.0, cm as f64],
    }
}

fn write_inbox(w: &mut Writer<'_>, b: &Inbox) {
    w.put(b.dropped as f64);
    w.put(b.imu.as_slice().len() as f64);
    for s in b.imu.as_slice() {
        w.all(s.acc.as_slice());
        w.all(s.gyro.as_slice());
        w.all(s.mag.as_slice());
    }
    w.at += (IMU_CAP - b.imu.as_slice().len()) * 9;
    w.put(b.lidar.as_slice().len() as f64);
    for r in b.lidar.as_slice() {
        w.all(&lidar_code(r));
    }
    w.at += (LIDAR_CAP - b.lidar.as_slice().len()) * 2;
    w.put(b.flow.as_slice().len() as f64);
    for m in b.flow.as_slice() {
        w.all(&match *m {
            FlowMessage::Rangefinder(r) => [0.0, r.quality as f64, r.distance_mm as f64, 0.0],
            FlowMessage::OpticalFlow(f) => {
                [1.0, f.quality as f64, f.motion_x as f64, f.motion_y as f64]
            }
        });
    }
    w.at += (FLOW_CAP - b.flow.as_slice().len()) * 4;
    w.opt3(b.mocap);
    w.put(b.board.as_slice().len() as f64);
    for e in b.board.as_slice() {
        w.all(&match *e {
            BoardEvent::Heartbeat => [0.0, 0.0],
            BoardEvent::ArmSwitch(on) => [1.0, on as u8 as f64],
        });
    }
}

fn read_inbox(r: &mut Reader<'_>) -> Check<Inbox> {
    let mut b = Inbox {
        dropped: r.count(1e15)? as u64,
        ..Default::default()
    };
    let n = r.count(IMU_CAP as f64)? as usize;
    // staged readings are checked when a tick takes them, as they would have been: a
    // non-finite one is kept as it is (and rejected or counted then)
    for _ in 0..n {
        let (acc, gyro, mag) = (r.raw3(), r.raw3(), r.raw3());
        b.imu.push(ImuReading { acc, gyro, mag });
    }
    r.at += (IMU_CAP - n) * 9;
    let n = r.count(LIDAR_CAP as f64)? as usize;
    for _ in 0..n {
        let (kind, x) = (r.take(), r.take());
        b.lidar.push(match kind {
            0.0 => Ok(x),
            1.0 => Err(LidarInvalid::WeakSignal),
            2.0 => Err(LidarInvalid::StrengthSaturated),
            3.0 => Err(LidarInvalid::AmbientSaturated),
            4.0 if x >= 0.0 && x <= u16::MAX as f64 && libm::trunc(x) == x => {
                Err(LidarInvalid::OutOfRange(x as u16))
            }
            _ => return Err("flight core state: a waiting lidar reading is not one"),
        });
    }
    r.at += (LIDAR_CAP - n) * 2;
    let n = r.count(FLOW_CAP as f64)? as usize;
    let whole = |x: f64| libm::trunc(x) == x && x.abs() <= i32::MAX as f64;
    for _ in 0..n {
        let kind = r.take();
        let quality = r.count(255.0)? as u8;
        let (a, c) = (r.finite()?, r.finite()?);
        if !(whole(a) && whole(c)) {
            return Err("flight core state: a waiting flow reading is not whole counts");
        }
        b.flow.push(match kind {
            0.0 => FlowMessage::Rangefinder(Rangefinder {
                quality,
                distance_mm: a as i32,
            }),
            1.0 => FlowMessage::OpticalFlow(OpticalFlow {
                quality,
                motion_x: a as i32,
                motion_y: c as i32,
            }),
            _ => return Err("flight core state: a waiting flow reading is of no known kind"),
        });
    }
    r.at += (FLOW_CAP - n) * 4;
    b.mocap = match r.flag()? {
        true => Some(r.raw3()),
        false => {
            r.at += 3;
            None
        }
    };
    let n = r.count(BOARD_CAP as f64)? as usize;
    for _ in 0..n {
        let (kind, on) = (r.take(), r.flag()?);
        b.board.push(match kind {
            0.0 => BoardEvent::Heartbeat,
            1.0 => BoardEvent::ArmSwitch(on),
            _ => return Err("flight core state: a waiting board event is of no known kind"),
        });
    }
    Ok(b)
}
