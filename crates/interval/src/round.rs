//! Outward rounding helpers: one-ulp steps towards −∞ / +∞.
//!
//! With round-to-nearest the exact result `r` of a basic operation lies within half an ulp of
//! the computed `r̃`, so `down(r̃) ≤ r ≤ up(r̃)`.

/// Largest double strictly below `x` (identity on −∞ and NaN).
#[inline(always)]
pub fn down(x: f64) -> f64 {
    x.next_down()
}

/// Smallest double strictly above `x` (identity on +∞ and NaN).
#[inline(always)]
pub fn up(x: f64) -> f64 {
    x.next_up()
}
