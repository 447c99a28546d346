//! The main loop's pass over embedded-hal and embedded-io peripherals: the Pi's bytes in,
//! the ESC duty cycles, the SYNC WRITE on the servo bus, the reports out, the watchdog.

use embedded_hal::digital::{ErrorType as PinErrorType, InputPin};
use embedded_hal::pwm::{ErrorType as PwmErrorType, SetDutyCycle};
use embedded_io::{ErrorType, Read, ReadReady, Write};
use flight_board::hal::{duty, Fault, Hardware, Sense, Watchdog};
use flight_board::{Board, Limits, Motors};
use links::board::{Message, Parser};
use std::collections::VecDeque;

/// A PWM channel of 16-bit resolution; `fail` makes every set an error.
#[derive(Default)]
struct Pwm {
    duty: u16,
    fail: bool,
}

impl PwmErrorType for Pwm {
    type Error = embedded_hal::pwm::ErrorKind;
}

impl SetDutyCycle for Pwm {
    fn max_duty_cycle(&self) -> u16 {
        u16::MAX
    }
    fn set_duty_cycle(&mut self, duty: u16) -> Result<(), Self::Error> {
        if self.fail {
            return Err(embedded_hal::pwm::ErrorKind::Other);
        }
        self.duty = duty;
        Ok(())
    }
}

struct Switch(bool);

impl PinErrorType for Switch {
    type Error = core::convert::Infallible;
}

impl InputPin for Switch {
    fn is_high(&mut self) -> Result<bool, Self::Error> {
        Ok(self.0)
    }
    fn is_low(&mut self) -> Result<bool, Self::Error> {
        Ok(!self.0)
    }
}

/// A UART: what the Pi sent, waiting; what the board wrote.
#[derive(Default)]
struct Uart {
    rx: VecDeque<u8>,
    tx: Vec<u8>,
}

impl ErrorType for Uart {
    type Error = core::convert::Infallible;
}

impl Read for Uart {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error> {
        let n = buf.len().min(self.rx.len());
        for b in buf.iter_mut().take(n) {
            *b = self.rx.pop_front().unwrap_or(0);
        }
        Ok(n)
    }
}

impl ReadReady for Uart {
    fn read_ready(&mut self) -> Result<bool, Self::Error> {
        Ok(!self.rx.is_empty())
    }
}

impl Write for Uart {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.tx.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

#[derive(Default)]
struct Bus(Vec<u8>);

impl ErrorType for Bus {
    type Error = core::convert::Infallible;
}

impl Write for Bus {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.0.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

#[derive(Default)]
struct Dog(u32);

impl Watchdog for Dog {
    fn feed(&mut self) {
        self.0 += 1;
    }
}

struct Meter;

impl Sense for Meter {
    fn battery_mv(&mut self) -> u16 {
        16_800
    }
    fn servos(&mut self) -> ([u16; 2], [u8; 2]) {
        ([500, 524], [0, 0])
    }
}

type Hw = Hardware<Pwm, Pwm, Switch, Uart, Bus, Dog, Meter>;

fn hardware() -> Hw {
    Hardware {
        esc_l: Pwm::default(),
        esc_r: Pwm::default(),
        arm: Switch(true),
        uart: Uart::default(),
        servos: Bus::default(),
        watchdog: Dog::default(),
        sense: Meter,
        pwm_period_us: 20_000,
    }
}

fn send(hw: &mut Hw, m: Message) {
    hw.uart.rx.extend(m.encode().iter());
}

#[test]
fn duty_cycles_are_the_pulse_over_the_period() {
    assert_eq!(duty(1000, 20_000, 20_000), 1000);
    assert_eq!(duty(1500, 20_000, u16::MAX), 4915); // 1500 / 20000 * 65535 = 4915.1
    assert_eq!(duty(1900, 2500, 1000), 760); // 400 Hz
    assert_eq!(duty(2500, 2000, 1000), 1000); // never above the maximum
}

#[test]
fn a_pass_outputs_the_command_forwards_the_goals_reports_and_feeds_the_watchdog() {
    let mut hw = hardware();
    let mut b = Board::new(Limits::default()).unwrap();
    send(
        &mut hw,
        Message::Actuators {
            esc_us: [1500, 1200],
            servo: [600, 424],
            armed: true,
        },
    );
    let (o, fault) = hw.poll(&mut b, 0);
    assert_eq!((o.motors, fault), (Motors::Running, None));
    assert_eq!(hw.esc_l.duty, duty(1500, 20_000, u16::MAX));
    assert_eq!(hw.esc_r.duty, duty(1200, 20_000, u16::MAX));
    assert_eq!(hw.servos.0, &b.servo_packet([600, 424])[..]);
    let mut p = Parser::default();
    let mut got = Vec::new();
    p.feed_frames(&hw.uart.tx, |m| got.push(m));
    assert_eq!(got.len(), 3);
    assert!(matches!(
        got[1],
        Message::Status {
            battery_mv: 16_800,
            esc_us: [1500, 1200],
            ..
        }
    ));
    assert_eq!(hw.watchdog.0, 1);
    // no more commands: at 100 ms the stop pulse
    let (o, _) = hw.poll(&mut b, 100_000);
    assert_eq!(o.motors, Motors::TimedOut);
    assert_eq!(hw.esc_l.duty, duty(1000, 20_000, u16::MAX));
}

#[test]
fn an_esc_channel_that_fails_starves_the_watchdog() {
    let mut hw = hardware();
    let mut b = Board::new(Limits::default()).unwrap();
    hw.esc_r.fail = true;
    let (_, fault) = hw.poll(&mut b, 0);
    assert_eq!(fault, Some(Fault::Esc(1)));
    assert_eq!(hw.watchdog.0, 0);
    hw.esc_r.fail = false;
    assert_eq!(hw.poll(&mut b, 1000).1, None);
    assert_eq!(hw.watchdog.0, 1);
}

#[test]
fn a_pass_takes_a_bounded_number_of_bytes() {
    let mut hw = hardware();
    let mut b = Board::new(Limits::default()).unwrap();
    hw.uart.rx.extend(std::iter::repeat_n(0x55u8, 10_000));
    hw.poll(&mut b, 0);
    assert_eq!(hw.uart.rx.len(), 10_000 - flight_board::hal::RX_PER_POLL);
}
