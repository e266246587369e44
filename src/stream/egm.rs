//! ABB Externally Guided Motion (EGM): the two messages of joint mode as `prost` structs.
//!
//! EGM speaks protobuf (proto2, package `abb.egm`) over UDP: the controller sends an
//! [`EgmRobot`] every cycle (4 ms at its fastest on RobotWare 6 and 7), and the sensor, here
//! lieplan, answers each with one [`EgmSensor`] whose `planned.joints` is the next setpoint.
//! The structs are written by hand (no `.proto` file is committed and no `protoc` runs at
//! build time); their field numbers, types and labels are those of the compiled `egm_pb2` of
//! PyPI `abb-robot-client` 0.4.0, and `tests/egm_messages.rs` checks every field both ways
//! against it (abb_libegm's v1.1 `egm.proto` lacks `EgmRobot` fields 11-13 and `EgmSensor`
//! field 4, `RAPIDtoRobot`). Path correction (`EgmSensorPathCorr`) is not used by lieplan and
//! not written here.
//!
//! Units on the wire, joint mode: robot joints in degrees; external joints in degrees for a
//! rotational axis, mm for a linear one; `EgmHeader::tm` in ms (the controller's clock);
//! `EgmClock` in s and µs. proto2 repeated scalars are not packed (as `egm_pb2` writes them);
//! a packed field is still read, as every protobuf parser must.

use prost::Message;

/// The header of every EGM message (`abb.egm.EgmHeader`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmHeader {
    /// Sequence number: the sender's count of its messages, one more each message.
    #[prost(uint32, optional, tag = "1")]
    pub seqno: Option<u32>,
    /// Time stamp, ms (the controller's clock in an `EgmRobot`; lieplan's in an `EgmSensor`).
    #[prost(uint32, optional, tag = "2")]
    pub tm: Option<u32>,
    /// What the message is ([`MessageType`]; `MSGTYPE_UNDEFINED` when absent).
    #[prost(
        enumeration = "MessageType",
        optional,
        tag = "3",
        default = "Undefined"
    )]
    pub mtype: Option<i32>,
}

/// `abb.egm.EgmHeader.MessageType`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum MessageType {
    /// `MSGTYPE_UNDEFINED`.
    Undefined = 0,
    /// `MSGTYPE_COMMAND`: not used by EGM.
    Command = 1,
    /// `MSGTYPE_DATA`: the controller's `EgmRobot`.
    Data = 2,
    /// `MSGTYPE_CORRECTION`: a sensor's `EgmSensor`, setpoints to follow.
    Correction = 3,
    /// `MSGTYPE_PATH_CORRECTION`: a sensor's path correction (not used by lieplan).
    PathCorrection = 4,
}

/// A position, mm (`abb.egm.EgmCartesian`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmCartesian {
    /// x, mm.
    #[prost(double, required, tag = "1")]
    pub x: f64,
    /// y, mm.
    #[prost(double, required, tag = "2")]
    pub y: f64,
    /// z, mm.
    #[prost(double, required, tag = "3")]
    pub z: f64,
}

/// A unit quaternion, u0 the scalar part (`abb.egm.EgmQuaternion`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmQuaternion {
    /// The scalar part.
    #[prost(double, required, tag = "1")]
    pub u0: f64,
    /// x.
    #[prost(double, required, tag = "2")]
    pub u1: f64,
    /// y.
    #[prost(double, required, tag = "3")]
    pub u2: f64,
    /// z.
    #[prost(double, required, tag = "4")]
    pub u3: f64,
}

/// Euler angles, degrees (`abb.egm.EgmEuler`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmEuler {
    /// About x, deg.
    #[prost(double, required, tag = "1")]
    pub x: f64,
    /// About y, deg.
    #[prost(double, required, tag = "2")]
    pub y: f64,
    /// About z, deg.
    #[prost(double, required, tag = "3")]
    pub z: f64,
}

/// A time, s and µs (`abb.egm.EgmClock`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmClock {
    /// Seconds.
    #[prost(uint64, required, tag = "1")]
    pub sec: u64,
    /// Microseconds.
    #[prost(uint64, required, tag = "2")]
    pub usec: u64,
}

