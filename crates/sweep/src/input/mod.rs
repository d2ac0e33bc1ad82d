//! Inputs: sweep specs and their grid axes, parameter files and overrides,
//! wells, and drilling logs (with the one CSV reader they share). Nothing
//! here runs a case; everything here names the file and the field it
//! refuses.

pub mod axis;
pub mod csv;
pub mod log;
pub mod params_io;
pub mod spec;
pub mod well;

/// A number as a message prints it: as typed for ordinary magnitudes
/// (`120`, `0.25`), with an exponent for very small or large ones (`1e-9`,
/// not `0.000000001`).
pub fn short(x: f64) -> String {
    let a = x.abs();
    if x != 0.0 && a.is_finite() && !(1e-4..1e15).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn numbers_print_short() {
        assert_eq!(super::short(1e-9), "1e-9");
        assert_eq!(super::short(-2.5e20), "-2.5e20");
        assert_eq!(super::short(120.0), "120");
        assert_eq!(super::short(0.25), "0.25");
        assert_eq!(super::short(0.0), "0");
        assert_eq!(super::short(f64::NAN), "NaN");
    }
}
