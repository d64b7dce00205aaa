#![doc = include_str!("../README.md")]
#![warn(missing_docs)]
// `unsafe` only in `sim::simd` (one SIMD compare, one prefetch hint)
#![deny(unsafe_code)]

pub mod guidance;
pub mod plan;
pub mod report;
pub mod scene;
pub mod sim;
pub mod sweep;
pub mod verify;
