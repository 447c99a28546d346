//! The C ABI of the flight board's core (`include/flight_board.h` is its header; keep the
//! two in step). The caller owns the storage (`fb_board`, no heap): `fb_init` once, then
//! `fb_receive` with each chunk of bytes from the Pi's UART and `fb_tick` from the main loop;
//! the caller outputs the pulses, writes the packets and feeds its watchdog as `fb_outputs`
//! says.
//!
//! No panic crosses this boundary: on a hosted target every entry runs under
//! `catch_unwind` and answers `FB_ERR_PANIC`; on the MCU (`target_os = "none"`) a panic stops
//! in a loop that no longer feeds the watchdog, which resets the MCU, and a reset MCU
//! outputs no ESC pulse.

#![cfg_attr(target_os = "none", no_std)]

use core::mem::{align_of, size_of};
use flight_board::{Board, Inputs, Limits, LimitsError, Motors, REPORT_MAX, SERVO_PACKET_LEN};

/// Words of `fb_board`'s storage.
pub const BOARD_WORDS: usize = 128;
const MAGIC: u64 = 0xB1C0_7E4B_0A4D_0001;

/// The caller's storage for one board.
#[repr(C)]
pub struct FbBoard {
    opaque: [u64; BOARD_WORDS],
}

#[repr(C)]
struct Slot {
    magic: u64,
    board: Board,
}

// the board fits the storage the header declares
const _: () = assert!(size_of::<Slot>() <= size_of::<FbBoard>());
const _: () = assert!(align_of::<Slot>() <= align_of::<FbBoard>());

/// `fb_limits`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct FbLimits {
    pub timeout_us: u32,
    pub report_period_us: u32,
    pub esc_stop_us: u16,
    pub esc_max_us: u16,
    pub servo_min: [u16; 2],
    pub servo_max: [u16; 2],
    pub servo_ids: [u8; 2],
    pub arm_switch: u8,
}

/// `fb_inputs`.
#[repr(C)]
#[derive(Clone, Copy)]
pub struct FbInputs {
    pub battery_mv: u16,
    pub servo_pos: [u16; 2],
    pub servo_err: [u8; 2],
    pub arm_switch: u8,
}

/// Bytes of `fb_outputs.servo_packet`.
pub const SERVO_BUF: usize = 16;
const _: () = assert!(SERVO_PACKET_LEN <= SERVO_BUF);

// the header's constants and sizes (a change on either side must fail the build)
const _: () = assert!(REPORT_MAX == 210);
const _: () = assert!(BOARD_WORDS == 128);
const _: () = assert!(size_of::<FbLimits>() == 24);
const _: () = assert!(size_of::<FbInputs>() == 10);
const _: () = assert!(size_of::<FbOutputs>() == 238);

/// `fb_outputs`.
#[repr(C)]
pub struct FbOutputs {
    pub esc_us: [u16; 2],
    pub motors: u8,
    pub feed_watchdog: u8,
    pub prearm: u8,
    pub _reserved: u8,
    pub servo_len: u16,
    pub report_len: u16,
    pub servo_packet: [u8; SERVO_BUF],
    pub report: [u8; REPORT_MAX],
}

pub const FB_OK: i32 = 0;
pub const FB_ERR_NULL: i32 = -1;
pub const FB_ERR_NOT_INIT: i32 = -2;
pub const FB_ERR_PANIC: i32 = -3;
pub const FB_ERR_ESC_LIMITS: i32 = -10;
pub const FB_ERR_SERVO_LIMITS: i32 = -11;
pub const FB_ERR_SERVO_IDS: i32 = -12;
pub const FB_ERR_TIMEOUT: i32 = -13;
pub const FB_ERR_REPORT_PERIOD: i32 = -14;

fn limits_code(e: LimitsError) -> i32 {
    match e {
        LimitsError::Esc { .. } => FB_ERR_ESC_LIMITS,
        LimitsError::Servo { .. } => FB_ERR_SERVO_LIMITS,
        LimitsError::ServoIds => FB_ERR_SERVO_IDS,
        LimitsError::Timeout(_) => FB_ERR_TIMEOUT,
        LimitsError::ReportPeriod(_) => FB_ERR_REPORT_PERIOD,
    }
}

/// Runs `f`, and on a hosted target turns a panic into `FB_ERR_PANIC`.
#[cfg(not(target_os = "none"))]
fn guarded(f: impl FnOnce() -> i32) -> i32 {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)).unwrap_or(FB_ERR_PANIC)
}

#[cfg(target_os = "none")]
fn guarded(f: impl FnOnce() -> i32) -> i32 {
    f()
}

#[cfg(target_os = "none")]
#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    // the watchdog is no longer fed: it resets the MCU, whose outputs stop
    loop {
        core::hint::spin_loop();
    }
}

impl From<&FbLimits> for Limits {
    fn from(l: &FbLimits) -> Self {
        Limits {
            esc_stop_us: l.esc_stop_us,
            esc_max_us: l.esc_max_us,
            servo_min: l.servo_min,
            servo_max: l.servo_max,
            servo_ids: l.servo_ids,
            timeout_us: l.timeout_us,
            report_period_us: l.report_period_us,
            arm_switch: l.arm_switch != 0,
        }
    }
}

