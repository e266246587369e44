//! lieplan's EGM messages (`src/stream/egm.rs`, written by hand) against ABB's definitions as
//! PyPI `abb-robot-client` 0.4.0 compiles them (`egm_pb2`; tests/oracle/egm_oracle.py): every
//! field of `EgmRobot` and `EgmSensor`, and of every message below them, by number, type and
//! label, both ways.
//!
//! - egm_pb2 fills every field, each with a value only its own type carries (a uint32 above
//!   2^31, a uint64 above 2^32, an enum's last value, three values in a repeated field);
//!   lieplan decodes and re-encodes it, and egm_pb2 finds the message equal to the original,
//!   with no field unset and none unknown. A field lieplan numbered wrongly would be dropped
//!   (unset) or land elsewhere (unknown), a uint64 read as uint32 would be cut (not equal), a
//!   double read as float would not decode.
//! - lieplan fills every field of an `EgmSensor`; egm_pb2 parses it, required fields enforced,
//!   with none unset and none unknown, and its bytes decode back to lieplan's message.
//! - A setpoint as the streamer sends it, and an `EgmRobot` as a controller sends it.

use lieplan::stream::egm::{
    setpoint, EgmCartesian, EgmCartesianSpeed, EgmClock, EgmEuler, EgmHeader, EgmJoints,
    EgmPlanned, EgmPose, EgmQuaternion, EgmRapidData, EgmRobot, EgmSensor, EgmSpeedRef, Feedback,
    MessageType,
};
use prost::Message;
use serde_json::{json, Value};

mod common;

fn ask(request: Value) -> Option<Value> {
    common::oracle(
        "EGM message oracle (abb-robot-client's egm_pb2)",
        "LIEPLAN_SKIP_EGM",
        "tests/oracle/egm_oracle.py",
        &request,
    )
}

fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

fn unhex(s: &str) -> Vec<u8> {
    (0..s.len())
        .step_by(2)
        .map(|i| u8::from_str_radix(&s[i..i + 2], 16).expect("hex"))
        .collect()
}

fn strings(v: &Value) -> Vec<String> {
    v.as_array()
        .expect("an array")
        .iter()
        .map(|s| s.as_str().expect("a string").to_string())
        .collect()
}

/// egm_pb2's answer to lieplan's bytes of a message.
struct Checked {
    /// Fields egm_pb2 finds unset.
    unset: Vec<String>,
    /// Fields egm_pb2 does not know (numbers lieplan wrote that the definition lacks).
    unknown: Vec<String>,
    /// Whether the parsed message equals egm_pb2's parse of `expect`.
    equal: bool,
    /// egm_pb2's own serialisation of what it parsed.
    bytes: Vec<u8>,
}

/// egm_pb2's answer to lieplan's bytes of `message`, compared with `expect`.
fn check(message: &str, bytes: &[u8], expect: &[u8]) -> Option<Checked> {
    let r = ask(json!({
        "op": "check", "message": message, "hex": hex(bytes), "expect_hex": hex(expect),
    }))?;
    Some(Checked {
        unset: strings(&r["unset"]),
        unknown: strings(&r["unknown"]),
        equal: r["equal"].as_bool().expect("equal"),
        bytes: unhex(r["hex"].as_str().expect("hex")),
    })
}

fn filled(message: &str) -> Option<Vec<u8>> {
    let r = ask(json!({"op": "fill", "message": message}))?;
    Some(unhex(r["hex"].as_str().expect("hex")))
}

#[test]
fn every_field_of_egm_pb2s_egm_robot_survives_lieplans_decode_and_encode() {
    let Some(original) = filled("EgmRobot") else {
        return;
    };
    let robot = EgmRobot::decode(original.as_slice()).expect("lieplan decodes egm_pb2's EgmRobot");
    // spot checks of what only the right type carries
    let header = robot.header.clone().expect("header");
    assert!(header.seqno.expect("seqno") > 1 << 31);
    let clock = robot
        .feed_back
        .as_ref()
        .and_then(|f| f.time.clone())
        .expect("feedBack.time");
    assert!(clock.sec > 1 << 32 && clock.usec > 1 << 32, "{clock:?}");
    assert_eq!(
        robot
            .feed_back
            .as_ref()
            .and_then(|f| f.joints.clone())
            .map(|j| j.joints.len()),
        Some(3)
    );
    let again = robot.encode_to_vec();
    let Checked {
        unset,
        unknown,
        equal,
        ..
    } = check("EgmRobot", &again, &original).expect("answered");
    assert_eq!(unset, Vec::<String>::new(), "fields lieplan dropped");
    assert_eq!(
        unknown,
        Vec::<String>::new(),
        "fields egm_pb2 does not know"
    );
    assert!(
        equal,
        "lieplan's re-encoding differs from egm_pb2's message"
    );
}

