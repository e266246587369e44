//! Reading a URDF file's `<joint>` elements (the only part lieplan needs) with roxmltree.
//!
//! What is read, per joint: `name`, `type`, `<parent link>`, `<child link>`, `<origin xyz rpy>`
//! (m, rad; omitted: identity), `<axis xyz>` (omitted: x, as the URDF spec says; normalised),
//! `<limit lower upper velocity>` (rad, rad/s). Links are known through the joints that name
//! them; visuals, collisions, inertias, materials, transmissions and `<gazebo>` are skipped.
//! Lengths are converted to mm here. A file still holding xacro (a `xacro:` element, or a
//! `${...}` / `$(...)` expression in an attribute) is refused with
//! [`UrdfError::Xacro`]: lieplan does not evaluate macros.

use nalgebra::{IsometryMatrix3, Rotation3, Translation3, Vector3};

use super::UrdfError;
use crate::quote::quoted;

/// What a joint does, as the URDF `type` attribute says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    /// Turns about its axis within `<limit lower upper>`.
    Revolute,
    /// Turns about its axis without position limits.
    Continuous,
    /// Slides along its axis.
    Prismatic,
    /// Does not move.
    Fixed,
    /// `floating` or `planar`: several degrees of freedom.
    Other,
}

impl std::fmt::Display for JointKind {
    /// The URDF `type` (`floating or planar` for [`JointKind::Other`]).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
            JointKind::Fixed => "fixed",
            JointKind::Other => "floating or planar",
        })
    }
}

/// `<limit>` of a joint: rad and rad/s; `None` where the attribute is absent.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct JointLimit {
    /// `lower`, rad (the URDF default is 0).
    pub lower_rad: Option<f64>,
    /// `upper`, rad (the URDF default is 0).
    pub upper_rad: Option<f64>,
    /// `velocity`, rad/s.
    pub velocity_rad_s: Option<f64>,
}

/// One `<joint>` of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfJoint {
    /// `name`.
    pub name: String,
    /// `type`.
    pub kind: JointKind,
    /// `<parent link>`.
    pub parent: String,
    /// `<child link>`.
    pub child: String,
    /// `<origin>`: parent_from_joint at zero, mm.
    pub origin: IsometryMatrix3<f64>,
    /// `<axis xyz>`, unit, in the joint frame.
    pub axis: Vector3<f64>,
    /// `<limit>`, if the element is there.
    pub limit: Option<JointLimit>,
    /// Line of the `<joint>` element in the file (1-based), for messages.
    pub line: u32,
}

/// The robot of a URDF file: its name and its joints, in file order.
#[derive(Debug, Clone, PartialEq)]
pub struct UrdfRobot {
    /// `<robot name>`.
    pub name: String,
    /// Every `<joint>` directly under `<robot>`.
    pub joints: Vec<UrdfJoint>,
}

/// The line numbers of a text's byte offsets, from one pass over it: roxmltree's
/// `text_pos_at` counts from the start of the text on every call, which made reading a URDF
/// with thousands of joints quadratic in its length (issue 35).
struct Lines {
    /// Byte offset of every `\n`, in order.
    newlines: Vec<usize>,
}

impl Lines {
    fn new(text: &str) -> Lines {
        Lines {
            newlines: text
                .bytes()
                .enumerate()
                .filter(|&(_, b)| b == b'\n')
                .map(|(i, _)| i)
                .collect(),
        }
    }

    /// The 1-based line of `node`'s start: one plus the newlines before it.
    fn of(&self, node: roxmltree::Node<'_, '_>) -> u32 {
        let before = self.newlines.partition_point(|&i| i < node.range().start);
        u32::try_from(before + 1).unwrap_or(u32::MAX)
    }
}

/// The first trace of xacro in the document, as (line, what).
fn xacro_trace(doc: &roxmltree::Document<'_>, lines: &Lines) -> Option<(u32, String)> {
    for node in doc.descendants().filter(|n| n.is_element()) {
        let tag = node.tag_name();
        if tag.namespace().is_some_and(|ns| ns.contains("xacro")) {
            return Some((lines.of(node), format!("<xacro:{}>", quoted(tag.name()))));
        }
        for a in node.attributes() {
            let v = a.value();
            if v.contains("${") || v.contains("$(") {
                return Some((
                    lines.of(node),
                    format!("the expression {}=\"{}\"", quoted(a.name()), quoted(v)),
                ));
            }
        }
    }
    None
}

