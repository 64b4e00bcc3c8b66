//! The integration tests of `mbs`, one module per file (one binary: see Cargo.toml).
//! Run one file's tests with `cargo test -p mbs --test all <file>::`.

mod body_frames;
mod contact_start;
mod dynamics;
mod dynamics_edges;
mod elements;
mod equilibrium;
mod frequency;
mod frequency_states;
mod jacobian;
mod limits;
mod maxwell;
mod model_files;
mod modes_closed_form;
mod ode_accuracy;
mod ode_chain;
mod ode_errors;
mod ode_events;
mod ode_stiff;
mod preloads;
mod streaming;
mod validation;
