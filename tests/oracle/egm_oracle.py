"""The EGM oracle of tests/egm_messages.rs: ABB's message definitions as PyPI
abb-robot-client 0.4.0 compiles them (egm_pb2, proto2, package abb.egm).

Request (JSON on stdin), one of:
  {"op": "fill", "message": "EgmRobot"}: a message with every field of it and of every
      message below it set, each to a value its type alone can carry (a uint32 above 2^31,
      a uint64 above 2^32, the last value of an enum, three values in a repeated field);
      answers {"hex": its bytes}.
  {"op": "check", "message": "EgmSensor", "hex": ..., "expect_hex": ... (optional)}:
      parses the bytes (required fields enforced) and answers {"unset": the dotted names of
      the fields the message leaves unset, "unknown": the field numbers egm_pb2 does not
      know, "equal": whether it equals the message of expect_hex, "hex": its bytes as
      egm_pb2 writes them back}.
  {"op": "robot", "seqno", "tm", "joints", "external"}: an EgmRobot as a controller sends
      it (MSGTYPE_DATA, feedBack and planned joints); answers {"hex": ...}.
"""

import json
import sys

from google.protobuf.descriptor import FieldDescriptor as F
from google.protobuf import unknown_fields

from abb_robot_client._egm_protobuf import egm_pb2


def fill(msg, depth=1):
    for f in msg.DESCRIPTOR.fields:
        if f.type == F.TYPE_MESSAGE:
            fill(getattr(msg, f.name), depth + 1)
            continue
        values = [value(f, depth, k) for k in range(3 if f.is_repeated else 1)]
        if f.is_repeated:
            getattr(msg, f.name).extend(values)
        else:
            setattr(msg, f.name, values[0])
    return msg


def value(f, depth, k):
    if f.type == F.TYPE_DOUBLE:
        return (-1) ** k * (1000.0 * depth + f.number + 0.125 + k / 3.0)
    if f.type == F.TYPE_UINT32:
        return 4_000_000_000 + 100 * depth + f.number + k
    if f.type == F.TYPE_UINT64:
        return 2**40 + 100 * depth + f.number + k
    if f.type == F.TYPE_BOOL:
        return True
    if f.type == F.TYPE_ENUM:
        return f.enum_type.values[-1].number
    raise SystemExit(f"egm_oracle: no value for {f.full_name} of type {f.type}")


def unset(msg, prefix=""):
    out = []
    for f in msg.DESCRIPTOR.fields:
        name = prefix + f.name
        if f.is_repeated:
            if len(getattr(msg, f.name)) == 0:
                out.append(name)
        elif not msg.HasField(f.name):
            out.append(name)
        elif f.type == F.TYPE_MESSAGE:
            out.extend(unset(getattr(msg, f.name), name + "."))
    return out


def unknown(msg, prefix=""):
    out = [f"{prefix}#{u.field_number}" for u in unknown_fields.UnknownFieldSet(msg)]
    for f in msg.DESCRIPTOR.fields:
        if f.type == F.TYPE_MESSAGE and not f.is_repeated and msg.HasField(f.name):
            out.extend(unknown(getattr(msg, f.name), prefix + f.name + "."))
    return out


def main():
    req = json.load(sys.stdin)
    cls = getattr(egm_pb2, req.get("message", "EgmRobot"))
    if req["op"] == "fill":
        print(json.dumps({"hex": fill(cls()).SerializeToString().hex()}))
    elif req["op"] == "check":
        msg = cls()
        msg.ParseFromString(bytes.fromhex(req["hex"]))
        answer = {
            "unset": unset(msg),
            "unknown": unknown(msg),
            "hex": msg.SerializeToString().hex(),
        }
        if "expect_hex" in req:
            expect = cls()
            expect.ParseFromString(bytes.fromhex(req["expect_hex"]))
            answer["equal"] = msg == expect
        print(json.dumps(answer))
    elif req["op"] == "robot":
        msg = egm_pb2.EgmRobot()
        msg.header.seqno = req["seqno"]
        msg.header.tm = req["tm"]
        msg.header.mtype = egm_pb2.EgmHeader.MSGTYPE_DATA
        msg.feedBack.joints.joints.extend(req["joints"])
        msg.planned.joints.joints.extend(req["joints"])
        if req["external"]:
            msg.feedBack.externalJoints.joints.extend(req["external"])
            msg.planned.externalJoints.joints.extend(req["external"])
        msg.motorState.state = egm_pb2.EgmMotorState.MOTORS_ON
        msg.mciState.state = egm_pb2.EgmMCIState.MCI_RUNNING
        msg.rapidExecState.state = egm_pb2.EgmRapidCtrlExecState.RAPID_RUNNING
        print(json.dumps({"hex": msg.SerializeToString().hex()}))
    else:
        raise SystemExit(f"egm_oracle: unknown op {req['op']!r}")


if __name__ == "__main__":
    main()
