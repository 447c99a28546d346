//! The motion-capture receiver: which sender is trusted ([`SourcePin`], [`MocapTrust`], the
//! rule apart from the socket) and the nonblocking socket that drains datagrams into it
//! ([`MocapReceiver`]).

use super::{decode_datagram_signed, DatagramStats, MocapError, MocapPose, SigningKey, Verifier};
use std::net::{SocketAddr, ToSocketAddrs, UdpSocket};

/// Who may send poses: an address (an IP, or an IP and port) and MAVLink ids, each
/// optional. What is not pinned is latched from the first valid pose, so one sender is
/// trusted for the whole flight either way (as a flight controller takes one ground
/// station); the others are rejected and counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct SourcePin {
    /// The sender's IP address.
    pub ip: Option<std::net::IpAddr>,
    /// The sender's UDP port.
    pub port: Option<u16>,
    /// The MAVLink system id.
    pub system_id: Option<u8>,
    /// The MAVLink component id.
    pub component_id: Option<u8>,
}

/// The sender of one pose: its address and MAVLink ids.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sender {
    /// Where the datagram came from.
    pub addr: SocketAddr,
    /// The frame's system id.
    pub system_id: u8,
    /// The frame's component id.
    pub component_id: u8,
}

impl std::fmt::Display for Sender {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} (sysid {}, compid {})",
            self.addr, self.system_id, self.component_id
        )
    }
}

impl SourcePin {
    fn admits(&self, s: &Sender) -> bool {
        self.ip.is_none_or(|ip| ip == s.addr.ip())
            && self.port.is_none_or(|p| p == s.addr.port())
            && self.system_id.is_none_or(|id| id == s.system_id)
            && self.component_id.is_none_or(|id| id == s.component_id)
    }
}

/// What the receiver counted besides the datagrams' framing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct MocapCounters {
    /// Datagrams read.
    pub datagrams: u64,
    /// Poses accepted (from the trusted sender, new).
    pub accepted: u64,
    /// Poses rejected by validation (non-finite, out of range, not a rotation).
    pub rejected: u64,
    /// Valid poses from another sender than the trusted one.
    pub foreign: u64,
    /// Poses repeating the trusted sender's previous timestamp (a replayed datagram).
    pub duplicates: u64,
    /// Poses whose timestamp stepped back (the sender's clock was reset): accepted, since
    /// poses are ordered by arrival.
    pub clock_resets: u64,
    /// With a signing key: frames dropped unsigned, with a signature not the key's, and
    /// replayed (`Verifier`).
    pub unsigned: u64,
    /// See `unsigned`.
    pub bad_signature: u64,
    /// See `unsigned`.
    pub replayed: u64,
}

/// Which poses are taken, apart from the socket: one trusted sender ([`SourcePin`], the rest
/// latched from the first valid pose), each new pose in arrival order.
#[derive(Clone, Copy, Debug, Default)]
pub struct MocapTrust {
    pin: SourcePin,
    trusted: Option<Sender>,
    last_t_usec: Option<u64>,
    /// Counters (the datagrams and the poses rejected by validation are the receiver's).
    pub counters: MocapCounters,
    /// The first sender rejected as foreign.
    pub first_foreign: Option<Sender>,
}

impl MocapTrust {
    /// Trusting the senders `pin` admits (the first of them to send a valid pose).
    pub fn new(pin: SourcePin) -> Self {
        Self {
            pin,
            ..Default::default()
        }
    }

    /// The sender trusted, once there is one.
    pub fn trusted(&self) -> Option<Sender> {
        self.trusted
    }

    /// A valid pose from `sender`: `Some` if it is taken (the trusted sender's, not a
    /// repeat of its previous timestamp); counted either way.
    pub fn offer(&mut self, sender: Sender, p: MocapPose) -> Option<MocapPose> {
        let trusted = match self.trusted {
            Some(t) => t == sender,
            None if self.pin.admits(&sender) => {
                self.trusted = Some(sender);
                true
            }
            None => false,
        };
        if !trusted {
            self.counters.foreign += 1;
            self.first_foreign.get_or_insert(sender);
            return None;
        }
        match self.last_t_usec {
            Some(t) if p.t_usec == t => {
                self.counters.duplicates += 1;
                return None;
            }
            Some(t) if p.t_usec < t => self.counters.clock_resets += 1,
            _ => {}
        }
        self.last_t_usec = Some(p.t_usec);
        self.counters.accepted += 1;
        Some(p)
    }
}

