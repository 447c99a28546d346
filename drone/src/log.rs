//! The flight binary's log: one CSV row per cycle ([`LogRow`], written with the csv crate),
//! built from the core's tick, and the events of a flight for its summary.

use crate::board::Message;
use crate::flight::{Cause, Mode, Note, Tick};

/// The log's columns, in order: [`LogRow`]'s fields.
pub const LOG_COLUMNS: &str = "t,mode,cause,roll,pitch,yaw,z_est,v_z_est,lidar_h,f_l,f_r,beta_l,beta_r,esc_l_us,esc_r_us,servo_l,servo_r,imu_age,lidar_age,hb_age,overrun,compute_us,b_hat_x,b_hat_y,b_hat_z,prearm,x_est,y_est,vx_est,vy_est,x_d,y_d,z_d,e_x,e_y,e_z,pos_phase,fix_age,event";

/// One row of the flight log (CSV with a header, written with the csv crate). The final row
/// (motors stopped at the end) leaves the fields it has no value for empty.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct LogRow {
    /// Time (s).
    pub t: f64,
    /// 0 disarmed, 1 armed, 2 failsafe.
    pub mode: u8,
    /// Failsafe cause (`Cause` as a number), 0 for none.
    pub cause: u8,
    /// Estimated roll (rad).
    pub roll: Option<f64>,
    /// Estimated pitch (rad).
    pub pitch: Option<f64>,
    /// Estimated yaw (rad).
    pub yaw: Option<f64>,
    /// Estimated altitude (m).
    pub z_est: Option<f64>,
    /// Estimated vertical velocity (m/s).
    pub v_z_est: Option<f64>,
    /// Last lidar range (m), -1 before the first.
    pub lidar_h: Option<f64>,
    /// Commanded left thrust (N).
    pub f_l: Option<f64>,
    /// Commanded right thrust (N).
    pub f_r: Option<f64>,
    /// Commanded left tilt (rad).
    pub beta_l: Option<f64>,
    /// Commanded right tilt (rad).
    pub beta_r: Option<f64>,
    /// Left ESC pulse (us).
    pub esc_l_us: u16,
    /// Right ESC pulse (us).
    pub esc_r_us: u16,
    /// Left servo goal (units).
    pub servo_l: Option<u16>,
    /// Right servo goal (units).
    pub servo_r: Option<u16>,
    /// Age of the last IMU sample (s).
    pub imu_age: Option<f64>,
    /// Age of the last valid lidar reading (s).
    pub lidar_age: Option<f64>,
    /// Age of the last heartbeat (s).
    pub hb_age: Option<f64>,
    /// 1 when the cycle missed its deadline.
    pub overrun: Option<u8>,
    /// Compute time of the cycle (us).
    pub compute_us: Option<f64>,
    /// Gyro-bias estimate x (rad/s).
    pub b_hat_x: Option<f64>,
    /// Gyro-bias estimate y (rad/s).
    pub b_hat_y: Option<f64>,
    /// Gyro-bias estimate z (rad/s).
    pub b_hat_z: Option<f64>,
    /// Pre-arm state (0 ready, else the refusal code).
    pub prearm: Option<u8>,
    /// Position estimate x (m, world; position control only).
    pub x_est: Option<f64>,
    /// Position estimate y (m).
    pub y_est: Option<f64>,
    /// Velocity estimate x (m/s).
    pub vx_est: Option<f64>,
    /// Velocity estimate y (m/s).
    pub vy_est: Option<f64>,
    /// Reference position x (m, world), while tracking.
    pub x_d: Option<f64>,
    /// Reference position y (m).
    pub y_d: Option<f64>,
    /// Reference altitude (m).
    pub z_d: Option<f64>,
    /// Position error x (m, estimate less reference).
    pub e_x: Option<f64>,
    /// Position error y (m).
    pub e_y: Option<f64>,
    /// Position error z (m).
    pub e_z: Option<f64>,
    /// Position phase: 0 ground, 1 tracking, 2 failsafe descent, 3 landed by the failsafe,
    /// 4 landed at the mission's end.
    pub pos_phase: Option<u8>,
    /// Age of the last accepted position fix (s).
    pub fix_age: Option<f64>,
    /// Mode changes, calibration and arming notes.
    pub event: String,
}

