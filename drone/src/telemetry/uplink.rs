//! What the ground station sends: the parameter protocol (PARAM_REQUEST_LIST,
//! PARAM_REQUEST_READ, PARAM_SET, answered with PARAM_VALUE), COMMAND_LONG (AUTOPILOT_VERSION
//! on request, every other command unsupported) and MAVLink FTP (a NAK). Every datagram is
//! untrusted: bounded per tick, each frame checked by its CRC and parsed whole or dropped.

use super::{Telemetry, MAX_FRAMES_PER_TICK, MAX_RX_PER_TICK};
use crate::config::Config;
use crate::error::Error;
use crate::flight::Mode;
use crate::mission::Mission;
use crate::params::{Applied, Kind};
use mavlink::dialects::common::*;
use mavlink::{Message as _, MessageData as _};

/// What one tick may still take from the ground station: frames, and whether its one
/// PARAM_SET is used.
#[derive(Clone, Copy, Debug, Default)]
pub struct RxBudget {
    frames: usize,
    set: bool,
}

impl Telemetry {
    /// The ground station's datagrams (at most [`MAX_RX_PER_TICK`], and
    /// [`MAX_FRAMES_PER_TICK`] frames in all, one PARAM_SET of them): the parameter protocol.
    pub(super) fn receive(&mut self, mode: Mode) -> Option<(Config, Option<Mission>)> {
        let mut changed = None;
        let mut budget = RxBudget::default();
        let mut buf = [0u8; 1500];
        for _ in 0..MAX_RX_PER_TICK {
            let Ok((n, from)) = self.socket.recv_from(&mut buf) else {
                break;
            };
            self.peer = Some(from);
            if let Some(c) = self.handle_datagram(&buf[..n], mode, &mut budget) {
                changed = Some(c);
            }
        }
        changed
    }

    /// One datagram from the ground station, whatever its bytes: its MAVLink 2 frames
    /// within what is left of the tick's `budget`, each handled. Returns the new
    /// configuration when a parameter set was accepted (only while `mode` is disarmed).
    pub fn handle_datagram(
        &mut self,
        bytes: &[u8],
        mode: Mode,
        budget: &mut RxBudget,
    ) -> Option<(Config, Option<Mission>)> {
        let mut msgs = Vec::new();
        links::scan_slice(
            &crate::mocap::MAVLINK2,
            bytes,
            &mut links::Counters::default(),
            |found| {
                if let links::Found::Frame(f) = found {
                    if let Ok(m) =
                        MavMessage::parse(mavlink::MavlinkVersion::V2, f.msgid, f.payload)
                    {
                        msgs.push((m, (f.system_id, f.component_id)));
                    }
                }
            },
        );
        let mut changed = None;
        for (m, sender) in msgs {
            let a_set = matches!(m, MavMessage::PARAM_SET(_));
            if budget.frames >= MAX_FRAMES_PER_TICK || (a_set && budget.set) {
                self.counters.frames_dropped += 1;
                continue;
            }
            budget.frames += 1;
            budget.set |= a_set;
            self.counters.received += 1;
            if let Some(c) = self.handle(&m, sender, mode) {
                changed = Some(c);
            }
        }
        changed
    }

    fn for_us(&self, system: u8, component: u8) -> bool {
        (system == 0 || system == self.cfg.system_id)
            && (component == 0 || component == self.cfg.component_id)
    }

    /// One message from `sender` (its system and component).
    fn handle(
        &mut self,
        m: &MavMessage,
        sender: (u8, u8),
        mode: Mode,
    ) -> Option<(Config, Option<Mission>)> {
        match m {
            MavMessage::PARAM_REQUEST_LIST(r)
                if self.for_us(r.target_system, r.target_component) =>
            {
                self.queue = (0..self.params.all().len()).collect();
            }
            MavMessage::PARAM_REQUEST_READ(r)
                if self.for_us(r.target_system, r.target_component) =>
            {
                let i = if r.param_index >= 0 {
                    Some(r.param_index as usize).filter(|i| *i < self.params.all().len())
                } else {
                    let name = r.param_id.to_str().unwrap_or("");
                    self.params.find(name).map(|(i, _)| i)
                };
                // answered with the tick's parameters, within their budget
                // first in line, and once: the queue never holds more than the table, however
                // many reads a station sends
                if let Some(i) = i {
                    self.queue.retain(|q| *q != i);
                    self.queue.push_front(i);
                }
            }
            MavMessage::PARAM_SET(s) if self.for_us(s.target_system, s.target_component) => {
                let name = s.param_id.to_str().unwrap_or("").to_string();
                let result = if mode != Mode::Disarmed {
                    Err(Error::Setting(format!(
                        "parameter {name} refused: the vehicle is armed (disarm first)"
                    )))
                } else {
                    self.params.set(&name, s.param_value)
                };
                match result {
                    Ok(applied) => {
                        self.counters.params_set += 1;
                        let when = match applied {
                            Applied::Now(..) => "set",
                            Applied::AtRestart => "set; it takes effect at the next start",
                        };
                        let text = format!("parameter {name} {when}");
                        self.text(MavSeverity::MAV_SEVERITY_INFO, &text);
                        if let Some((i, _)) = self.params.find(&name) {
                            self.send_param(i);
                        }
                        if let Applied::Now(now) = applied {
                            return Some(*now);
                        }
                    }
                    Err(e) => {
                        self.counters.params_refused += 1;
                        self.text(MavSeverity::MAV_SEVERITY_WARNING, &e.to_string());
                        // the value held, so that the station shows what is in force
                        if let Some((i, _)) = self.params.find(&name) {
                            self.send_param(i);
                        }
                    }
                }
            }
            MavMessage::COMMAND_LONG(c) if self.for_us(c.target_system, c.target_component) => {
                self.command(c, sender);
            }
            // requests only: an ACK or NAK (opcode 128 and up) is never answered, so that
            // two peers cannot bounce NAKs
            MavMessage::FILE_TRANSFER_PROTOCOL(f)
                if self.for_us(f.target_system, f.target_component) && f.payload[3] < 128 =>
            {
                self.send(&MavMessage::FILE_TRANSFER_PROTOCOL(ftp_nak(f, sender)));
            }
            _ => {}
        }
        None
    }

