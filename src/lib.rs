#![doc = include_str!("../README.md")]
#![warn(missing_docs)]

pub mod guidance;
pub mod report;
pub mod scene;
pub mod sim;
pub mod sweep;
pub mod verify;