/// The initialised board in `b`, if it is one.
fn slot<'a>(b: *mut FbBoard) -> Result<&'a mut Board, i32> {
    if b.is_null() {
        return Err(FB_ERR_NULL);
    }
    let s = b.cast::<Slot>();
    // SAFETY: `b` is non-null and, by the header's contract, points to an `fb_board` the
    // caller owns and does not use from elsewhere during the call; `Slot` fits its size and
    // alignment (checked above). Its first word is read alone before anything else: it is
    // MAGIC only after `fb_init` wrote a whole `Slot` there (a zeroed or stale storage is
    // refused).
    unsafe {
        if core::ptr::addr_of!((*s).magic).read() != MAGIC {
            return Err(FB_ERR_NOT_INIT);
        }
        Ok(&mut (*s).board)
    }
}

/// `fb_limits_default`: the paper's vehicle (flight_board::Limits::default).
///
/// # Safety
/// `out` is null or points to writable `fb_limits`.
#[no_mangle]
pub unsafe extern "C" fn fb_limits_default(out: *mut FbLimits) -> i32 {
    guarded(|| {
        if out.is_null() {
            return FB_ERR_NULL;
        }
        let d = Limits::default();
        let l = FbLimits {
            timeout_us: d.timeout_us,
            report_period_us: d.report_period_us,
            esc_stop_us: d.esc_stop_us,
            esc_max_us: d.esc_max_us,
            servo_min: d.servo_min,
            servo_max: d.servo_max,
            servo_ids: d.servo_ids,
            arm_switch: d.arm_switch as u8,
        };
        // SAFETY: `out` is non-null and points to writable `fb_limits` (the contract above).
        unsafe { out.write(l) };
        FB_OK
    })
}

/// `fb_init`: checks `limits` and starts a board in `b` (motors stopped).
///
/// # Safety
/// `b` is null or points to writable `fb_board` storage; `limits` is null or points to
/// `fb_limits`.
#[no_mangle]
pub unsafe extern "C" fn fb_init(b: *mut FbBoard, limits: *const FbLimits) -> i32 {
    guarded(|| {
        if b.is_null() || limits.is_null() {
            return FB_ERR_NULL;
        }
        // SAFETY: `limits` is non-null and points to `fb_limits` (the contract above); it is
        // plain data, copied.
        let l: Limits = unsafe { &*limits }.into();
        match Board::new(l) {
            Ok(board) => {
                let slot = Slot {
                    magic: MAGIC,
                    board,
                };
                // SAFETY: `b` is non-null, writable and large and aligned enough for a `Slot`
                // (the const assertions); what was there is overwritten, not dropped.
                unsafe { b.cast::<Slot>().write(slot) };
                FB_OK
            }
            Err(e) => limits_code(e),
        }
    })
}

/// `fb_receive`: `len` bytes from the Pi's UART, received at `now_us`.
///
/// # Safety
/// `b` as for `fb_init`, initialised; `bytes` points to `len` readable bytes (or `len` is 0).
#[no_mangle]
pub unsafe extern "C" fn fb_receive(
    b: *mut FbBoard,
    now_us: u64,
    bytes: *const u8,
    len: usize,
) -> i32 {
    guarded(|| {
        let board = match slot(b) {
            Ok(x) => x,
            Err(e) => return e,
        };
        if len == 0 {
            return FB_OK;
        }
        if bytes.is_null() {
            return FB_ERR_NULL;
        }
        // SAFETY: `bytes` is non-null and points to `len` readable bytes (the contract
        // above), not written during the call.
        let data = unsafe { core::slice::from_raw_parts(bytes, len) };
        board.receive(now_us, data);
        FB_OK
    })
}

/// `fb_tick`: the board at `now_us` with `inputs`; fills `out`.
///
/// # Safety
/// `b` as for `fb_receive`; `inputs` points to `fb_inputs`; `out` to writable `fb_outputs`.
#[no_mangle]
pub unsafe extern "C" fn fb_tick(
    b: *mut FbBoard,
    now_us: u64,
    inputs: *const FbInputs,
    out: *mut FbOutputs,
) -> i32 {
    guarded(|| {
        let board = match slot(b) {
            Ok(x) => x,
            Err(e) => return e,
        };
        if inputs.is_null() || out.is_null() {
            return FB_ERR_NULL;
        }
        // SAFETY: `inputs` is non-null and points to `fb_inputs` (plain data, copied).
        let i = unsafe { *inputs };
        // SAFETY: `out` is non-null and points to writable `fb_outputs` the caller does not
        // touch during the call.
        let out = unsafe { &mut *out };
        let o = board.tick(
            now_us,
            Inputs {
                arm_switch: i.arm_switch != 0,
                battery_mv: i.battery_mv,
                servo_pos: i.servo_pos,
                servo_err: i.servo_err,
            },
        );
        out.esc_us = o.esc_us;
        out.motors = match o.motors {
            Motors::Disarmed => 0,
            Motors::Running => 1,
            Motors::TimedOut => 2,
            Motors::Killed => 3,
        };
        out.feed_watchdog = o.feed_watchdog as u8;
        out.prearm = o.prearm;
        out._reserved = 0;
        out.servo_len = 0;
        if let Some(goal) = o.servo_goal {
            let p = board.servo_packet(goal);
            out.servo_packet[..p.len()].copy_from_slice(&p);
            out.servo_len = p.len() as u16;
        }
        out.report_len = 0;
        if o.report_due {
            out.report_len = board.report(&mut out.report) as u16;
        }
        FB_OK
    })
}

/// `fb_board_size`: the bytes the board needs (at most `sizeof(fb_board)`).
#[no_mangle]
pub extern "C" fn fb_board_size() -> usize {
    size_of::<Slot>()
}