/// A pose, mm and a quaternion or Euler angles (`abb.egm.EgmPose`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmPose {
    /// Position, mm.
    #[prost(message, optional, tag = "1")]
    pub pos: Option<EgmCartesian>,
    /// Orientation as a quaternion.
    #[prost(message, optional, tag = "2")]
    pub orient: Option<EgmQuaternion>,
    /// Orientation as Euler angles, deg.
    #[prost(message, optional, tag = "3")]
    pub euler: Option<EgmEuler>,
}

/// A Cartesian speed, mm/s and deg/s (`abb.egm.EgmCartesianSpeed`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmCartesianSpeed {
    /// x, y, z, rx, ry, rz.
    #[prost(double, repeated, packed = "false", tag = "1")]
    pub value: Vec<f64>,
}

/// Robot joints, deg (`abb.egm.EgmJoints`; also the external joints of `EgmPlanned` and
/// `EgmSpeedRef`, deg or mm).
#[derive(Clone, PartialEq, Message)]
pub struct EgmJoints {
    /// One value a joint, in the controller's order.
    #[prost(double, repeated, packed = "false", tag = "1")]
    pub joints: Vec<f64>,
}

/// External joints, deg or mm (`abb.egm.EgmExternalJoints`: declared by the `.proto`, used by
/// no field of it).
#[derive(Clone, PartialEq, Message)]
pub struct EgmExternalJoints {
    /// One value an axis.
    #[prost(double, repeated, packed = "false", tag = "1")]
    pub joints: Vec<f64>,
}

/// Where the robot is told to be (`abb.egm.EgmPlanned`): in an `EgmSensor` the setpoint, in
/// an `EgmRobot` what the controller is following.
#[derive(Clone, PartialEq, Message)]
pub struct EgmPlanned {
    /// Robot joints, deg (joint mode).
    #[prost(message, optional, tag = "1")]
    pub joints: Option<EgmJoints>,
    /// Tool pose (pose mode).
    #[prost(message, optional, tag = "2")]
    pub cartesian: Option<EgmPose>,
    /// External joints of the robot's motion task, deg or mm.
    #[prost(message, optional, tag = "3")]
    pub external_joints: Option<EgmJoints>,
    /// When.
    #[prost(message, optional, tag = "4")]
    pub time: Option<EgmClock>,
}

/// Speed references (`abb.egm.EgmSpeedRef`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmSpeedRef {
    /// Robot joints, deg/s.
    #[prost(message, optional, tag = "1")]
    pub joints: Option<EgmJoints>,
    /// Tool speed.
    #[prost(message, optional, tag = "2")]
    pub cartesians: Option<EgmCartesianSpeed>,
    /// External joints, deg/s or mm/s.
    #[prost(message, optional, tag = "3")]
    pub external_joints: Option<EgmJoints>,
}

/// What the robot measured (`abb.egm.EgmFeedBack`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmFeedBack {
    /// Robot joints, deg.
    #[prost(message, optional, tag = "1")]
    pub joints: Option<EgmJoints>,
    /// Tool pose.
    #[prost(message, optional, tag = "2")]
    pub cartesian: Option<EgmPose>,
    /// External joints, deg or mm.
    #[prost(message, optional, tag = "3")]
    pub external_joints: Option<EgmJoints>,
    /// When.
    #[prost(message, optional, tag = "4")]
    pub time: Option<EgmClock>,
}

/// `abb.egm.EgmMotorState`.
#[derive(Clone, PartialEq, Message)]
pub struct EgmMotorState {
    /// [`MotorStateType`].
    #[prost(enumeration = "MotorStateType", required, tag = "1")]
    pub state: i32,
}

/// `abb.egm.EgmMotorState.MotorStateType`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum MotorStateType {
    /// `MOTORS_UNDEFINED`.
    Undefined = 0,
    /// `MOTORS_ON`.
    On = 1,
    /// `MOTORS_OFF`.
    Off = 2,
}

/// `abb.egm.EgmMCIState`: the state of the motion-control interface.
#[derive(Clone, PartialEq, Message)]
pub struct EgmMciState {
    /// [`MciStateType`].
    #[prost(
        enumeration = "MciStateType",
        required,
        tag = "1",
        default = "Undefined"
    )]
    pub state: i32,
}

/// `abb.egm.EgmMCIState.MCIStateType`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum MciStateType {
    /// `MCI_UNDEFINED`.
    Undefined = 0,
    /// `MCI_ERROR`.
    Error = 1,
    /// `MCI_STOPPED`.
    Stopped = 2,
    /// `MCI_RUNNING`: EGM follows the sensor's setpoints.
    Running = 3,
}

