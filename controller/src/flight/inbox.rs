//! What arrives between two control ticks, kept until the tick takes it: the one rule by
//! which every host's readings reach the flight logic.
//!
//! The flight binary cannot know when a reading arrived: it reads its ports once per tick
//! (a UART holds bytes, not their arrival times; the IMU is read over I2C or from the
//! board's stream without a timestamp). So the core dates readings as it can there, and
//! every other host (the native simulator, the controller FMU, the SIL) gets the same
//! dating because the core does it, not the host:
//! - the lidar's, the flow module's and the board's readings at the tick's time;
//! - the IMU samples evenly over the interval since the previous tick, the newest at the
//!   tick (the first tick takes one control period as that interval);
//! - of the motion capture only the newest pose (the socket is drained, its last datagram
//!   used), at the tick's time.
//!
//! The order of delivery is fixed: the lidar, the IMU samples, the flow module (after the
//! IMU: its fix is compensated with the body rates of the same interval), the motion
//! capture, the board. Each queue is bounded; a full queue drops its oldest reading and
//! counts it ([`Inbox::dropped`]).

use super::{BoardEvent, FlowMessage};
use crate::estimation::lidar::LidarInvalid;
use crate::so3::Vec3;

/// IMU samples a tick takes at most (the newest): 64, a 200 Hz IMU at a 3.2 Hz tick.
pub const IMU_CAP: usize = 64;
/// Lidar readings a tick takes at most.
pub const LIDAR_CAP: usize = 16;
/// Flow-module readings (optical flow and range each count one) a tick takes at most.
pub const FLOW_CAP: usize = 32;
/// Board events a tick takes at most.
pub const BOARD_CAP: usize = 16;

/// One IMU reading as it arrives: specific force (m/s^2), rate (rad/s) and field, body
/// axes; its time is the core's to give (see the module's rule).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ImuReading {
    /// Specific force (m/s^2).
    pub acc: Vec3,
    /// Angular rate (rad/s).
    pub gyro: Vec3,
    /// Magnetic field (any unit; only its direction is used).
    pub mag: Vec3,
}

/// A bounded first-in first-out queue on a fixed array: a full queue drops its oldest.
#[derive(Clone, Copy, Debug)]
pub(super) struct Queue<T: Copy, const N: usize> {
    items: [T; N],
    len: usize,
}

impl<T: Copy, const N: usize> Queue<T, N> {
    pub(super) const fn new(fill: T) -> Self {
        Self {
            items: [fill; N],
            len: 0,
        }
    }

    /// Appends `x`; `true` if the oldest had to go to make room.
    pub(super) fn push(&mut self, x: T) -> bool {
        let full = self.len == N;
        if full {
            self.items.copy_within(1.., 0);
            self.len -= 1;
        }
        self.items[self.len] = x;
        self.len += 1;
        full
    }

    pub(super) fn as_slice(&self) -> &[T] {
        &self.items[..self.len]
    }

    pub(super) fn clear(&mut self) {
        self.len = 0;
    }
}

/// The readings waiting for the next tick.
#[derive(Clone, Copy, Debug)]
pub(super) struct Inbox {
    pub(super) imu: Queue<ImuReading, IMU_CAP>,
    pub(super) lidar: Queue<Result<f64, LidarInvalid>, LIDAR_CAP>,
    pub(super) flow: Queue<FlowMessage, FLOW_CAP>,
    pub(super) mocap: Option<Vec3>,
    pub(super) board: Queue<BoardEvent, BOARD_CAP>,
    /// Readings dropped from full queues.
    pub(super) dropped: u64,
}

impl Default for Inbox {
    fn default() -> Self {
        Self {
            imu: Queue::new(ImuReading::default()),
            lidar: Queue::new(Ok(0.0)),
            flow: Queue::new(FlowMessage::Rangefinder(super::flow::Rangefinder {
                quality: 0,
                distance_mm: 0,
            })),
            mocap: None,
            board: Queue::new(BoardEvent::Heartbeat),
            dropped: 0,
        }
    }
}

impl Inbox {
    pub(super) fn count_drop(&mut self, dropped: bool) {
        self.dropped += dropped as u64;
    }

    /// Empties the queues (the drop count stays).
    pub(super) fn clear(&mut self) {
        self.imu.clear();
        self.lidar.clear();
        self.flow.clear();
        self.mocap = None;
        self.board.clear();
    }
}

/// The time of the `k`-th of `n` IMU samples taken by the tick at `t` after the tick at
/// `t_prev`: evenly over `(t_prev, t]`, the last exactly at `t`.
pub fn imu_time(k: usize, n: usize, t_prev: f64, t: f64) -> f64 {
    if k + 1 == n {
        t
    } else {
        t_prev + (t - t_prev) * (k + 1) as f64 / n as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_queue_drops_its_oldest() {
        let mut q: Queue<u8, 3> = Queue::new(0);
        assert!(!q.push(1) && !q.push(2) && !q.push(3));
        assert!(q.push(4));
        assert_eq!(q.as_slice(), &[2, 3, 4]);
        q.clear();
        assert!(q.as_slice().is_empty());
    }

    #[test]
    fn imu_samples_are_dated_evenly_with_the_newest_at_the_tick() {
        let ts: [f64; 4] = core::array::from_fn(|k| imu_time(k, 4, 0.02, 0.04));
        assert_eq!(ts[3], 0.04);
        for (k, t) in ts.iter().enumerate() {
            assert!(
                (t - (0.02 + 0.005 * (k + 1) as f64)).abs() < 1e-15,
                "{ts:?}"
            );
        }
        assert_eq!(imu_time(0, 1, 0.0, 0.02), 0.02);
    }
}
