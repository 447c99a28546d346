//! The board's behaviour, tick by tick, on the frames the Pi's codec writes.

extern crate std;
use super::*;
use std::vec::Vec;

const MS: u64 = 1000;

fn cmd(esc: [u16; 2], servo: [u16; 2], armed: bool) -> links::Bytes<MAX_FRAME> {
    Message::Actuators {
        esc_us: esc,
        servo,
        armed,
    }
    .encode()
}

fn on() -> Inputs {
    Inputs {
        arm_switch: true,
        ..Inputs::default()
    }
}

fn board() -> Board {
    Board::new(Limits::default()).unwrap()
}

fn frames(bytes: &[u8]) -> Vec<Message> {
    let mut p = Parser::default();
    let mut v = Vec::new();
    p.feed_frames(bytes, |m| v.push(m));
    v
}

#[test]
fn the_motors_stop_100_ms_after_the_last_command_and_stay_stopped_until_a_disarm() {
    let mut b = board();
    b.receive(0, &cmd([1500, 1600], [512, 512], true));
    // 5 ms ticks: running up to 95 ms, the stop pulse from exactly 100 ms on
    for k in 0..=19 {
        let o = b.tick(k * 5 * MS, on());
        assert_eq!((o.motors, o.esc_us), (Motors::Running, [1500, 1600]), "{k}");
    }
    let o = b.tick(100 * MS, on());
    assert_eq!((o.motors, o.esc_us), (Motors::TimedOut, [1000, 1000]));
    assert_eq!(b.counters().timeouts, 1);
    // the Pi comes back armed: still stopped (latched), whatever it asks
    b.receive(120 * MS, &cmd([1700, 1700], [512, 512], true));
    assert_eq!(b.tick(120 * MS, on()).esc_us, [1000, 1000]);
    // it disarms, then arms again: the motors may run again
    b.receive(140 * MS, &cmd([1700, 1700], [512, 512], false));
    assert_eq!(b.tick(140 * MS, on()).motors, Motors::Disarmed);
    b.receive(160 * MS, &cmd([1300, 1300], [512, 512], true));
    assert_eq!(b.tick(160 * MS, on()).esc_us, [1300, 1300]);
    assert_eq!(b.counters().timeouts, 1);
}

#[test]
fn a_command_after_the_timeout_does_not_restart_the_motors_unticked() {
    // the firmware's pass receives before it ticks: the stalled Pi's next command arrives in
    // the same pass that would have seen the timeout
    let mut b = board();
    b.receive(0, &cmd([1500, 1500], [512, 512], true));
    assert_eq!(b.tick(0, on()).motors, Motors::Running);
    b.receive(150 * MS, &cmd([1500, 1500], [512, 512], true));
    let o = b.tick(150 * MS, on());
    assert_eq!((o.motors, o.esc_us), (Motors::TimedOut, [1000, 1000]));
    assert_eq!(b.counters().timeouts, 1);
}

#[test]
fn commands_at_50_hz_keep_the_motors_running() {
    let mut b = board();
    for k in 0..500u64 {
        let t = k * 5 * MS;
        if k % 4 == 0 {
            b.receive(t, &cmd([1400, 1400], [500, 520], true));
        }
        assert_eq!(b.tick(t, on()).motors, Motors::Running);
    }
    assert_eq!(b.counters().timeouts, 0);
}

#[test]
fn a_corrupted_command_does_not_refresh_the_timeout() {
    let mut b = board();
    b.receive(0, &cmd([1500, 1500], [512, 512], true));
    let mut bad = cmd([1500, 1500], [512, 512], true).to_vec();
    let last = bad.len() - 1;
    bad[last] ^= 0x5A;
    b.receive(60 * MS, &bad);
    assert_eq!(b.tick(100 * MS, on()).motors, Motors::TimedOut);
    assert_eq!(b.counters().link.bad_checksum, 1);
    assert_eq!(b.counters().commands, 1);
}

#[test]
fn the_pis_pre_arm_state_is_passed_to_the_outputs() {
    let mut b = board();
    assert_eq!(b.tick(0, on()).prearm, 1);
    b.receive(MS, &Message::PreArm { status: 3 }.encode());
    assert_eq!(b.tick(MS, on()).prearm, 3);
    b.receive(2 * MS, &Message::PreArm { status: 0 }.encode());
    assert_eq!(b.tick(2 * MS, on()).prearm, 0);
}

#[test]
fn disarmed_is_the_stop_pulse_whatever_the_pulse_fields_say() {
    let mut b = board();
    assert_eq!(b.tick(0, on()).esc_us, [1000, 1000]);
    b.receive(0, &cmd([1900, 1900], [512, 512], false));
    let o = b.tick(MS, on());
    assert_eq!((o.motors, o.esc_us), (Motors::Disarmed, [1000, 1000]));
}

#[test]
fn the_pilots_switch_kills_the_motors_and_without_a_switch_it_is_not_needed() {
    let mut b = board();
    b.receive(0, &cmd([1500, 1500], [512, 512], true));
    assert_eq!(b.tick(0, on()).motors, Motors::Running);
    let off = b.tick(MS, Inputs::default());
    assert_eq!((off.motors, off.esc_us), (Motors::Killed, [1000, 1000]));
    assert_eq!(b.tick(2 * MS, on()).motors, Motors::Running);
    let mut n = Board::new(Limits {
        arm_switch: false,
        ..Limits::default()
    })
    .unwrap();
    n.receive(0, &cmd([1500, 1500], [512, 512], true));
    assert_eq!(n.tick(0, Inputs::default()).motors, Motors::Running);
    let mut r = [0u8; REPORT_MAX];
    let k = n.report(&mut r);
    assert!(!frames(&r[..k])
        .iter()
        .any(|m| matches!(m, Message::ArmSwitch { .. })));
}

