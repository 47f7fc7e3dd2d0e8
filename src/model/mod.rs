//! The physics: stability derivatives as rational functions of V, the velocity
//! schedule V(t), and the linearised longitudinal state matrix A(t) of paper Eq. 3.2
//! (or Eq. 4.15 for two degrees of freedom), all evaluated on jets so that every
//! time derivative is exact.

pub mod derivatives;
pub mod jet;
pub mod lanes;
pub mod schedule;
pub mod shape;
pub mod system;

pub use derivatives::{Derivative, Derivatives, Rational};
pub use jet::{Field, Jet};
pub use lanes::{LANES, Lanes};
pub use schedule::VelocityLaw;
pub use shape::{Shape, Sparsity};
pub use system::{Dof, LinearModel, Output, STATE_NAMES};