/// Parses the URDF `text`.
///
/// # Errors
/// [`UrdfError::Xml`] for text that is not well-formed XML, [`UrdfError::Xacro`] for xacro
/// left unexpanded, [`UrdfError::Invalid`] for a root that is not `<robot>`, a joint without
/// name, type, parent or child, or a number that does not parse or is not finite.
pub fn parse(text: &str) -> Result<UrdfRobot, UrdfError> {
    let doc = match roxmltree::Document::parse(text) {
        Ok(doc) => doc,
        Err(e) => {
            let pos = e.pos();
            // an undeclared `xacro:` prefix is the usual way a xacro file fails to parse
            if text.contains("<xacro:") {
                return Err(UrdfError::Xacro {
                    line: pos.row,
                    what: "a <xacro:...> element".to_string(),
                });
            }
            return Err(UrdfError::Xml {
                line: pos.row,
                reason: quoted(&e.to_string()),
            });
        }
    };
    let lines = Lines::new(text);
    if let Some((line, what)) = xacro_trace(&doc, &lines) {
        return Err(UrdfError::Xacro { line, what });
    }
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(UrdfError::Invalid {
            line: lines.of(root),
            reason: format!(
                "the root element is <{}>, a URDF's is <robot>",
                root.tag_name().name()
            ),
        });
    }
    let name = root.attribute("name").unwrap_or("").to_string();
    let mut joints = Vec::new();
    for node in root
        .children()
        .filter(|n| n.is_element() && n.tag_name().name() == "joint")
    {
        joints.push(joint(&lines, node)?);
    }
    Ok(UrdfRobot { name, joints })
}