#[test]
fn every_field_of_egm_pb2s_egm_sensor_survives_lieplans_decode_and_encode() {
    let Some(original) = filled("EgmSensor") else {
        return;
    };
    let sensor =
        EgmSensor::decode(original.as_slice()).expect("lieplan decodes egm_pb2's EgmSensor");
    let again = sensor.encode_to_vec();
    let Checked {
        unset,
        unknown,
        equal,
        ..
    } = check("EgmSensor", &again, &original).expect("answered");
    assert_eq!(unset, Vec::<String>::new(), "fields lieplan dropped");
    assert_eq!(
        unknown,
        Vec::<String>::new(),
        "fields egm_pb2 does not know"
    );
    assert!(
        equal,
        "lieplan's re-encoding differs from egm_pb2's message"
    );
}

fn joints(base: f64) -> EgmJoints {
    EgmJoints {
        joints: vec![base, -base - 0.5, base + 0.25],
    }
}

fn pose(base: f64) -> EgmPose {
    EgmPose {
        pos: Some(EgmCartesian {
            x: base,
            y: base + 1.0,
            z: base + 2.0,
        }),
        orient: Some(EgmQuaternion {
            u0: 0.5,
            u1: -0.5,
            u2: 0.5,
            u3: -0.5,
        }),
        euler: Some(EgmEuler {
            x: base + 3.0,
            y: base + 4.0,
            z: base + 5.0,
        }),
    }
}

#[test]
fn every_field_of_lieplans_egm_sensor_is_one_egm_pb2_knows() {
    let sensor = EgmSensor {
        header: Some(EgmHeader {
            seqno: Some(u32::MAX - 1),
            tm: Some(3_000_000_000),
            mtype: Some(MessageType::PathCorrection as i32),
        }),
        planned: Some(EgmPlanned {
            joints: Some(joints(10.0)),
            cartesian: Some(pose(20.0)),
            external_joints: Some(joints(30.0)),
            time: Some(EgmClock {
                sec: (1 << 40) + 5,
                usec: (1 << 33) + 7,
            }),
        }),
        speed_ref: Some(EgmSpeedRef {
            joints: Some(joints(40.0)),
            cartesians: Some(EgmCartesianSpeed {
                value: vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            }),
            external_joints: Some(joints(50.0)),
        }),
        rapid_to_robot: Some(EgmRapidData {
            dig_val: Some(true),
            dnum: vec![7.0, -8.0, 9.5],
        }),
    };
    let bytes = sensor.encode_to_vec();
    let Some(Checked {
        unset,
        unknown,
        equal,
        bytes: theirs,
    }) = check("EgmSensor", &bytes, &bytes)
    else {
        return;
    };
    assert_eq!(
        unset,
        Vec::<String>::new(),
        "fields of egm_pb2 that lieplan has not"
    );
    assert_eq!(
        unknown,
        Vec::<String>::new(),
        "fields egm_pb2 does not know"
    );
    assert!(equal);
    assert_eq!(
        EgmSensor::decode(theirs.as_slice()).expect("lieplan decodes egm_pb2's bytes"),
        sensor
    );
}

#[test]
fn a_setpoint_is_read_by_egm_pb2_as_joints_and_external_joints() {
    let q = [12.5, -33.25, 47.0, 0.001, -89.5, 179.875];
    let bytes = setpoint(41, 164, &q, &[1250.5, -30.0]);
    let Some(r) = ask(json!({"op": "check", "message": "EgmSensor", "hex": hex(&bytes)})) else {
        return;
    };
    // what a setpoint leaves out: everything but the header and the planned joints
    let mut unset = strings(&r["unset"]);
    unset.sort();
    let mut expect: Vec<String> = [
        "RAPIDtoRobot",
        "planned.cartesian",
        "planned.time",
        "speedRef",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    expect.sort();
    assert_eq!(unset, expect);
    assert_eq!(strings(&r["unknown"]), Vec::<String>::new());
    let back =
        EgmSensor::decode(unhex(r["hex"].as_str().expect("hex")).as_slice()).expect("decodes");
    let planned = back.planned.expect("planned");
    assert_eq!(planned.joints.expect("joints").joints, q.to_vec());
    assert_eq!(
        planned.external_joints.expect("external").joints,
        vec![1250.5, -30.0]
    );
    let header = back.header.expect("header");
    assert_eq!((header.seqno, header.tm), (Some(41), Some(164)));
    assert_eq!(header.mtype(), MessageType::Correction);
}

#[test]
fn a_controllers_egm_robot_reads_as_feedback() {
    let q = [0.5, -12.75, 33.0, -0.125, 45.5, -170.25];
    let Some(r) = ask(json!({
        "op": "robot", "seqno": 4_000_000_123u32, "tm": 123_456, "joints": q, "external": [812.5, 91.25],
    })) else {
        return;
    };
    let fb = Feedback::decode(&unhex(r["hex"].as_str().expect("hex"))).expect("feedback");
    assert_eq!(fb.seqno, 4_000_000_123);
    assert_eq!(fb.tm_ms, 123_456);
    assert_eq!(fb.joints_deg, q);
    assert_eq!(fb.external, vec![812.5, 91.25]);
}
