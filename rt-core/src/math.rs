//! Transcendental functions, always from `libm` (pure Rust).
//!
//! Why not `f64::sin`: with `std` it calls the platform's C library, whose last bits differ between
//! libc versions and CPUs, so a replay on another machine could diverge. `libm` gives the same bits
//! everywhere, and works without `std`.

/// sin
#[inline]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}
/// cos
#[inline]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}
/// atan2
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    libm::atan2(y, x)
}
/// acos
#[inline]
pub fn acos(x: f64) -> f64 {
    libm::acos(x)
}
/// asin
#[inline]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}
/// sqrt (IEEE-exact everywhere, but kept here so all of rt-core's math has one home)
#[inline]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}
/// |x|
#[inline]
pub fn abs(x: f64) -> f64 {
    libm::fabs(x)
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(a: f64) -> f64 {
    use core::f64::consts::{PI, TAU};
    let mut w = libm::fmod(a + PI, TAU);
    if w <= 0.0 {
        w += TAU;
    }
    w - PI
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::f64::consts::PI;

    #[test]
    fn wrap_angle_range() {
        for k in -5..=5 {
            let a = 0.3 + k as f64 * 2.0 * PI;
            assert!((wrap_angle(a) - 0.3).abs() < 1e-12);
        }
        assert!((wrap_angle(PI) - PI).abs() < 1e-15);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-15);
    }
}