    /// COMMAND_LONG: AUTOPILOT_VERSION on request (ground stations ask for it before the
    /// parameters), every other command answered `MAV_RESULT_UNSUPPORTED` so that the
    /// station does not retry it. The answer is addressed to `sender`.
    fn command(&mut self, c: &COMMAND_LONG_DATA, sender: (u8, u8)) {
        // the superseded request is still what older stations send
        #[allow(deprecated)]
        let version = c.command == MavCmd::MAV_CMD_REQUEST_AUTOPILOT_CAPABILITIES
            || (c.command == MavCmd::MAV_CMD_REQUEST_MESSAGE
                && c.param1 == AUTOPILOT_VERSION_DATA::ID as f32);
        if version {
            let v = |s: &str| s.parse::<u32>().unwrap_or(0);
            let sw = (v(env!("CARGO_PKG_VERSION_MAJOR")) << 24)
                | (v(env!("CARGO_PKG_VERSION_MINOR")) << 16)
                | (v(env!("CARGO_PKG_VERSION_PATCH")) << 8);
            self.send(&MavMessage::AUTOPILOT_VERSION(AUTOPILOT_VERSION_DATA {
                capabilities: MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_MAVLINK2
                    // integer parameters travel as their value in the float field
                    | MavProtocolCapability::MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_C_CAST,
                uid: self.cfg.system_id as u64,
                flight_sw_version: sw,
                ..Default::default()
            }));
        }
        self.send(&MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command: c.command,
            result: if version {
                MavResult::MAV_RESULT_ACCEPTED
            } else {
                MavResult::MAV_RESULT_UNSUPPORTED
            },
            target_system: sender.0,
            target_component: sender.1,
            ..Default::default()
        }));
    }

    pub(super) fn send_param(&mut self, i: usize) {
        let Some(p) = self.params.all().get(i) else {
            return;
        };
        let mut id = [0u8; 16];
        let n = p.name.len().min(16);
        id[..n].copy_from_slice(&p.name.as_bytes()[..n]);
        let msg = MavMessage::PARAM_VALUE(PARAM_VALUE_DATA {
            param_value: p.value as f32,
            param_count: self.params.all().len() as u16,
            param_index: i as u16,
            param_id: id.into(),
            param_type: match p.kind {
                Kind::Real => MavParamType::MAV_PARAM_TYPE_REAL32,
                Kind::Int => MavParamType::MAV_PARAM_TYPE_INT32,
                Kind::Flag => MavParamType::MAV_PARAM_TYPE_UINT8,
            },
        });
        self.send(&msg);
    }
}

/// The answer to a MAVLink FTP request: there is no file system over the link, so a NAK
/// "unknown command" (MAVLink FTP: opcode 129, error 7) with the next sequence number, upon
/// which a station that tries FTP first (MAVProxy) takes the parameter stream at once.
fn ftp_nak(f: &FILE_TRANSFER_PROTOCOL_DATA, sender: (u8, u8)) -> FILE_TRANSFER_PROTOCOL_DATA {
    let mut payload = [0u8; 251];
    let seq = u16::from_le_bytes([f.payload[0], f.payload[1]]).wrapping_add(1);
    payload[..2].copy_from_slice(&seq.to_le_bytes());
    // session, opcode NAK, one byte of data, the request's opcode, the error
    payload[2] = f.payload[2];
    (payload[3], payload[4], payload[5], payload[12]) = (129, 1, f.payload[3], 7);
    FILE_TRANSFER_PROTOCOL_DATA {
        target_network: 0,
        target_system: sender.0,
        target_component: sender.1,
        payload,
    }
}
