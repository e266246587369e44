//! The controllers a plan is streamed to, one protocol a file: [`egm`], ABB's Externally
//! Guided Motion (joint mode), its messages and what lieplan reads and writes of them.
//!
//! The streamer itself (a folder's ticks sent at the controller's cycle, with the guards of
//! docs/stream.md) is built on these; a protocol here is a typed message layer with no socket.

pub mod egm;
