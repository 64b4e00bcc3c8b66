//! Road profiles with exact derivatives, test tracks, and the kinematic excitation
//! h(t), ḣ(t), ḧ(t) seen by each tyre of a vehicle passing over them.
//!
//! This crate knows nothing about bodies, masses or models: it is geometry and
//! kinematics of the road alone.
