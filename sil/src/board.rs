//! The flight board in the SIL: the board's firmware core (`flight_board`, the code the
//! board runs) on simulated peripherals through the same embedded-hal and embedded-io
//! traits. The flight program's bytes go into its UART; its ESC duty cycles become pulses and,
//! through the configuration's ESC table, thrust; its SYNC WRITEs on the servo bus are read
//! by the servos' side into goals (the vehicle's servo bus delays them); its reports go to
//! the flight program. The pilot's RC arm switch is simulated here: the pilot switches on
//! when the board shows "ready".

use controller::allocation::Actuators;
use controller::flight::board::BoardMap;
use embedded_hal::digital::{ErrorType as PinError, InputPin};
use embedded_hal::pwm::{ErrorType as PwmError, SetDutyCycle};
use embedded_io::{ErrorType, Read, ReadReady, Write};
use flight_board::hal::{Hardware, Sense, Watchdog};
use flight_board::{Board, Limits, LimitsError, Motors};
use links::dynamixel::Dynamixel;
use std::collections::VecDeque;
use std::convert::Infallible;
use vehicle::dynamics::Plant;

/// The ESC PWM period (us) and its resolution: one step per microsecond.
const PWM_PERIOD_US: u16 = 20_000;

/// An ESC's PWM channel.
#[derive(Default)]
pub(crate) struct Pwm(u16);

impl PwmError for Pwm {
    type Error = Infallible;
}

impl SetDutyCycle for Pwm {
    fn max_duty_cycle(&self) -> u16 {
        PWM_PERIOD_US
    }
    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Infallible> {
        self.0 = duty;
        Ok(())
    }
}

/// The RC receiver's arm-switch line.
pub(crate) struct Switch(bool);

impl PinError for Switch {
    type Error = Infallible;
}

impl InputPin for Switch {
    fn is_high(&mut self) -> Result<bool, Infallible> {
        Ok(self.0)
    }
    fn is_low(&mut self) -> Result<bool, Infallible> {
        Ok(!self.0)
    }
}

/// A byte pipe: the UART to the flight program (`rx` from it, `tx` to it) or the servo bus.
#[derive(Default)]
pub(crate) struct Pipe {
    rx: VecDeque<u8>,
    tx: Vec<u8>,
}

impl ErrorType for Pipe {
    type Error = Infallible;
}

impl Read for Pipe {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Infallible> {
        let n = buf.len().min(self.rx.len());
        for (b, v) in buf.iter_mut().zip(self.rx.drain(..n)) {
            *b = v;
        }
        Ok(n)
    }
}

impl ReadReady for Pipe {
    fn read_ready(&mut self) -> Result<bool, Infallible> {
        Ok(!self.rx.is_empty())
    }
}

impl Write for Pipe {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Infallible> {
        self.tx.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Infallible> {
        Ok(())
    }
}

/// The watchdog: counts its feeds.
#[derive(Default)]
pub(crate) struct Dog(u64);

impl Watchdog for Dog {
    fn feed(&mut self) {
        self.0 += 1;
    }
}

/// The board's sensing: a charged 6S battery, the servos' positions from the plant.
#[derive(Default)]
pub(crate) struct Meter {
    servo_pos: [u16; 2],
}

impl Sense for Meter {
    fn battery_mv(&mut self) -> u16 {
        22_200
    }
    fn servos(&mut self) -> ([u16; 2], [u8; 2]) {
        (self.servo_pos, [0, 0])
    }
}

type Peripherals = Hardware<Pwm, Pwm, Switch, Pipe, Pipe, Dog, Meter>;

/// The board and what surrounds it.
pub(crate) struct BoardSide {
    core: Board,
    hw: Peripherals,
    /// The servos' side of the bus.
    servo_rx: links::Scanner<Dynamixel, { 2 * links::dynamixel::MAX_FRAME }>,
    servo_goal: [u16; 2],
    /// The pilot's switch: on?, and when it last moved.
    pilot: (bool, f64),
    /// The motors have run.
    pub was_armed: bool,
    /// When the motors stopped after a fault, once they had run.
    pub motors_off_at: Option<f64>,
    map: BoardMap,
}

/// The board's limits for a vehicle: its ESC table's stop and top pulses, the servos'
/// whole range, and an RC arm switch unless the flight program arms itself.
pub(crate) fn limits(map: &BoardMap, arm_switch: bool) -> Limits {
    let top = map.esc.table().last().map_or(2000.0, |r| r[1]);
    Limits {
        esc_stop_us: map.esc.stop_us(),
        esc_max_us: top.round() as u16,
        arm_switch,
        ..Limits::default()
    }
}

impl BoardSide {
    /// A board with the motors stopped and the servos at zero tilt; `arm_switch`: a pilot
    /// with an RC arm switch (off: the flight program arms itself).
    pub fn new(map: BoardMap, arm_switch: bool) -> Result<Self, LimitsError> {
        let core = Board::new(limits(&map, arm_switch))?;
        Ok(Self {
            core,
            hw: Hardware {
                esc_l: Pwm::default(),
                esc_r: Pwm::default(),
                arm: Switch(false),
                uart: Pipe::default(),
                servos: Pipe::default(),
                watchdog: Dog::default(),
                sense: Meter::default(),
                pwm_period_us: PWM_PERIOD_US as u32,
            },
            servo_rx: links::Scanner::default(),
            servo_goal: [map.servos.units(0, 0.0), map.servos.units(1, 0.0)],
            pilot: (false, f64::NEG_INFINITY),
            was_armed: false,
            motors_off_at: None,
            map,
        })
    }

