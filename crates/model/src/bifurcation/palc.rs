//! The continuation core: pseudo-arclength continuation of any `F(u, p) =
//! 0` with its Jacobian, step-size control, and the location of the zeros
//! of test functions along the branch. It knows nothing of drill strings:
//! the families of [`super::problems`] are [`Problem`]s handed to it (as
//! BifurcationKit keeps `continuation` apart from its periodic-orbit
//! problems).
//!
//! - **Scaled unknowns.** The problem gives a scale for each unknown and
//!   for the parameter; the core works in `z~ = (u / s_u sqrt(theta / n),
//!   p / s_p sqrt(1 - theta))` so that the plain Euclidean norm is
//!   BifurcationKit's weighted arclength `theta |du|^2 / n + (1 - theta)
//!   dp^2` (theta = 0.5).
//! - **Predictor**: the secant-free tangent predictor `z + ds tau`, with
//!   `tau` the unit null vector of `[F_u F_p]` oriented along the previous
//!   one.
//! - **Corrector**: Newton on `F(z) = 0` with the pseudo-arclength equation
//!   `tau . (z - z_pred) = 0` (the hyperplane through the prediction,
//!   normal to the tangent), converged when the residual, scaled by the
//!   problem's residual scales, is below `newton_tol` (max norm), after at
//!   least one step. Damped: a step that does not lower the residual is
//!   halved (down to 1/32).
//! - **Step control** (BifurcationKit's rule): after a step converged in
//!   `it` of `max_newton` iterations, `ds <- ds (1 + 0.5 ((max_newton -
//!   it) / max_newton)^2)`, at most `ds_max`; a failed corrector, or a
//!   tangent turning by more than `max_turn_rad`, halves `ds` and retries,
//!   and the branch ends below `ds_min` with that reason. A turn that
//!   half the step does not shrink (`UNRESOLVED_TURN`), or that persists
//!   down to `64 ds_min`, is a corner of the branch (the regularised
//!   friction bends the cycles sharply where they stick). Simple, with no
//!   tuning per problem, and it has carried the branches of this model
//!   through their folds (docs/continuation.md).
//! - **Events**: each test function of the problem, and the parameter
//!   component of the tangent (a fold), is watched for a sign change
//!   between consecutive points; a change is located by the Illinois
//!   (regula falsi) method on the arclength from the previous point, each
//!   trial corrected onto the branch, until the bracket in the parameter is
//!   below `locate_tol` (in the parameter's units) or 40 trials.

mod core;
mod driver;
mod problem;

pub use driver::{continuation, continuation_with_tangent};
pub use problem::{
    End, Eval, Event, PalcSettings, Predictor, Problem, RawBranch, RawEvent, RawPoint,
};

#[cfg(test)]
mod tests;
