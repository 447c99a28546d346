//! The ground station's uplink (`drone::telemetry::Telemetry::handle_datagram`): any
//! datagram, while disarmed or armed, raw or made of well-formed frames built from the input
//! (PARAM_SET of a name of the table with any value as REAL32, or an integer as INT32;
//! PARAM_REQUEST_READ of any index or name; PARAM_REQUEST_LIST; MAVLink FTP; COMMAND_LONG;
//! each to our ids or to any system and component, broadcast 0 included). No panic; at most
//! the tick's frames taken; nothing set while armed (counted or returned); every
//! configuration a set yields validates; the parameter queue never outgrows the table.
#![no_main]
use drone::config::Config;
use drone::flight::Mode;
use drone::params::Params;
use drone::telemetry::{RxBudget, Telemetry, TelemetryConfig, MAX_FRAMES_PER_TICK};
use libfuzzer_sys::fuzz_target;
use mavlink::dialects::common::*;
use mavlink::MavHeader;
use std::sync::OnceLock;

fn names() -> &'static Vec<String> {
    static N: OnceLock<Vec<String>> = OnceLock::new();
    N.get_or_init(|| {
        let p = Params::new(Config::default(), None).expect("the default table");
        p.all().iter().map(|p| p.name.clone()).collect()
    })
}

fn id16(name: &str) -> [u8; 16] {
    let mut id = [0u8; 16];
    let n = name.len().min(16);
    id[..n].copy_from_slice(&name.as_bytes()[..n]);
    id
}

/// Frames built from `data`, 8 bytes an op: the kind, then its fields.
fn frames(data: &[u8]) -> Vec<u8> {
    let header = MavHeader {
        system_id: 255,
        component_id: 190,
        sequence: 0,
    };
    let mut out = Vec::new();
    for op in data.chunks(8) {
        let b = |i: usize| op.get(i).copied().unwrap_or(0);
        let f = f32::from_le_bytes([b(2), b(3), b(4), b(5)]);
        // our ids, or any (the system from one byte, the component from another)
        let (ts, tc) = if b(7) & 1 == 0 { (1, 1) } else { (b(6), b(7) >> 1) };
        let name = &names()[usize::from(b(1)) % names().len()];
        let m = match b(0) % 6 {
            0 => MavMessage::PARAM_SET(PARAM_SET_DATA {
                param_value: f,
                target_system: ts,
                target_component: tc,
                param_id: id16(name).into(),
                param_type: MavParamType::MAV_PARAM_TYPE_REAL32,
            }),
            1 => MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                param_index: i16::from_le_bytes([b(2), b(3)]),
                target_system: ts,
                target_component: tc,
                param_id: id16(if b(4) & 1 == 0 { name } else { "NO_SUCH" }).into(),
            }),
            2 => MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
                target_system: ts,
                target_component: tc,
            }),
            3 => {
                let mut payload = [0u8; 251];
                payload[..op.len()].copy_from_slice(op);
                MavMessage::FILE_TRANSFER_PROTOCOL(FILE_TRANSFER_PROTOCOL_DATA {
                    target_network: 0,
                    target_system: ts,
                    target_component: tc,
                    payload,
                })
            }
            4 => MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
                param1: f,
                command: if b(1) & 1 == 0 {
                    MavCmd::MAV_CMD_REQUEST_MESSAGE
                } else {
                    MavCmd::MAV_CMD_NAV_TAKEOFF
                },
                target_system: ts,
                target_component: tc,
                ..Default::default()
            }),
            _ => MavMessage::PARAM_SET(PARAM_SET_DATA {
                // an integer or a flag by its value
                param_value: f32::from(b(2)) - 1.0,
                target_system: ts,
                target_component: tc,
                param_id: id16(name).into(),
                param_type: MavParamType::MAV_PARAM_TYPE_INT32,
            }),
        };
        let _ = mavlink::write_v2_msg(&mut out, header, &m);
    }
    out
}

fuzz_target!(|data: &[u8]| {
    let Some((&head, rest)) = data.split_first() else {
        return;
    };
    let mode = if head & 1 == 0 {
        Mode::Disarmed
    } else {
        Mode::Armed
    };
    let cfg = TelemetryConfig {
        enabled: true,
        // nobody listens there: what the vehicle sends is dropped and counted
        address: "127.0.0.1:9".into(),
        bind: "127.0.0.1:0".into(),
        ..TelemetryConfig::default()
    };
    let params = Params::new(Config::default(), None).expect("the default table");
    let table = params.all().len();
    let Ok(mut tel) = Telemetry::open(&cfg, params, None) else {
        return; // out of sockets: not the uplink's fault
    };
    let bytes = if head & 2 == 0 { rest.to_vec() } else { frames(rest) };
    let mut budget = RxBudget::default();
    // the tick's datagrams: the same bytes twice, the second within what the first left
    for _ in 0..2 {
        if let Some((c, _mission)) = tel.handle_datagram(&bytes, mode, &mut budget) {
            assert_eq!(mode, Mode::Disarmed, "a parameter set while armed");
            c.validate().expect("an accepted set validates");
        }
        assert!(tel.queued_params() <= table);
    }
    let c = tel.counters();
    assert!(c.received <= MAX_FRAMES_PER_TICK as u64, "{c:?}");
    if mode != Mode::Disarmed {
        // a set that takes effect at the next start returns nothing but is counted
        assert_eq!(c.params_set, 0, "a parameter set while armed: {c:?}");
    }
});