    /// The board's pass at `t` before the flight program's command of this step: the pilot
    /// moves the switch (from `arm_at` on: on when the board shows "ready"; after a refusal,
    /// still calibrating or no arming within 0.5 s, off and on again once ready; once the
    /// vehicle has flown it stays on), the board runs, and its reports are returned.
    pub fn before_command(&mut self, t: f64, arm_at: Option<f64>, plant: &Plant) -> Vec<u8> {
        if arm_at.is_some_and(|a| t >= a) && !self.was_armed {
            let (on, since) = self.pilot;
            let armed = self.core.last_command().is_some_and(|c| c.armed);
            let prearm = self.core.prearm();
            if on && !armed && (prearm != 0 || t - since > 0.5) {
                self.pilot = (false, t);
            } else if !on && prearm == 0 && t - since >= 0.1 {
                self.pilot = (true, t);
            }
        }
        self.hw.sense.servo_pos = [
            self.map.servos.units(0, plant.actuators.beta_l),
            self.map.servos.units(1, plant.actuators.beta_r),
        ];
        self.poll(t, None);
        std::mem::take(&mut self.hw.uart.tx)
    }

    /// The flight program's bytes that arrived by `t`, and the board's pass on them;
    /// `fault_at` is the first injected fault. Returns any report the pass made.
    pub fn after_command(&mut self, t: f64, bytes: &[u8], fault_at: Option<f64>) -> Vec<u8> {
        self.hw.uart.rx.extend(bytes);
        self.poll(t, fault_at);
        std::mem::take(&mut self.hw.uart.tx)
    }

    fn poll(&mut self, t: f64, fault_at: Option<f64>) {
        self.hw.arm.0 = self.pilot.0;
        let now_us = (t * 1e6).round() as u64;
        // every byte of the pipe in this pass (the firmware takes a bounded chunk per pass
        // and loops far faster than the 5 ms step)
        while !self.hw.uart.rx.is_empty() {
            self.hw.poll(&mut self.core, now_us);
        }
        self.hw.poll(&mut self.core, now_us);
        let running = self.core.motors() == Motors::Running;
        self.was_armed |= running;
        if self.was_armed
            && !running
            && self.motors_off_at.is_none()
            && fault_at.is_some_and(|ft| t >= ft)
        {
            self.motors_off_at = Some(t);
        }
        let bus = std::mem::take(&mut self.hw.servos.tx);
        let ids = self.core.limits().servo_ids;
        let goal = &mut self.servo_goal;
        self.servo_rx.feed_frames(&bus, |p| {
            // SYNC WRITE to the goal position: (ID, lo, hi) per servo
            if p.code == flight_board::SYNC_WRITE
                && p.params.len() >= 2
                && p.params[0] == flight_board::GOAL_POSITION
                && p.params[1] == 2
            {
                for e in p.params[2..].chunks_exact(3) {
                    if let Some(i) = ids.iter().position(|id| *id == e[0]) {
                        goal[i] = u16::from_le_bytes([e[1], e[2]]);
                    }
                }
            }
        });
    }

    /// The ESC pulses being output (us).
    pub fn esc_us(&self) -> [u16; 2] {
        [self.hw.esc_l.0, self.hw.esc_r.0]
    }

    /// Whether the motors run.
    pub fn running(&self) -> bool {
        self.core.motors() == Motors::Running
    }

    /// The time of the flight program's last valid command (s).
    pub fn last_command_at(&self) -> Option<f64> {
        self.core.last_command().map(|c| c.t_us as f64 * 1e-6)
    }

    /// The board's motors state.
    pub fn motors(&self) -> Motors {
        self.core.motors()
    }

    /// The actuator targets: thrust from the ESC pulses while they run, the servo goals as
    /// angles.
    pub fn actuators(&self) -> Actuators {
        self.map
            .decode(self.esc_us(), self.servo_goal, self.running())
    }
}
