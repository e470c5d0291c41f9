//! Stability and hazard criteria for people in floodwater (SPEC §S6).

pub mod fd2320;
pub mod xia2014;
