//! The subcommands, one module each.

pub mod compare;
pub mod excitation;
pub mod influence;
pub mod modes;
pub mod outputs;
pub mod psd;
pub mod single;
pub mod spectral;
pub mod study;
pub mod sweep;
pub mod uncertainty;