/// The failsafes and position events of a flight, for its summary.
#[derive(Default)]
pub(crate) struct Track {
    pub failsafes: Vec<(f64, Cause)>,
    pub position_failsafe_at: Option<f64>,
    pub landed_at: Option<f64>,
}

impl Track {
    /// The log's event text of a tick (its note and mode change), printed as well.
    pub fn events(&mut self, tick: &Tick, t: f64) -> String {
        let mut event = String::new();
        if let Some(n) = &tick.note {
            event = n.to_string();
            eprintln!("t = {t:7.3} s: {event}");
            match n {
                // the source's loss, or a thrust shortfall: the same level descent
                Note::PositionLost { .. } | Note::ThrustShortfall { .. } => {
                    self.position_failsafe_at = Some(t)
                }
                // the soft limit's descent: a failsafe, though the motors stay on
                Note::TiltLimit { .. } => self.failsafes.push((t, Cause::TiltLimit)),
                Note::Landed { .. } => self.landed_at = Some(t),
                _ => {}
            }
        }
        if let Some((from, to)) = tick.event {
            let mut e = format!("{from:?} -> {to:?}");
            if let Mode::Failsafe(c) = to {
                self.failsafes.push((t, c));
                e = format!("FAILSAFE: {} (motors stopped)", c.name());
            }
            eprintln!("t = {t:7.3} s: {e}");
            event = if event.is_empty() {
                e
            } else {
                format!("{event}; {e}")
            };
        }
        event
    }
}

impl LogRow {
    /// The row of a tick at `t` that commanded `command`.
    pub fn of_tick(t: f64, tick: &Tick, command: &Message, overrun: bool, compute_us: f64) -> Self {
        let cause = if let Mode::Failsafe(c) = tick.mode {
            c as u8
        } else {
            0
        };
        let (esc, servo) = match *command {
            Message::Actuators { esc_us, servo, .. } => (esc_us, servo),
            _ => ([0; 2], [0; 2]),
        };
        let a = tick.actuators;
        let pos = tick.position;
        let xd = pos.and_then(|p| p.reference);
        let ex = pos.and_then(|p| p.error);
        LogRow {
            t,
            mode: tick.mode.code(),
            cause,
            roll: Some(tick.euler[0]),
            pitch: Some(tick.euler[1]),
            yaw: Some(tick.euler[2]),
            z_est: Some(tick.z),
            v_z_est: Some(tick.v_z),
            lidar_h: Some(tick.lidar_h),
            f_l: Some(a[0]),
            f_r: Some(a[1]),
            beta_l: Some(a[2]),
            beta_r: Some(a[3]),
            esc_l_us: esc[0],
            esc_r_us: esc[1],
            servo_l: Some(servo[0]),
            servo_r: Some(servo[1]),
            imu_age: Some(tick.ages[0]),
            lidar_age: Some(tick.ages[1]),
            hb_age: Some(tick.ages[2]),
            overrun: Some(overrun as u8),
            compute_us: Some((compute_us * 10.0).round() / 10.0),
            b_hat_x: Some(tick.b_hat[0]),
            b_hat_y: Some(tick.b_hat[1]),
            b_hat_z: Some(tick.b_hat[2]),
            prearm: Some(tick.prearm),
            x_est: pos.map(|p| p.xy[0]),
            y_est: pos.map(|p| p.xy[1]),
            vx_est: pos.map(|p| p.v_xy[0]),
            vy_est: pos.map(|p| p.v_xy[1]),
            x_d: xd.map(|x| x[0]),
            y_d: xd.map(|x| x[1]),
            z_d: xd.map(|x| x[2]),
            e_x: ex.map(|e| e[0]),
            e_y: ex.map(|e| e[1]),
            e_z: ex.map(|e| e[2]),
            pos_phase: pos.map(|p| p.phase as u8),
            fix_age: pos.and_then(|p| p.fix_age),
            event: String::new(),
        }
    }
}