fn joint(lines: &Lines, node: roxmltree::Node<'_, '_>) -> Result<UrdfJoint, UrdfError> {
    let line = lines.of(node);
    let invalid = |reason: String| UrdfError::Invalid { line, reason };
    let name = node
        .attribute("name")
        .ok_or_else(|| invalid("a <joint> has no name".to_string()))?
        .to_string();
    // the name as messages quote it
    let shown = quoted(&name);
    let kind = match node.attribute("type") {
        Some("revolute") => JointKind::Revolute,
        Some("continuous") => JointKind::Continuous,
        Some("prismatic") => JointKind::Prismatic,
        Some("fixed") => JointKind::Fixed,
        Some("floating") | Some("planar") => JointKind::Other,
        Some(other) => {
            return Err(invalid(format!(
                "joint \"{shown}\" has the unknown type \"{}\"",
                quoted(other)
            )))
        }
        None => return Err(invalid(format!("joint \"{shown}\" has no type"))),
    };
    let child_el = |tag: &str| {
        node.children()
            .find(|n| n.is_element() && n.tag_name().name() == tag)
    };
    let link_of = |tag: &str| -> Result<String, UrdfError> {
        child_el(tag)
            .and_then(|n| n.attribute("link"))
            .map(str::to_string)
            .ok_or_else(|| invalid(format!("joint \"{shown}\" has no <{tag} link=\"...\">")))
    };
    let parent = link_of("parent")?;
    let child = link_of("child")?;
    let numbers =
        |el: roxmltree::Node<'_, '_>, attr: &str| -> Result<Option<[f64; 3]>, UrdfError> {
            let Some(v) = el.attribute(attr) else {
                return Ok(None);
            };
            let parts: Vec<&str> = v.split_whitespace().collect();
            let bad = || UrdfError::Invalid {
                line: lines.of(el),
                reason: format!(
                    "joint \"{shown}\": <{} {attr}=\"{}\"> needs three finite numbers",
                    el.tag_name().name(),
                    quoted(v)
                ),
            };
            if parts.len() != 3 {
                return Err(bad());
            }
            let mut out = [0.0; 3];
            for (o, p) in out.iter_mut().zip(parts) {
                *o = p.parse::<f64>().map_err(|_| bad())?;
                if !o.is_finite() {
                    return Err(bad());
                }
            }
            Ok(Some(out))
        };
    let origin = match child_el("origin") {
        Some(el) => {
            let xyz = numbers(el, "xyz")?.unwrap_or([0.0; 3]);
            let rpy = numbers(el, "rpy")?.unwrap_or([0.0; 3]);
            IsometryMatrix3::from_parts(
                Translation3::new(xyz[0] * 1000.0, xyz[1] * 1000.0, xyz[2] * 1000.0),
                // URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z,
                // R = Rz(yaw)·Ry(pitch)·Rx(roll)
                Rotation3::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            )
        }
        None => IsometryMatrix3::identity(),
    };
    let axis = match child_el("axis") {
        Some(el) => {
            let a = numbers(el, "xyz")?
                .map(Vector3::from)
                .unwrap_or(Vector3::x());
            let n = a.norm();
            if kind != JointKind::Fixed && n < 1e-9 {
                return Err(UrdfError::Invalid {
                    line: lines.of(el),
                    reason: format!("joint \"{shown}\": <axis xyz> is the zero vector"),
                });
            }
            if n > 0.0 {
                a / n
            } else {
                Vector3::x()
            }
        }
        None => Vector3::x(),
    };
    let limit = match child_el("limit") {
        Some(el) => {
            let value = |attr: &str| -> Result<Option<f64>, UrdfError> {
                match el.attribute(attr) {
                    None => Ok(None),
                    Some(v) => match v.trim().parse::<f64>() {
                        Ok(x) if x.is_finite() => Ok(Some(x)),
                        _ => Err(UrdfError::Invalid {
                            line: lines.of(el),
                            reason: format!(
                                "joint \"{shown}\": <limit {attr}=\"{}\"> is not a finite number",
                                quoted(v)
                            ),
                        }),
                    },
                }
            };
            Some(JointLimit {
                lower_rad: value("lower")?,
                upper_rad: value("upper")?,
                velocity_rad_s: value("velocity")?,
            })
        }
        None => None,
    };
    Ok(UrdfJoint {
        name,
        kind,
        parent,
        child,
        origin,
        axis,
        limit,
        line,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// URDF's rpy is fixed-axis x, then y, then z: rpy = (90°, 0, 90°) turns x onto y, y onto
    /// z and z onto x (by hand: Rx(90°) then Rz(90°)); xyz is read in m and kept in mm.
    #[test]
    fn origins_are_rz_ry_rx_in_mm() {
        let text = "<robot name=\"r\"><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/>\
                    <child link=\"b\"/><origin xyz=\"0.1 -0.2 0.003\" rpy=\"1.5707963267948966 0 1.5707963267948966\"/>\
                    <axis xyz=\"0 0 2\"/><limit lower=\"-1\" upper=\"2\" velocity=\"3\"/></joint></robot>";
        let robot = parse(text).unwrap();
        let j = &robot.joints[0];
        let r = j.origin.rotation;
        assert!((r * Vector3::x() - Vector3::y()).norm() < 1e-15);
        assert!((r * Vector3::y() - Vector3::z()).norm() < 1e-15);
        assert!((r * Vector3::z() - Vector3::x()).norm() < 1e-15);
        assert!((j.origin.translation.vector - Vector3::new(100.0, -200.0, 3.0)).norm() < 1e-12);
        assert_eq!(j.axis, Vector3::z());
        assert_eq!(j.limit.unwrap().velocity_rad_s, Some(3.0));
        assert_eq!(j.line, 1);
    }

    /// `Lines::of` agrees with roxmltree's own `text_pos_at` on every element of a file with
    /// blank lines, CRLF endings and elements sharing a line.
    #[test]
    fn line_numbers_agree_with_roxmltree() {
        let text = "<?xml version=\"1.0\"?>\r\n\n<robot name=\"r\">\n  <link name=\"a\"/><link name=\"b\"/>\r\n\n\
                    <joint name=\"j\" type=\"fixed\">\n<parent link=\"a\"/><child link=\"b\"/></joint>\n</robot>\n";
        let doc = roxmltree::Document::parse(text).unwrap();
        let lines = Lines::new(text);
        let mut seen = 0;
        for node in doc.descendants().filter(|n| n.is_element()) {
            assert_eq!(lines.of(node), doc.text_pos_at(node.range().start).row);
            seen += 1;
        }
        assert_eq!(seen, 6);
    }

    #[test]
    fn numbers_that_do_not_parse_are_refused_with_the_line() {
        let text = "<robot>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n<origin xyz=\"0 0 nan\"/></joint></robot>";
        let e = parse(text).unwrap_err();
        assert_eq!(
            e.to_string(),
            "line 3: joint \"j\": <origin xyz=\"0 0 nan\"> needs three finite numbers"
        );
        let text = "<robot><joint name=\"j\" type=\"revolute\"><child link=\"b\"/></joint></robot>";
        let e = parse(text).unwrap_err();
        assert!(e.to_string().contains("has no <parent link="), "{e}");
    }
}
