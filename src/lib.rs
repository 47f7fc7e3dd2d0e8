//! vtol-transition: the longitudinal dynamics of a tilt-wing VTOL aircraft through the
//! hover → forward-flight transition, analysed with Ramnath's multiple time scales.
//!
//! The crate is layered one way, data → rendering → app:
//!
//! - [`scenario`]: the TOML file format and its checks (what the user wrote).
//! - [`model`]: stability derivatives as functions of V, velocity schedules and the
//!   state matrix A(t) with its exact time derivatives (truncated Taylor jets).
//! - [`analysis`]: the decoupled scalar equation, root branches, transition and
//!   singular points, clocks, the approximations and the exact integral, gathered in
//!   one [`analysis::Solution`]. No GPU, no UI.
//! - [`render`]: wgpu renderers fed with prepared draw data; knows no equations.
//! - [`app`]: the interactive explorer wiring the two together.
//!
//! Beside them, [`export`] (the JSON of export.md) and [`summary`] (a text digest for
//! the terminal) read a solved [`analysis::Solution`] for the command line.

pub mod analysis;
pub mod app;
pub mod export;
pub mod model;
pub mod render;
pub mod scenario;
pub mod summary;
pub mod views;