/// A nonblocking receiver: drains the socket on each [`MocapReceiver::poll`] and keeps the
/// last valid pose that arrived from the trusted sender ([`MocapTrust`]). Poses are ordered
/// by their arrival, not by the sender's clock: a timestamp far ahead cannot shut the
/// stream out, and a sender whose clock steps back (a restarted server) goes on being
/// used. The flight core dates each pose at the tick that takes it, with the flight clock.
#[derive(Debug)]
pub struct MocapReceiver {
    socket: UdpSocket,
    buf: Vec<u8>,
    newest: Option<MocapPose>,
    trust: MocapTrust,
    datagrams: u64,
    rejected: u64,
    /// The last rejection.
    pub last_error: Option<MocapError>,
    /// Totals over every datagram.
    pub stats: DatagramStats,
    /// With a signing key: the verifier every frame passes first.
    verifier: Option<Verifier>,
}

impl MocapReceiver {
    /// Binds a nonblocking socket on `addr` (e.g. `0.0.0.0:14550`), trusting the first
    /// sender of a valid pose.
    pub fn bind<A: ToSocketAddrs>(addr: A) -> std::io::Result<Self> {
        Self::from_socket(UdpSocket::bind(addr)?, SourcePin::default())
    }

    /// Wraps a socket, making it nonblocking, with the senders `pin` admits.
    pub fn from_socket(socket: UdpSocket, pin: SourcePin) -> std::io::Result<Self> {
        socket.set_nonblocking(true)?;
        Ok(Self {
            socket,
            buf: vec![0u8; 65_536],
            newest: None,
            trust: MocapTrust::new(pin),
            datagrams: 0,
            rejected: 0,
            last_error: None,
            stats: DatagramStats::default(),
            verifier: None,
        })
    }

    /// Takes only frames signed with `key` (MAVLink 2 message signing), each once.
    pub fn with_signing(mut self, key: SigningKey) -> Self {
        self.verifier = Some(Verifier::new(key));
        self
    }

    /// The last valid pose from the trusted sender (what the last [`MocapReceiver::poll`]
    /// returned).
    pub fn newest(&self) -> Option<MocapPose> {
        self.newest
    }

    /// The sender trusted (pinned and latched at its first valid pose), once there is one.
    pub fn trusted(&self) -> Option<Sender> {
        self.trust.trusted()
    }

    /// The counters: the datagrams read and the poses rejected by validation here, the rest
    /// the trust rule's.
    pub fn counters(&self) -> MocapCounters {
        let s = self
            .verifier
            .as_ref()
            .map(|v| v.counters)
            .unwrap_or_default();
        MocapCounters {
            datagrams: self.datagrams,
            rejected: self.rejected,
            unsigned: s.unsigned,
            bad_signature: s.bad_signature,
            replayed: s.replayed,
            ..self.trust.counters
        }
    }

    /// The first sender rejected as foreign.
    pub fn first_foreign(&self) -> Option<Sender> {
        self.trust.first_foreign
    }

    /// The local address.
    pub fn local_addr(&self) -> std::io::Result<SocketAddr> {
        self.socket.local_addr()
    }