/// `abb.egm.EgmRapidCtrlExecState`.
#[derive(Clone, PartialEq, Message)]
pub struct EgmRapidCtrlExecState {
    /// [`RapidCtrlExecStateType`].
    #[prost(
        enumeration = "RapidCtrlExecStateType",
        required,
        tag = "1",
        default = "Undefined"
    )]
    pub state: i32,
}

/// `abb.egm.EgmRapidCtrlExecState.RapidCtrlExecStateType`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, prost::Enumeration)]
#[repr(i32)]
pub enum RapidCtrlExecStateType {
    /// `RAPID_UNDEFINED`.
    Undefined = 0,
    /// `RAPID_STOPPED`.
    Stopped = 1,
    /// `RAPID_RUNNING`.
    Running = 2,
}

/// `abb.egm.EgmTestSignals`.
#[derive(Clone, PartialEq, Message)]
pub struct EgmTestSignals {
    /// The signals' values.
    #[prost(double, repeated, packed = "false", tag = "1")]
    pub signals: Vec<f64>,
}

/// `abb.egm.EgmMeasuredForce`.
#[derive(Clone, PartialEq, Message)]
pub struct EgmMeasuredForce {
    /// Force control active.
    #[prost(bool, optional, tag = "1")]
    pub fc_active: Option<bool>,
    /// Force and torque, N and Nm.
    #[prost(double, repeated, packed = "false", tag = "2")]
    pub force: Vec<f64>,
}

/// `abb.egm.EgmCollisionInfo` (the `.proto`'s spelling `collsionTriggered` kept on the wire).
#[derive(Clone, PartialEq, Message)]
pub struct EgmCollisionInfo {
    /// Collision detection triggered.
    #[prost(bool, optional, tag = "1")]
    pub collsion_triggered: Option<bool>,
    /// Collision-detection quota a joint.
    #[prost(double, repeated, packed = "false", tag = "2")]
    pub coll_det_quota: Vec<f64>,
}

/// `abb.egm.EgmRAPIDdata`: values exchanged with the RAPID program.
#[derive(Clone, PartialEq, Message)]
pub struct EgmRapidData {
    /// A digital value.
    #[prost(bool, optional, tag = "1")]
    pub dig_val: Option<bool>,
    /// Numbers.
    #[prost(double, repeated, packed = "false", tag = "2")]
    pub dnum: Vec<f64>,
}

/// What the controller sends every cycle (`abb.egm.EgmRobot`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmRobot {
    /// Sequence number, time stamp (ms), `MSGTYPE_DATA`.
    #[prost(message, optional, tag = "1")]
    pub header: Option<EgmHeader>,
    /// What the robot measured.
    #[prost(message, optional, tag = "2")]
    pub feed_back: Option<EgmFeedBack>,
    /// What it is following.
    #[prost(message, optional, tag = "3")]
    pub planned: Option<EgmPlanned>,
    /// Motors on or off.
    #[prost(message, optional, tag = "4")]
    pub motor_state: Option<EgmMotorState>,
    /// Whether EGM is running.
    #[prost(message, optional, tag = "5")]
    pub mci_state: Option<EgmMciState>,
    /// The convergence criteria of `EGMRunJoint` met.
    #[prost(bool, optional, tag = "6")]
    pub mci_convergence_met: Option<bool>,
    /// Test signals.
    #[prost(message, optional, tag = "7")]
    pub test_signals: Option<EgmTestSignals>,
    /// Whether the RAPID program runs.
    #[prost(message, optional, tag = "8")]
    pub rapid_exec_state: Option<EgmRapidCtrlExecState>,
    /// Force control.
    #[prost(message, optional, tag = "9")]
    pub measured_force: Option<EgmMeasuredForce>,
    /// The controller's utilisation, %.
    #[prost(double, optional, tag = "10")]
    pub utilization_rate: Option<f64>,
    /// The index of the current move (RobotWare 7).
    #[prost(uint32, optional, tag = "11")]
    pub move_index: Option<u32>,
    /// Collision detection (`CollisionInfo`).
    #[prost(message, optional, tag = "12")]
    pub collision_info: Option<EgmCollisionInfo>,
    /// Values from RAPID (`RAPIDfromRobot`).
    #[prost(message, optional, tag = "13")]
    pub rapid_from_robot: Option<EgmRapidData>,
}

