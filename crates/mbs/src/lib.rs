//! A generic tree-structured rigid multibody engine in joint coordinates.

pub mod ode;