    /// Reads every pending datagram (at most `max_datagrams`, to bound the call) and returns
    /// the last valid pose from the trusted sender so far, or an I/O error other than
    /// "would block".
    pub fn poll(&mut self, max_datagrams: usize) -> std::io::Result<Option<MocapPose>> {
        let mut poses = Vec::new();
        for _ in 0..max_datagrams {
            let (n, addr) = match self.socket.recv_from(&mut self.buf) {
                Ok(r) => r,
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                Err(e) => return Err(e),
            };
            self.datagrams += 1;
            poses.clear();
            let st = decode_datagram_signed(&self.buf[..n], &mut poses, self.verifier.as_mut());
            self.stats.frames += st.frames;
            self.stats.bad_crc += st.bad_crc;
            self.stats.ignored += st.ignored;
            self.stats.skipped += st.skipped;
            for ((system_id, component_id), p) in poses.drain(..) {
                let sender = Sender {
                    addr,
                    system_id,
                    component_id,
                };
                match p {
                    Ok(p) => {
                        if let Some(p) = self.trust.offer(sender, p) {
                            self.newest = Some(p);
                        }
                    }
                    Err(e) => {
                        self.rejected += 1;
                        self.last_error = Some(e);
                    }
                }
            }
        }
        Ok(self.newest)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mocap::tests::hdr;
    use crate::mocap::{encode, encode_pose, MocapSource};
    use controller::so3::{rot_z, Mat3, Vec3};
    use mavlink::dialects::common::{MavMessage, ATT_POS_MOCAP_DATA};
    use mavlink::MavHeader;

    /// With a signing key, over a real socket: the signed frames are taken, the unsigned
    /// and replayed ones dropped and counted.
    #[test]
    fn with_a_signing_key_only_signed_frames_are_taken() {
        use crate::mocap::signing::tests::{signed_by, signer};
        let key = [0x5a; 32];
        let mut rx = MocapReceiver::bind("127.0.0.1:0")
            .unwrap()
            .with_signing(SigningKey::new(key));
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        let s = signer(key, 1);
        let first = signed_by(&s, 0.5);
        tx.send_to(&first, to).unwrap();
        let unsigned = encode_pose(
            &MocapPose {
                t_usec: 9,
                position: Vec3::new(3.0, 0.0, 1.0),
                attitude: Some(Mat3::identity()),
                source: MocapSource::AttPosMocap,
            },
            hdr(),
        );
        tx.send_to(&unsigned, to).unwrap();
        tx.send_to(&first, to).unwrap();
        tx.send_to(&signed_by(&s, 0.7), to).unwrap();
        let mut newest = None;
        for _ in 0..200 {
            newest = rx.poll(16).unwrap();
            if rx.counters().datagrams == 4 {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        let c = rx.counters();
        assert_eq!((c.datagrams, c.accepted), (4, 2), "{c:?}");
        assert_eq!(
            (c.unsigned, c.replayed, c.bad_signature),
            (1, 1, 0),
            "{c:?}"
        );
        assert!((newest.unwrap().position.x - 0.7).abs() < 1e-6);
    }

    #[test]
    fn udp_loopback_newest_pose_and_rejections() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        assert_eq!(rx.poll(16).unwrap(), None);
        let pose = |t| MocapPose {
            t_usec: t,
            position: Vec3::new(0.0, t as f64 * 1e-3, 1.0),
            attitude: Some(rot_z(0.3)),
            source: MocapSource::AttPosMocap,
        };
        for t in [100u64, 300, 200] {
            tx.send_to(&encode_pose(&pose(t), hdr()), to).unwrap();
        }
        let bad = MavMessage::ATT_POS_MOCAP(ATT_POS_MOCAP_DATA {
            time_usec: 400,
            q: [0.5, 0.0, 0.0, 0.0],
            x: 0.0,
            y: 0.0,
            z: 0.0,
            ..Default::default()
        });
        tx.send_to(&encode(hdr(), &bad), to).unwrap();
        let mut got = None;
        for _ in 0..200 {
            got = rx.poll(16).unwrap();
            if rx.counters().datagrams == 4 {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(rx.counters().datagrams, 4);
        // the last to arrive, not the largest timestamp
        let p = got.unwrap();
        assert_eq!(p.t_usec, 200);
        assert!((p.position[1] - 0.2).abs() < 1e-6);
        assert!((p.attitude.unwrap() - rot_z(0.3)).norm() < 1e-6);
        assert_eq!(rx.counters().rejected, 1);
        assert_eq!(rx.counters().clock_resets, 1);
        assert!(matches!(
            rx.last_error,
            Some(MocapError::QuaternionNotUnit { .. })
        ));
    }

    /// A pose at `t_usec`, `x` m north.
    fn at(t_usec: u64, x: f64) -> MocapPose {
        MocapPose {
            t_usec,
            position: Vec3::new(x, 0.0, 1.0),
            attitude: Some(Mat3::identity()),
            source: MocapSource::AttPosMocap,
        }
    }

    /// Polls `rx` until `n` datagrams in all have arrived.
    fn poll_until(rx: &mut MocapReceiver, n: u64) -> Option<MocapPose> {
        let mut got = None;
        for _ in 0..400 {
            got = rx.poll(64).unwrap();
            if rx.counters().datagrams >= n {
                break;
            }
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
        assert_eq!(rx.counters().datagrams, n, "datagrams lost on loopback");
        got
    }

    /// One pose with a timestamp at the end of time, or a sender whose clock steps back 10 s,
    /// does not shut the stream out: poses are taken in arrival order (before, the largest
    /// timestamp won for the rest of the flight).
    #[test]
    fn a_timestamp_far_ahead_or_a_clock_reset_does_not_shut_the_stream_out() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        let ts = [
            10_000_000u64,
            10_010_000,
            u64::MAX,
            10_020_000,
            30_000,
            40_000,
        ];
        for (k, t) in ts.iter().enumerate() {
            tx.send_to(&encode_pose(&at(*t, k as f64), hdr()), to)
                .unwrap();
            let p = poll_until(&mut rx, k as u64 + 1).unwrap();
            assert_eq!(p.t_usec, *t, "pose {k} not taken");
        }
        assert_eq!(rx.counters().accepted, 6);
        assert_eq!(rx.counters().clock_resets, 2);
    }

    /// A second sender is rejected and counted, whatever its timestamps: the first sender of
    /// a valid pose is trusted for the flight (before, a second sender's ramp moved the
    /// vehicle). A pinned system id rejects another from the same address.
    #[test]
    fn only_the_trusted_sender_is_taken() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        let (a, b) = (
            UdpSocket::bind("127.0.0.1:0").unwrap(),
            UdpSocket::bind("127.0.0.1:0").unwrap(),
        );
        a.send_to(&encode_pose(&at(100, 0.0), hdr()), to).unwrap();
        poll_until(&mut rx, 1);
        assert_eq!(rx.trusted().unwrap().addr, a.local_addr().unwrap());
        for k in 1..=20u64 {
            b.send_to(
                &encode_pose(&at(100 + k * 1000, k as f64 * 0.05), hdr()),
                to,
            )
            .unwrap();
        }
        let p = poll_until(&mut rx, 21).unwrap();
        assert_eq!((p.t_usec, p.position.x), (100, 0.0));
        assert_eq!((rx.counters().accepted, rx.counters().foreign), (1, 20));
        assert_eq!(rx.first_foreign().unwrap().addr, b.local_addr().unwrap());
        // pinned to system 1: system 2 on the trusted address is foreign too
        let pin = SourcePin {
            system_id: Some(1),
            ..Default::default()
        };
        let mut rx =
            MocapReceiver::from_socket(UdpSocket::bind("127.0.0.1:0").unwrap(), pin).unwrap();
        let to = rx.local_addr().unwrap();
        let other = MavHeader {
            system_id: 2,
            ..hdr()
        };
        a.send_to(&encode_pose(&at(50, 9.0), other), to).unwrap();
        a.send_to(&encode_pose(&at(60, 1.0), hdr()), to).unwrap();
        let p = poll_until(&mut rx, 2).unwrap();
        assert_eq!(p.position.x, 1.0);
        assert_eq!((rx.counters().accepted, rx.counters().foreign), (1, 1));
    }

    /// A datagram sent twice is taken once and counted.
    #[test]
    fn a_repeated_pose_is_taken_once() {
        let mut rx = MocapReceiver::bind("127.0.0.1:0").unwrap();
        let tx = UdpSocket::bind("127.0.0.1:0").unwrap();
        let to = rx.local_addr().unwrap();
        let d = encode_pose(&at(777, 0.5), hdr());
        tx.send_to(&d, to).unwrap();
        tx.send_to(&d, to).unwrap();
        poll_until(&mut rx, 2);
        assert_eq!((rx.counters().accepted, rx.counters().duplicates), (1, 1));
    }
}