/// What the sensor answers (`abb.egm.EgmSensor`).
#[derive(Clone, PartialEq, Message)]
pub struct EgmSensor {
    /// Sequence number, time stamp (ms), `MSGTYPE_CORRECTION`.
    #[prost(message, optional, tag = "1")]
    pub header: Option<EgmHeader>,
    /// The setpoint: joints (deg) and external joints (deg or mm).
    #[prost(message, optional, tag = "2")]
    pub planned: Option<EgmPlanned>,
    /// Speed references.
    #[prost(message, optional, tag = "3")]
    pub speed_ref: Option<EgmSpeedRef>,
    /// Values to RAPID (`RAPIDtoRobot`).
    #[prost(message, optional, tag = "4")]
    pub rapid_to_robot: Option<EgmRapidData>,
}

/// A datagram that is not an `EgmRobot`, or one that lacks what joint mode needs.
#[derive(Debug, thiserror::Error)]
pub enum EgmError {
    /// The bytes are not an `abb.egm.EgmRobot`.
    #[error("not an EgmRobot message ({0})")]
    Decode(#[from] prost::DecodeError),
    /// The message has no `header.seqno` or `header.tm`.
    #[error("EgmRobot without header.seqno and header.tm")]
    NoHeader,
    /// The header says the message is not the controller's data (`MSGTYPE_DATA`): a sensor's
    /// correction sent back, say, whose fields an `EgmRobot` would misread.
    #[error("EgmRobot with header.mtype {0}, not MSGTYPE_DATA (2)")]
    NotData(i32),
    /// The message reports no robot joints (`feedBack.joints`), or not six.
    #[error("EgmRobot reports {0} robot joints in feedBack.joints, not 6")]
    Joints(usize),
    /// A reported value is not finite.
    #[error("EgmRobot reports a value that is not finite in feedBack")]
    NotFinite,
}

/// Whether a run's joints are the EGM controller's own, by its robot model (`robot.model`
/// in `summary.json`): an ABB preset's (`irb…`, `abb_…`) are (ROS-Industrial's ABB
/// conventions, the controller's axes, zero and sign); another maker's preset is not; a URDF's
/// or an `opw` model's are what the user made them (docs/stream.md says how to check).
///
/// # Errors
/// The model is another maker's preset: its message names the model.
pub fn joint_convention(model: &str) -> Result<(), String> {
    let abb = model.starts_with("irb") || model.starts_with("abb_");
    if crate::robot::presets::preset(model).is_some() && !abb {
        return Err(format!(
            "robot.model = {model:?} is not an ABB arm: EGM streams ABB joints, and this preset's \
             joints are not an ABB controller's (plan with an ABB preset, a URDF or an opw model \
             whose joints are the controller's)"
        ));
    }
    Ok(())
}

/// What lieplan reads of an [`EgmRobot`]: its sequence number and time stamp, the robot's six
/// measured joints (deg) and its external joints (deg or mm, as many as the controller sends).
#[derive(Debug, Clone, PartialEq)]
pub struct Feedback {
    /// `header.seqno`.
    pub seqno: u32,
    /// `header.tm`, ms.
    pub tm_ms: u32,
    /// `feedBack.joints`, deg.
    pub joints_deg: [f64; 6],
    /// `feedBack.externalJoints`, deg or mm (empty when absent).
    pub external: Vec<f64>,
}

impl Feedback {
    /// Reads a datagram from the controller.
    ///
    /// # Errors
    /// [`EgmError`]: not an `EgmRobot`, no header, a header whose `mtype` is set and not
    /// `MSGTYPE_DATA`, not six joints, a value not finite.
    pub fn decode(datagram: &[u8]) -> Result<Feedback, EgmError> {
        let robot = EgmRobot::decode(datagram)?;
        let header = robot.header.ok_or(EgmError::NoHeader)?;
        let (Some(seqno), Some(tm_ms)) = (header.seqno, header.tm) else {
            return Err(EgmError::NoHeader);
        };
        if let Some(mtype) = header.mtype.filter(|&m| m != MessageType::Data as i32) {
            return Err(EgmError::NotData(mtype));
        }
        let feed_back = robot.feed_back.unwrap_or_default();
        let joints = feed_back.joints.map(|j| j.joints).unwrap_or_default();
        let joints_deg: [f64; 6] = joints
            .as_slice()
            .try_into()
            .map_err(|_| EgmError::Joints(joints.len()))?;
        let external = feed_back
            .external_joints
            .map(|j| j.joints)
            .unwrap_or_default();
        if !joints_deg.iter().chain(&external).all(|v| v.is_finite()) {
            return Err(EgmError::NotFinite);
        }
        Ok(Feedback {
            seqno,
            tm_ms,
            joints_deg,
            external,
        })
    }
}

/// The answer to one `EgmRobot`: the setpoint `joints_deg` (deg) and `external` (deg or mm;
/// none when empty), `MSGTYPE_CORRECTION`, lieplan's own `seqno` and `tm_ms`.
pub fn setpoint(seqno: u32, tm_ms: u32, joints_deg: &[f64; 6], external: &[f64]) -> Vec<u8> {
    EgmSensor {
        header: Some(EgmHeader {
            seqno: Some(seqno),
            tm: Some(tm_ms),
            mtype: Some(MessageType::Correction as i32),
        }),
        planned: Some(EgmPlanned {
            joints: Some(EgmJoints {
                joints: joints_deg.to_vec(),
            }),
            external_joints: (!external.is_empty()).then(|| EgmJoints {
                joints: external.to_vec(),
            }),
            ..EgmPlanned::default()
        }),
        ..EgmSensor::default()
    }
    .encode_to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_abb_presets_urdfs_and_opw_models_are_streamed_through_egm() {
        for ok in ["irb2400_10", "abb_1600", "irb120_3_58", "urdf", "opw"] {
            assert_eq!(joint_convention(ok), Ok(()), "{ok}");
        }
        for other in [
            "fanuc_m10ia",
            "kuka_kr6_r900_2",
            "staubli_tx40",
            "igus_rebel",
        ] {
            let e = joint_convention(other).expect_err(other);
            assert!(e.contains(other) && e.contains("not an ABB arm"), "{e}");
        }
    }

    #[test]
    fn a_setpoint_reads_back_as_sent() {
        let q = [1.5, -20.25, 30.0, 0.0, 89.999, -179.5];
        let bytes = setpoint(7, 1234, &q, &[250.0, -45.0]);
        let back = EgmSensor::decode(bytes.as_slice()).expect("decodes");
        let header = back.header.expect("header");
        assert_eq!((header.seqno, header.tm), (Some(7), Some(1234)));
        assert_eq!(header.mtype(), MessageType::Correction);
        let planned = back.planned.expect("planned");
        assert_eq!(planned.joints.expect("joints").joints, q.to_vec());
        assert_eq!(
            planned.external_joints.expect("external").joints,
            vec![250.0, -45.0]
        );
        // no external joints: the field is absent, not empty
        let bare = EgmSensor::decode(setpoint(1, 0, &q, &[]).as_slice()).expect("decodes");
        assert!(bare.planned.expect("planned").external_joints.is_none());
    }

    #[test]
    fn feedback_refuses_what_joint_mode_cannot_use() {
        let robot_of = |joints: Vec<f64>, header: bool, mtype: MessageType| {
            EgmRobot {
                header: header.then_some(EgmHeader {
                    seqno: Some(3),
                    tm: Some(40),
                    mtype: Some(mtype as i32),
                }),
                feed_back: Some(EgmFeedBack {
                    joints: Some(EgmJoints { joints }),
                    ..EgmFeedBack::default()
                }),
                ..EgmRobot::default()
            }
            .encode_to_vec()
        };
        let robot = |joints: Vec<f64>, header: bool| robot_of(joints, header, MessageType::Data);
        let ok = Feedback::decode(&robot(vec![0.0; 6], true)).expect("six joints");
        assert!(matches!(
            Feedback::decode(&robot_of(vec![0.0; 6], true, MessageType::Correction)),
            Err(EgmError::NotData(3))
        ));
        assert_eq!((ok.seqno, ok.tm_ms, ok.joints_deg), (3, 40, [0.0; 6]));
        assert!(matches!(
            Feedback::decode(&robot(vec![0.0; 6], false)),
            Err(EgmError::NoHeader)
        ));
        assert!(matches!(
            Feedback::decode(&robot(vec![0.0; 7], true)),
            Err(EgmError::Joints(7))
        ));
        let mut nan = vec![0.0; 6];
        nan[4] = f64::NAN;
        assert!(matches!(
            Feedback::decode(&robot(nan, true)),
            Err(EgmError::NotFinite)
        ));
        assert!(matches!(
            Feedback::decode(&[0xff, 0xff, 0xff]),
            Err(EgmError::Decode(_))
        ));
    }
}
