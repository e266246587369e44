//! The external axes: the rotary that turns the blade and the track that carries the robot
//! base. `frames.rs`: the frames they move and the position each takes for a line
//! ([`AxesAt`]); `spline.rs`: the C² law of an axis along a line ([`AxisSpline`]);
//! `linked.rs`: the seven-axis linkage, the law θ(s), d(s) of a linked line and its speed caps
//! ([`LinkedAxes`], [`LineAxes`]).

pub mod frames;
pub mod linked;
pub mod spline;

pub use frames::{cell_from_part, facing_angle, robot_pose, track_position, AxesAt};
pub use linked::LineAxes;
