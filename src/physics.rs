//! Gas physics shared by the pneumatic components (thesis Appendix, eq. A2-A4).
//!
//! Isothermal air: Rg = 287.05 J/(kg K), Θ = 300 K (thesis Table 1).

pub use crate::units::ATMOSPHERE_PA;

/// Specific gas constant of air, J/(kg K).
pub const GAS_CONSTANT: f64 = 287.05;
/// Isothermal temperature of the whole network, K (thesis Table 1).
pub const TEMPERATURE_K: f64 = 300.0;
/// Rg Θ, m²/s² (the square of the isothermal sound speed).
pub const RT: f64 = GAS_CONSTANT * TEMPERATURE_K;
/// Discharge coefficient of eq. A3.
pub const DISCHARGE_COEFFICIENT: f64 = 0.6;
/// Regularisation of the orifice law near r = 1, as a fraction of the mean pressure squared.
/// The relative deviation from A3 is about ε² (1 + r)² / (64 (r - 1)²): with ε = 1e-4 it is below
/// 6.3e-4 wherever |r - 1| > 1e-3 (the requirement is 1e-3; tested in `tests/orifice.rs`), and
/// the conductance at r = 1 is finite. A smaller ε is closer to A3 but stiffer near equalised
/// volumes: at 1e-5 the S-4200 suite needs about 60 % more Jacobians, for the same figures.
pub const ORIFICE_REGULARISATION: f64 = 1e-4;
/// Floor on a pressure seen by a flow law, Pa: Newton iterates may overshoot below vacuum.
pub const PRESSURE_FLOOR_PA: f64 = 1.0;

/// Mass flow (kg/s) from a volume at `p_from` into one at `p_to` through `area` (m²), eq. A3.
///
/// A3 reads ṁ = 0.6 A P_e sqrt(|r² - 1| / (Rg Θ)) sign(r - 1) with r = P_f / P_e, which is
/// 0.6 A sqrt(|P_f² - P_e²|) sign(P_f - P_e) / sqrt(Rg Θ). The square root of D = P_f² - P_e² is
/// replaced by D / (D² + δ⁴)^(1/4), δ² = ε P_mean², which is exact far from D = 0 and linear near it.
#[inline]
pub fn orifice_flow(area: f64, p_from: f64, p_to: f64) -> f64 {
    let pf = p_from.max(PRESSURE_FLOOR_PA);
    let pe = p_to.max(PRESSURE_FLOOR_PA);
    let d = pf * pf - pe * pe;
    let pm = 0.5 * (pf + pe);
    let delta2 = ORIFICE_REGULARISATION * pm * pm;
    DISCHARGE_COEFFICIENT * area * d / (d * d + delta2 * delta2).sqrt().sqrt() / RT.sqrt()
}

/// Eq. A3 exactly as printed (no regularisation), for tests and reference.
pub fn orifice_flow_a3(area: f64, p_from: f64, p_to: f64) -> f64 {
    let r = p_from / p_to;
    DISCHARGE_COEFFICIENT * area * p_to * ((r * r - 1.0).abs() / RT).sqrt() * (r - 1.0).signum()
}

/// Equivalent area of two orifices in series, eq. A4.
pub fn series_area(a_e: f64, a_f: f64) -> f64 {
    if a_e <= 0.0 || a_f <= 0.0 {
        return 0.0;
    }
    a_e * a_f / (a_e * a_e + a_f * a_f).sqrt()
}