#[test]
fn pulses_and_goals_are_clamped_to_their_limits() {
    let mut b = Board::new(Limits {
        servo_min: [100, 200],
        servo_max: [800, 900],
        ..Limits::default()
    })
    .unwrap();
    b.receive(0, &cmd([2400, 900], [1023, 0], true));
    let o = b.tick(0, on());
    assert_eq!(o.esc_us, [1900, 1000]);
    assert_eq!(o.servo_goal, Some([800, 200]));
    assert_eq!(b.counters().clamped, 4);
    // a goal is forwarded once per command
    assert_eq!(b.tick(MS, on()).servo_goal, None);
}

#[test]
fn reports_every_20_ms_carry_the_heartbeat_status_and_switch() {
    let mut b = board();
    b.receive(0, &cmd([1450, 1550], [512, 512], true));
    let inputs = Inputs {
        arm_switch: true,
        battery_mv: 22_200,
        servo_pos: [510, 514],
        servo_err: [0, 0x20],
    };
    let mut seqs = Vec::new();
    for k in 0..20u64 {
        let t = k * 5 * MS;
        if k % 4 == 0 {
            b.receive(t, &cmd([1450, 1550], [512, 512], true));
        }
        let o = b.tick(t, inputs);
        assert_eq!(o.report_due, k % 4 == 0, "{k}");
        if o.report_due {
            let mut r = [0u8; REPORT_MAX];
            let n = b.report(&mut r);
            let m = frames(&r[..n]);
            assert_eq!(m.len(), 3);
            let Message::Heartbeat { seq } = m[0] else {
                panic!("{m:?}")
            };
            seqs.push(seq);
            assert_eq!(
                m[1],
                Message::Status {
                    battery_mv: 22_200,
                    servo_pos: [510, 514],
                    servo_err: [0, 0x20],
                    esc_us: [1450, 1550],
                }
            );
            assert_eq!(m[2], Message::ArmSwitch { arm: true });
        }
    }
    assert_eq!(seqs, [1, 2, 3, 4, 5]);
    // a stall of 70 ms: one report, then the period from there
    assert!(b.tick(170 * MS, inputs).report_due);
    assert!(!b.tick(175 * MS, inputs).report_due);
    assert!(b.tick(190 * MS, inputs).report_due);
}

#[test]
fn the_servo_packet_is_a_protocol_1_sync_write_of_the_goal_positions() {
    let b = board();
    let p = b.servo_packet([0x0200, 0x01FF]);
    let body = [
        0xFE, 0x0A, 0x83, 0x1E, 0x02, 0x01, 0x00, 0x02, 0x02, 0xFF, 0x01,
    ];
    let chk = !body.iter().fold(0u8, |a, x| a.wrapping_add(*x));
    let mut want = std::vec![0xFF, 0xFF];
    want.extend_from_slice(&body);
    want.push(chk);
    assert_eq!(&p[..], &want[..]);
    assert_eq!(p.len(), SERVO_PACKET_LEN);
}

#[test]
fn noise_on_the_link_never_runs_the_motors() {
    // a xorshift stream of bytes with the board's sync pattern sprinkled in
    let mut b = board();
    let mut x = 0x9E37_79B9_7F4A_7C15u64;
    let mut buf = [0u8; 97];
    for k in 0..2000u64 {
        for (i, v) in buf.iter_mut().enumerate() {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            *v = if i % 31 == 0 { 0xAA } else { x as u8 };
        }
        b.receive(k * MS, &buf);
        let o = b.tick(k * MS, on());
        assert_ne!(o.motors, Motors::Running, "{k}");
        assert_eq!(o.esc_us, [1000, 1000]);
    }
    assert_eq!(b.counters().commands, 0);
    assert!(b.counters().link.skipped > 0);
}

#[test]
fn a_clock_that_runs_backwards_is_not_fed_to_the_watchdog() {
    let mut b = board();
    assert!(b.tick(10 * MS, on()).feed_watchdog);
    assert!(!b.tick(5 * MS, on()).feed_watchdog);
    assert_eq!(b.counters().clock_backwards, 1);
    assert!(b.tick(11 * MS, on()).feed_watchdog);
}

#[test]
fn limits_are_checked_alone_and_together() {
    let d = Limits::default();
    assert_eq!(d.validate(), Ok(()));
    let bad = [
        Limits {
            esc_max_us: 1000,
            ..d
        },
        Limits {
            esc_stop_us: 400,
            ..d
        },
        Limits {
            esc_max_us: 2600,
            ..d
        },
        Limits {
            servo_min: [600, 0],
            servo_max: [500, 1023],
            ..d
        },
        Limits {
            servo_max: [1023, 1024],
            ..d
        },
        Limits {
            servo_ids: [3, 3],
            ..d
        },
        Limits {
            servo_ids: [1, 254],
            ..d
        },
        Limits {
            timeout_us: 30_000,
            ..d
        },
        Limits {
            timeout_us: 2_000_000,
            ..d
        },
        Limits {
            report_period_us: 1000,
            ..d
        },
    ];
    for l in bad {
        let e = Board::new(l).err().expect("refused");
        assert!(!std::format!("{e}").is_empty());
    }
}
