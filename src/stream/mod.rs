//! The controllers a plan is streamed to, one protocol a file: [`egm`], ABB's Externally
//! Guided Motion (joint mode), its messages and what lieplan reads and writes of them; and
//! what is streamed, [`setpoints`]: every tick's joints and axes read from a folder of one
//! whole run (`RunFolder`), refused when its verdict is FAIL; and [`guards`], the tests of
//! what the controller reports against the run (start, cycle, lateness, deviation); and
//! [`sim`], lieplan's own simulated controller for a rehearsal (a first-order lag after a dead
//! time, speaking EGM).
//!
//! The streamer itself (a folder's ticks sent at the controller's cycle over UDP, with its
//! guards and its stop ramp) is not written yet; it is to be built on these. A protocol here
//! is a typed message layer with no socket.

pub mod egm;
pub mod guards;
pub mod limits;
pub mod ramp;
pub mod record;
pub mod session;
pub mod setpoints;
pub mod sim;
pub mod streamer;
pub mod udp;

pub use streamer::{Streamer, StreamerError};
