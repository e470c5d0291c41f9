//! People in floodwater (SPEC §S4, §S6). This first part holds the criteria that
//! judge a person in water of a given depth and speed, as pure functions:
//!
//! - [`stability::xia2014`]: incipient velocities for sliding and toppling;
//! - [`stability::fd2320`]: the UK hazard rating and its classes;
//! - [`walking_speed`]: walking speed reduced by depth and flow.
//!
//! The agents themselves (bodies, forces, two-way coupling) come with issue 4.

pub mod stability;
pub mod walking_speed;
