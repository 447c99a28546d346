//! The board's hardware through embedded-hal 1.0 and embedded-io: two PWM channels for the
//! ESCs, a digital input for the RC arm switch, the Pi's UART, the AX-12A bus, a watchdog
//! and the board's sensing. [`Hardware::poll`] is one pass of the firmware's main loop.
//!
//! embedded-hal 1.0 has no watchdog trait (0.2's was dropped), so [`Watchdog`] is this
//! crate's; the battery and servo read-back are [`Sense`], since how a board measures them
//! (an ADC, a READ_DATA on the servo bus) is its own.

use crate::{Board, Inputs, Outputs, REPORT_MAX};
use embedded_hal::digital::InputPin;
use embedded_hal::pwm::SetDutyCycle;
use embedded_io::{Read, ReadReady, Write};

/// The most bytes taken from the Pi's UART in one [`Hardware::poll`] (the loop stays
/// bounded whatever arrives; the rest waits for the next pass).
pub const RX_PER_POLL: usize = 256;

/// A watchdog the loop feeds while it is healthy; a loop that stops feeding it is reset by
/// the hardware, and a reset MCU outputs no ESC pulse (the ESCs stop).
pub trait Watchdog {
    /// Restarts the watchdog's countdown.
    fn feed(&mut self);
}

/// What the board measures for its status report.
pub trait Sense {
    /// The battery voltage (mV).
    fn battery_mv(&mut self) -> u16;
    /// The servos' present positions (units) and Dynamixel error bytes, as last read.
    fn servos(&mut self) -> ([u16; 2], [u8; 2]);
}

/// Which part of the hardware failed in a [`Hardware::poll`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Fault {
    /// Setting an ESC's duty cycle failed (0 left, 1 right): the watchdog is not fed.
    Esc(usize),
    /// Reading the arm switch failed: taken as off.
    ArmSwitch,
    /// Reading or writing the Pi's UART failed.
    Uart,
    /// Writing the servo bus failed.
    ServoBus,
}

/// The board's peripherals.
pub struct Hardware<L, R, A, U, S, W, N> {
    /// The left ESC's PWM channel.
    pub esc_l: L,
    /// The right ESC's PWM channel.
    pub esc_r: R,
    /// The RC arm switch (high: on).
    pub arm: A,
    /// The UART to the Pi.
    pub uart: U,
    /// The AX-12A bus (half duplex, transmit side).
    pub servos: S,
    /// The watchdog.
    pub watchdog: W,
    /// The board's sensing.
    pub sense: N,
    /// The PWM period (us): a pulse of `p` us is a duty of `p / period` (50 Hz: 20,000).
    pub pwm_period_us: u32,
}

/// The duty cycle of a pulse of `pulse_us` in a period of `period_us`, out of `max`, rounded
/// to the nearest step (and no more than `max`).
pub fn duty(pulse_us: u16, period_us: u32, max: u16) -> u16 {
    let d = (pulse_us as u64 * max as u64 + period_us as u64 / 2) / period_us.max(1) as u64;
    d.min(max as u64) as u16
}

impl<L, R, A, U, S, W, N> Hardware<L, R, A, U, S, W, N>
where
    L: SetDutyCycle,
    R: SetDutyCycle,
    A: InputPin,
    U: Read + ReadReady + Write,
    S: Write,
    W: Watchdog,
    N: Sense,
{
    /// One pass at `now_us`: the Pi's bytes in (at most [`RX_PER_POLL`]), the inputs read,
    /// the board ticked, the ESC duties set, the servo goals and the report written, the
    /// watchdog fed if the ESCs were set and the clock ran forward. Returns the board's
    /// outputs and the first fault of the pass (the pass goes on past a fault: the ESCs
    /// are set whatever else failed).
    pub fn poll(&mut self, board: &mut Board, now_us: u64) -> (Outputs, Option<Fault>) {
        let mut fault = None;
        let mut buf = [0u8; RX_PER_POLL];
        match self.uart.read_ready() {
            Ok(true) => match self.uart.read(&mut buf) {
                Ok(n) => board.receive(now_us, &buf[..n.min(RX_PER_POLL)]),
                Err(_) => fault = Some(Fault::Uart),
            },
            Ok(false) => {}
            Err(_) => fault = Some(Fault::Uart),
        }
        let arm_switch = match self.arm.is_high() {
            Ok(on) => on,
            Err(_) => {
                fault.get_or_insert(Fault::ArmSwitch);
                false
            }
        };
        let (servo_pos, servo_err) = self.sense.servos();
        let inputs = Inputs {
            arm_switch,
            battery_mv: self.sense.battery_mv(),
            servo_pos,
            servo_err,
        };
        let out = board.tick(now_us, inputs);
        let esc_ok = self.set_escs(out.esc_us);
        if let Some(i) = esc_ok.iter().position(|ok| !ok) {
            fault = Some(Fault::Esc(i));
        }
        if let Some(goal) = out.servo_goal {
            let packet = board.servo_packet(goal);
            if self.servos.write_all(&packet).is_err() {
                fault.get_or_insert(Fault::ServoBus);
            }
        }
        if out.report_due {
            let mut frames = [0u8; REPORT_MAX];
            let n = board.report(&mut frames);
            if self.uart.write_all(&frames[..n]).is_err() {
                fault.get_or_insert(Fault::Uart);
            }
        }
        if out.feed_watchdog && esc_ok == [true, true] {
            self.watchdog.feed();
        }
        (out, fault)
    }

    /// Stops the motors now (the stop pulse on both ESCs), e.g. before a deliberate
    /// reset; whether both channels took it.
    pub fn stop(&mut self, board: &Board) -> bool {
        let stop = board.limits().esc_stop_us;
        self.set_escs([stop; 2]) == [true, true]
    }

    /// Both ESC channels to the pulses `us` (left, right); whether each took it (both are
    /// tried whatever the other did).
    fn set_escs(&mut self, us: [u16; 2]) -> [bool; 2] {
        let p = self.pwm_period_us;
        let l = self.esc_l.max_duty_cycle();
        let r = self.esc_r.max_duty_cycle();
        [
            self.esc_l.set_duty_cycle(duty(us[0], p, l)).is_ok(),
            self.esc_r.set_duty_cycle(duty(us[1], p, r)).is_ok(),
        ]
    }
}
