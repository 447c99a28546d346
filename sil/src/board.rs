//! The flight board as the SIL emulates it: status, heartbeat and the pilot's arm switch
//! out at 50 Hz; actuator commands in, the ESC pulses turned back into thrust through the
//! configuration's ESC table and the servo goals into angles (`BoardMap::decode`; the
//! vehicle's servo bus delays them).

use controller::allocation::Actuators;
use controller::flight::board::BoardMap;
use drone::board::Message;
use vehicle::dynamics::Plant;

/// The board's state.
pub(crate) struct BoardSide {
    seq: u32,
    /// The pilot's switch: on?, and when it last moved.
    pilot: (bool, f64),
    /// The pre-arm code the flight program last sent (0: ready).
    prearm: u8,
    pub esc: [u16; 2],
    pub armed: bool,
    pub was_armed: bool,
    /// When the board received motors-off after a fault, once armed.
    pub motors_off_at: Option<f64>,
    servo_goal: [u16; 2],
    map: BoardMap,
}

impl BoardSide {
    /// A board with the motors stopped and the servos at zero tilt.
    pub fn new(map: BoardMap) -> Self {
        Self {
            seq: 0,
            pilot: (false, f64::NEG_INFINITY),
            prearm: 1,
            esc: [map.esc.stop_us(); 2],
            armed: false,
            was_armed: false,
            motors_off_at: None,
            servo_goal: [map.servos.units(0, 0.0), map.servos.units(1, 0.0)],
            map,
        }
    }

    /// The 50 Hz frames at `t`: heartbeat and status, and from `arm_at` on the pilot's
    /// switch. The pilot switches on when the board shows "ready"; after a refusal (still
    /// calibrating, or no arming within 0.5 s) off, and on again once ready. Once the
    /// vehicle has flown the switch stays on (no re-arm after a failsafe).
    pub fn frames(&mut self, t: f64, arm_at: Option<f64>, plant: &Plant) -> Vec<u8> {
        self.seq += 1;
        let mut out = Message::Heartbeat { seq: self.seq }.encode().to_vec();
        let pos = |i: usize, b: f64| self.map.servos.units(i, b);
        let status = Message::Status {
            battery_mv: 22_200,
            servo_pos: [
                pos(0, plant.actuators.beta_l),
                pos(1, plant.actuators.beta_r),
            ],
            servo_err: [0, 0],
            esc_us: self.esc,
        };
        out.extend_from_slice(&status.encode());
        if arm_at.is_some_and(|a| t >= a) {
            let (on, since) = self.pilot;
            if !self.was_armed {
                if on && !self.armed && (self.prearm != 0 || t - since > 0.5) {
                    self.pilot = (false, t);
                } else if !on && self.prearm == 0 && t - since >= 0.1 {
                    self.pilot = (true, t);
                }
            }
            out.extend_from_slice(&Message::ArmSwitch { arm: self.pilot.0 }.encode());
        }
        out
    }

    /// A message from the flight program at `t`; `fault_at` is the first injected fault.
    pub fn receive(&mut self, m: &Message, t: f64, fault_at: Option<f64>) {
        match *m {
            Message::PreArm { status } => self.prearm = status,
            Message::Actuators {
                esc_us,
                servo,
                armed,
            } => {
                self.esc = esc_us;
                self.armed = armed;
                self.servo_goal = servo;
                if armed {
                    self.was_armed = true;
                } else if self.was_armed
                    && self.motors_off_at.is_none()
                    && fault_at.is_some_and(|ft| t >= ft)
                {
                    self.motors_off_at = Some(t);
                }
            }
            _ => {}
        }
    }

    /// The actuator targets: thrust from the ESC pulses while armed, the servo goals as
    /// angles.
    pub fn actuators(&self) -> Actuators {
        self.map.decode(self.esc, self.servo_goal, self.armed)
    }
}
