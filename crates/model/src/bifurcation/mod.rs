//! The bifurcation engine: solution branches of the model, stable and
//! unstable, followed by numerical continuation in any scalar parameter,
//! with their special points.
//!
//! - [`palc`]: the generic core (pseudo-arclength predictor-corrector, step
//!   control, location of test-function zeros) for any `F(u, p) = 0`.
//! - [`flow`]: the flow with its monodromy from the variational equations
//!   (`stiff_step`: its implicit step on a stick).
//! - [`problems`]: the families as problems for the core: steady rotation
//!   (an equilibrium with `s0 = 0`, the orbit of the surface period with
//!   `s0 > 0`) and the limit cycles of the autonomous system (`s0 = 0`),
//!   stick-slip among them.
//!
//! - [`branch`]: the core's raw branches turned into [`Branch`]es with
//!   [`SpecialPoint`]s of a named [`SpecialKind`], and the settings.
//! - [`families`]: where branches start: the switch from a Hopf point onto
//!   the cycle family, a cycle from a settled attractor, both families over
//!   a range ([`continue_families`]).
//!
//! It is pure: no IO, no threads. It stands below `simulate` (the
//! stability of steady rotation, [`crate::stability`], is its Newton on
//! [`problems::Forced`]); what needs both, the safe operating envelope,
//! is [`crate::envelope`], above them.

pub mod branch;
pub mod families;
pub mod flow;
pub mod palc;
pub mod problems;
mod stiff_step;
pub mod torus;

pub use self::branch::{
    Branch, BranchPoint, ContinuationError, ContinuationSettings, Family, SpecialKind, SpecialPoint,
};
pub use self::families::{
    continue_families, cycle_from_run, cycle_from_state, cycles_from_hopf, steady_rotation,
    steady_rotation_at, tori_from_cycle, tori_from_hopf,
};
pub use self::problems::ParamAxis;
