//! The brake pipe by finite elements (thesis section 1.1, eq. 1-11).
//!
//! The brake pipe is the train-long air line that both feeds the cars' reservoirs and carries
//! the brake signal as a pressure wave. It is one primitive kind, `brake_pipe`, with its own
//! spatial discretisation; the rest of the graph sees it only through its ports:
//! `end_a` (x = 0), `end_b` (x = L) and `tap[0]` ... `tap[n-1]` where the cars' valves branch off.
//!
//! # Equations
//!
//! Isothermal one-dimensional flow (eq. 5-7) in the pressure p (Pa absolute) and q = p u
//! (Pa m/s), with γ = Rg Θ = [`RT`]:
//!
//! ```text
//!   ∂p/∂t + ∂q/∂x          = RT/A · Σ ṁ_k δ(x - x_k)      (continuity, eq. 7a; the right side is
//!                                                          the thesis's -γ L: branch flows, leaks)
//!   ∂q/∂t + ∂(q²/p)/∂x + γ ∂p/∂x = γ f_b = -f_D q|q| / (2 D p)   (momentum, eq. 7b)
//! ```
//!
//! The body force is Darcy wall friction, γ f_b = -RT f_D ρ u|u| / (2D), written in p and q.
//! f_D(Re), Re = ρ|u|D/μ = |q| D / (RT μ), is the piecewise correlation of the open TPS code
//! (REFERENCES.md, "Air flow in the brake pipe"): 64/Re up to 2000, 0.000137 Re^0.717 to 4000,
//! 0.13977 Re^-0.11781 beyond, floored at 0.04 (the floor replaces the printed switch at
//! Re = 40 000 so that f_D is continuous: the two meet at Re ≈ 41 000, 0.3 % apart at 40 000).
//! The laminar branch is evaluated as 64 RT μ q / D, linear in q, so the friction term is smooth
//! at q = 0 without any regularisation; the printed branches meet within 0.4 % at Re = 2000 and 4000 (left as printed).
//!
//! # Finite elements (eq. 8-11)
//!
//! `elements` equal linear elements, linear shape functions for both p and q (eq. 8). Galerkin
//! weighting gives, per element, M^e ė^e = Q^e (eq. 9-10), assembled into M ė = Q (eq. 11) with
//! the *consistent* mass matrix h/6 [[2, 1], [1, 2]] for p and q alike (no p-q coupling, so
//! M_pq = M_qp = 0). `mass_matrix()` returns it; the integrator solves M ė = Q directly.
//!
//! *Boundary terms.* The flux term of the continuity equation is integrated by parts,
//! ∫ w ∂q/∂x dx = [w q]₀ᴸ - ∫ w' q dx, and the boundary values are replaced by the natural
//! condition that the mass flux through an end is what the components on that port put in:
//! q(0) A/RT = ṁ_a and -q(L) A/RT = ṁ_b (`io.inflow`). Consequences, all wanted:
//! - mass is conserved exactly by the semi-discrete equations: the shape functions sum to one,
//!   so d/dt ∫ p_h dx = RT/A · (sum of all port inflows and leaks), and ∫ p_h dx is exactly the
//!   trapezoid rule on the nodal pressures;
//! - a plugged end (zero inflow) is a closed end, a feed valve or an orifice to atmosphere feeds
//!   or vents it, with no special casing;
//! - for the linearised (acoustic) system the discrete energy ½∫(γ p² + q²) changes only by the
//!   work of the end flows (the momentum and continuity coupling matrices are transposes of each
//!   other), so the central Galerkin scheme is stable without artificial damping.
//!
//! The momentum equation is *not* integrated by parts: it holds at every node including the
//! ends, where it decides q_0 and q_N from the one-sided pressure gradient. q at an end is thus
//! not forced to equal the port flow; the port flow enters only where mass is counted. The
//! convective flux q²/p is interpolated linearly between its nodal values (group
//! formulation, which keeps the term conservative); friction is integrated with two-point Gauss
//! quadrature of the interpolated p and q.
//!
//! *Branches and leaks.* A tap at x_k inside element e is a point source shared by the element's
//! two nodes through the linear shape functions (thesis: "each car's branch flow is a leakage
//! shared between the two nodes of the element"), and the pressure it shows its branch is the
//! interpolated p_h(x_k) with the same weights. The weights sum to one wherever x_k lies, so mass
//! conservation stays exact for any tap positions: the taps are evenly spaced
//! (`first_tap + k tap_spacing`, one car length) or each at its own `tap_position[k]` (a train of
//! vehicles of different lengths, each tap at its vehicle's middle); the mesh stays uniform.
//! `leak_area` puts an orifice (eq. A3) to the atmosphere at every node.
//!
//! # Numerical diffusion
//!
//! Central Galerkin with a consistent mass matrix is non-dissipative, and its two-node
//! (checkerboard) modes travel at up to 3 sqrt(Rg Θ) (group velocity of the semi-discrete
//! system at kh = π). A sudden vent excites them: with no damping, ±2-3 kPa wiggles at about
//! c/(2h) run ahead of the front (measured: 300 m, 60 elements, t = 0.6 s), rates of tens of psi/s
//! that would trip rate-sensing car valves spuriously. `smoothing` adds ν ∂²e/∂x² to both
//! equations, ν = smoothing · sqrt(Rg Θ) · h, in weak form -∫ w' ν ∂e/∂x dx (natural, zero
//! diffusive flux at the ends). It conserves mass exactly, vanishes for uniform states, and
//! converges away as h → 0. The default 0.05 removes the wiggles (to about 0.1 kPa) and moves
//! the 1 % arrival of a vent wave 5 % earlier on 5 m elements; `smoothing: 0` is the thesis's
//! plain scheme.
//!
//! # States
//!
//! Interleaved by node, which keeps the Newton matrix banded: state 2i is `p[i]` (Pa, scale
//! 1e5), state 2i+1 is `q[i]` (Pa m/s, scale sqrt(RT) · 1e5 ≈ 2.9e7: in an acoustic wave
//! δq = c δp, so this weighs pressure and flux errors alike).

use crate::components::*;
use crate::physics::{orifice_flow, ATMOSPHERE_PA, PRESSURE_FLOOR_PA, RT};
use crate::units::{Dim, PSI_PA};

pub static KINDS: &[Kind] = &[brake_pipe::KIND];

/// 90 psig, the operating pressure (thesis Table 1), absolute.
const OPERATING_PRESSURE_PA: f64 = 90.0 * PSI_PA + ATMOSPHERE_PA;
/// Default of the `smoothing` parameter (see the module docs, "Numerical diffusion").
const DEFAULT_SMOOTHING: f64 = 0.05;
/// Two-point Gauss abscissae on [0, 1].
const GAUSS: [f64; 2] = [0.5 - 0.288_675_134_594_812_9, 0.5 + 0.288_675_134_594_812_9];

/// Above this Reynolds number the turbulent correlation 0.13977 Re^-0.11781 is below its floor
/// of 0.04 (it crosses it near Re = 41 000), so the floor is returned without the power.
const FRICTION_FLOOR_RE: f64 = 41_500.0;

/// Darcy friction factor of the brake-pipe model (see the module docs), Re >= 0.
pub fn darcy_friction_factor(re: f64) -> f64 {
    if re <= 2000.0 {
        64.0 / re
    } else if re <= 4000.0 {
        0.000137 * re.powf(0.717)
    } else if re >= FRICTION_FLOOR_RE {
        0.04
    } else {
        (0.13977 * re.powf(-0.11781)).max(0.04)
    }
}

/// Darcy friction factor of a pipe of relative roughness `rel_roughness` = ε/D: laminar 64/Re up to
/// Re 2000, Colebrook-White in Haaland's explicit form (Haaland 1983; White, Fluid Mechanics,
/// eq. 6.49, within 2 % of Colebrook) from 4000, and linear in Re between (transition).
pub fn haaland_friction_factor(re: f64, rel_roughness: f64) -> f64 {
    let turbulent = |re: f64| {
        let inv_sqrt = -1.8 * ((rel_roughness / 3.7).powf(1.11) + 6.9 / re).log10();
        1.0 / (inv_sqrt * inv_sqrt)
    };
    if re <= 2000.0 {
        64.0 / re
    } else if re < 4000.0 {
        let (a, b) = (64.0 / 2000.0, turbulent(4000.0));
        a + (b - a) * (re - 2000.0) / 2000.0
    } else {
        turbulent(re)
    }
}

declare_kind! {
    pub mod brake_pipe {
        name: "brake_pipe",
        doc: "Brake pipe: 1D isothermal gas dynamics in p and q = p u by linear finite elements (thesis eq. 7-11), \
              Darcy wall friction, branch flows at taps, optional nodal leakage. States p[i], q[i].",
        ports: {
            END_A = "end_a", Pneumatic, Owner, "the end at x = 0 (the head end)";
            END_B = "end_b", Pneumatic, Owner, "the end at x = L";
        },
        repeated_ports("`taps`"): {
            TAP = "tap", Pneumatic, Owner, "a branch at `tap_position[i]` or `first_tap + i tap_spacing` (a car's valve); pressure interpolated";
        },
        params: [
            param("length", Dim::LENGTH, "pipe length L from `end_a` (x = 0) to `end_b` (x = L)").positive(),
            param("elements", Dim::NONE, "number of equal linear finite elements (thesis Table 3: 150 for 1059.5 m)").non_negative(),
            param_or("diameter", Dim::LENGTH, 0.03246, "inner diameter (thesis Table 1: 3.246 cm, 1-1/4 in schedule 80)").positive(),
            param_or("viscosity", Dim::VISCOSITY, 1.95e-5, "dynamic viscosity of air (thesis Table 1: 1.95e-5 Pa s)").positive(),
            param_or(
                "friction",
                Dim::NONE,
                1.0,
                "multiplier on the wall friction factor: 1 is the model, 0 the frictionless limit (verification)",
            ).non_negative(),
            param_or(
                "roughness",
                Dim::LENGTH,
                0.0,
                "wall roughness ε: 0 uses the TPS correlation (REFERENCES.md); > 0 uses Colebrook-White (Haaland), \
                 e.g. 0.045 mm for commercial steel (White, Fluid Mechanics, Table 6.1)",
            ),
            param_or(
                "smoothing",
                Dim::NONE,
                DEFAULT_SMOOTHING,
                "numerical diffusion ν = smoothing · sqrt(Rg Θ) · element length on p and q, damping the central \
                 scheme's two-node wiggles (0: the plain Galerkin scheme of the thesis)",
            ).non_negative(),
            param_or(
                "p0",
                Dim::PRESSURE,
                OPERATING_PRESSURE_PA,
                "initial absolute pressure, uniform; the air starts at rest",
            ),
            param_or("taps", Dim::NONE, 0.0, "number of branch ports `tap[0]` ... `tap[n-1]`").non_negative(),
            param_or("first_tap", Dim::LENGTH, 0.0, "position of `tap[0]`, measured from `end_a`"),
            param_or("tap_spacing", Dim::LENGTH, 0.0, "distance between consecutive taps (one car length)"),
            param_per(
                "tap_position",
                Dim::LENGTH,
                "taps",
                "position of `tap[k]` from `end_a`, given for every tap instead of `first_tap` and `tap_spacing` \
                 (taps at uneven spacing: vehicles of different lengths)",
            ),
            param_or("leak_area", Dim::AREA, 0.0, "orifice area to the atmosphere at every node (eq. A3); 0: tight pipe"),
        ],
        repeated_states("`elements` + 1 (the nodes)"): {
            P = "p", "Pa", "absolute pressure at node i";
            Q = "q", "Pa m/s", "p u, the mass flux times RT/A, at node i";
        },
        outputs: {
            P_END_A = "p_end_a", "Pa", "pressure at end_a";
            P_END_B = "p_end_b", "Pa", "pressure at end_b";
            MASS = "mass", "kg", "air mass in the pipe";
        },
        repeated_outputs("`taps`"): {
            P_TAP = "p_tap", "Pa", "pressure at tap i: the brake-pipe pressure a car sees (the report's view along the train)";
        },
        build: build_pipe,
    }
}
use self::brake_pipe::{output, port, state};

fn build_pipe(p: &Params) -> Result<Box<dyn Component>, String> {
    let length = p.positive("length")?;
    let n_el = p.count("elements")?;
    if n_el == 0 {
        return Err("parameter `elements` must be at least 1".into());
    }
    let diameter = p.positive("diameter")?;
    let viscosity = p.positive("viscosity")?;
    let friction = p.non_negative("friction")?;
    let roughness = p.non_negative("roughness")?;
    let p0 = p.positive("p0")?;
    let n_taps = p.count("taps")?;
    let first = p.non_negative("first_tap")?;
    let spacing = p.non_negative("tap_spacing")?;
    let leak_area = p.non_negative("leak_area")?;
    let smoothing = p.non_negative("smoothing")?;
    let h = length / n_el as f64;
    let positions = tap_positions(p, n_taps, first, spacing)?;
    let mut taps = Vec::with_capacity(n_taps);
    for (k, &x) in positions.iter().enumerate() {
        // A relative slack lets a tap computed by repeated addition land on x = L.
        if x > length * (1.0 + 1e-9) {
            return Err(format!(
                "tap {k} is at {x} m, beyond the pipe `length` {length} m (check `taps`, `first_tap`, `tap_spacing`, `tap_position[{k}]`)"
            ));
        }
        let s = (x / h).min(n_el as f64);
        let e = (s.floor() as usize).min(n_el - 1);
        taps.push((e, (s - e as f64).clamp(0.0, 1.0)));
    }
    Ok(Box::new(BrakePipe {
        n_el,
        h,
        area: std::f64::consts::PI * 0.25 * diameter * diameter,
        diameter,
        viscosity,
        friction,
        rel_roughness: roughness / diameter,
        p0,
        leak_area,
        taps,
        nu: smoothing * RT.sqrt() * h,
    }))
}

/// The taps' positions from `end_a`, m: every `tap_position[k]` given, or else evenly spaced
/// from `first_tap`.
fn tap_positions(p: &Params, n_taps: usize, first: f64, spacing: f64) -> Result<Vec<f64>, String> {
    let given = p.members("tap_position");
    if given.is_empty() {
        if n_taps > 1 && spacing == 0.0 {
            return Err(format!(
                "parameter `tap_spacing` must be positive when there are {n_taps} `taps` (or give each `tap_position[k]`)"
            ));
        }
        return Ok((0..n_taps).map(|k| first + k as f64 * spacing).collect());
    }
    if first != 0.0 || spacing != 0.0 {
        return Err("give either `tap_position[k]` for every tap or `first_tap` and `tap_spacing`, not both".into());
    }
    if let Some((k, _)) = given.iter().find(|(k, _)| *k >= n_taps) {
        return Err(format!(
            "parameter `tap_position[{k}]` is given, but the pipe has {n_taps} `taps` (0 to {})",
            n_taps.saturating_sub(1)
        ));
    }
    if given.len() < n_taps {
        let k = (0..n_taps).find(|k| !given.iter().any(|(g, _)| g == k)).expect("one is missing");
        return Err(format!("parameter `tap_position[{k}]` is missing: with `tap_position`, every one of the {n_taps} `taps` needs its position"));
    }
    if let Some((k, x)) = given.iter().find(|(_, x)| !x.is_finite() || *x < 0.0) {
        return Err(format!("parameter `tap_position[{k}]` must be zero or positive, got {x}"));
    }
    Ok(given.into_iter().map(|(_, x)| x).collect())
}

/// The brake pipe component; see the module documentation.
pub struct BrakePipe {
    n_el: usize,
    /// Element length, m.
    h: f64,
    /// Bore cross-section, m².
    area: f64,
    diameter: f64,
    viscosity: f64,
    friction: f64,
    /// ε/D; 0 selects the TPS correlation.
    rel_roughness: f64,
    p0: f64,
    leak_area: f64,
    /// Per tap: element index and local coordinate ξ in [0, 1].
    taps: Vec<(usize, f64)>,
    /// Numerical diffusivity, m²/s.
    nu: f64,
}

/// State index of p at node i (2i: interleaved by node).
#[inline]
fn ip(i: usize) -> usize {
    state::P + state::STRIDE * i
}
/// State index of q at node i (2i + 1).
#[inline]
fn iq(i: usize) -> usize {
    state::Q + state::STRIDE * i
}
/// Port index of tap k.
#[inline]
fn tap(k: usize) -> usize {
    port::TAP + port::STRIDE * k
}

impl BrakePipe {
    pub fn nodes(&self) -> usize {
        self.n_el + 1
    }
    pub fn element_length(&self) -> f64 {
        self.h
    }
    pub fn area(&self) -> f64 {
        self.area
    }

    /// γ f_b = -f_D q|q| / (2 D p) at one point.
    fn wall_friction(&self, p: f64, q: f64) -> f64 {
        if self.friction == 0.0 {
            return 0.0;
        }
        let p = p.max(PRESSURE_FLOOR_PA);
        let re = q.abs() * self.diameter / (RT * self.viscosity);
        // f_D q|q|; the laminar branch (64/Re) q|q| = 64 RT μ q / D is written without dividing
        // by Re, so it is exact and smooth through q = 0.
        let fqq = if re <= 2000.0 {
            64.0 * RT * self.viscosity / self.diameter * q
        } else if self.rel_roughness > 0.0 {
            haaland_friction_factor(re, self.rel_roughness) * q * q.abs()
        } else {
            darcy_friction_factor(re) * q * q.abs()
        };
        -self.friction * fqq / (2.0 * self.diameter * p)
    }

    /// The right side Q of M ė = Q, from the states and the port inflows.
    fn rhs(&self, y: &[f64], inflow: &[f64], f: &mut [f64]) {
        f.iter_mut().for_each(|v| *v = 0.0);
        let h = self.h;
        for e in 0..self.n_el {
            let (a, b) = (e, e + 1);
            let (pa, qa) = (y[ip(a)], y[iq(a)]);
            let (pb, qb) = (y[ip(b)], y[iq(b)]);
            // Continuity, integrated by parts: +∫ w' q dx; positive q carries air from a to b.
            let qm = 0.5 * (qa + qb);
            f[ip(a)] -= qm;
            f[ip(b)] += qm;
            // Momentum: -∫ w ∂(q²/p + γ p)/∂x dx, the flux linear over the element.
            let flux_a = qa * qa / pa.max(PRESSURE_FLOOR_PA) + RT * pa;
            let flux_b = qb * qb / pb.max(PRESSURE_FLOOR_PA) + RT * pb;
            let half_jump = 0.5 * (flux_b - flux_a);
            f[iq(a)] -= half_jump;
            f[iq(b)] -= half_jump;
            // Numerical diffusion -∫ w' ν ∂e/∂x dx on p and q (see `smoothing`): conservative,
            // zero for uniform p and q, it damps the two-node (checkerboard) modes.
            if self.nu > 0.0 {
                let (dp, dq) = (self.nu / h * (pb - pa), self.nu / h * (qb - qa));
                f[ip(a)] += dp;
                f[ip(b)] -= dp;
                f[iq(a)] += dq;
                f[iq(b)] -= dq;
            }
            // Friction: ∫ w γ f_b dx by two-point Gauss.
            for xi in GAUSS {
                let s = 0.5 * h * self.wall_friction(pa + xi * (pb - pa), qa + xi * (qb - qa));
                f[iq(a)] += (1.0 - xi) * s;
                f[iq(b)] += xi * s;
            }
        }
        // Natural boundary conditions and point sources: RT/A per kg/s.
        let k = RT / self.area;
        let last = self.n_el;
        f[ip(0)] += k * inflow[port::END_A];
        f[ip(last)] += k * inflow[port::END_B];
        for (t, &(e, xi)) in self.taps.iter().enumerate() {
            let m = k * inflow[tap(t)];
            f[ip(e)] += (1.0 - xi) * m;
            f[ip(e + 1)] += xi * m;
        }
        if self.leak_area > 0.0 {
            for i in 0..=last {
                f[ip(i)] += k * orifice_flow(self.leak_area, ATMOSPHERE_PA, y[ip(i)]);
            }
        }
    }

    /// Air mass in the pipe, kg: A/RT ∫ p_h dx, exact for the linear interpolation.
    fn mass(&self, y: &[f64]) -> f64 {
        let n = self.nodes();
        let inner: f64 = (1..n - 1).map(|i| y[ip(i)]).sum();
        self.area / RT * self.h * (inner + 0.5 * (y[ip(0)] + y[ip(n - 1)]))
    }
}

impl Component for BrakePipe {
    fn repeats(&self) -> Repeats {
        Repeats { ports: self.taps.len(), states: self.nodes(), outputs: self.taps.len() }
    }
    fn initial_states(&self) -> Vec<StateInit> {
        let q_scale = RT.sqrt() * 1e5;
        // In the order of the repeated group: p[i], q[i].
        (0..self.nodes()).flat_map(|_| [StateInit::new(self.p0, 1e5), StateInit::new(0.0, q_scale)]).collect()
    }
    fn mass_matrix(&self) -> Option<Vec<(usize, usize, f64)>> {
        // Consistent mass, assembled; duplicates at shared nodes merged.
        let mut m = std::collections::BTreeMap::new();
        let (diag, off) = (self.h / 3.0, self.h / 6.0);
        for e in 0..self.n_el {
            for idx in [ip, iq] {
                let (a, b) = (idx(e), idx(e + 1));
                *m.entry((a, a)).or_insert(0.0) += diag;
                *m.entry((b, b)).or_insert(0.0) += diag;
                *m.entry((a, b)).or_insert(0.0) += off;
                *m.entry((b, a)).or_insert(0.0) += off;
            }
        }
        Some(m.into_iter().map(|((r, c), v)| (r, c, v)).collect())
    }
    fn sparsity(&self) -> Option<Vec<(Out, In)>> {
        let last = self.n_el;
        let mut s =
            vec![(Out::Potential(port::END_A), In::State(ip(0))), (Out::Potential(port::END_B), In::State(ip(last)))];
        for (t, &(e, _)) in self.taps.iter().enumerate() {
            s.push((Out::Potential(tap(t)), In::State(ip(e))));
            s.push((Out::Potential(tap(t)), In::State(ip(e + 1))));
        }
        for i in 0..=last {
            for j in i.saturating_sub(1)..=(i + 1).min(last) {
                s.push((Out::Deriv(ip(i)), In::State(iq(j))));
                s.push((Out::Deriv(iq(i)), In::State(ip(j))));
                s.push((Out::Deriv(iq(i)), In::State(iq(j))));
            }
            if self.leak_area > 0.0 {
                s.push((Out::Deriv(ip(i)), In::State(ip(i))));
            }
        }
        s.push((Out::Deriv(ip(0)), In::Inflow(port::END_A)));
        s.push((Out::Deriv(ip(last)), In::Inflow(port::END_B)));
        for (t, &(e, _)) in self.taps.iter().enumerate() {
            s.push((Out::Deriv(ip(e)), In::Inflow(tap(t))));
            s.push((Out::Deriv(ip(e + 1)), In::Inflow(tap(t))));
        }
        Some(s)
    }
    fn potentials(&self, io: &mut Io) {
        let last = self.n_el;
        let (pa, pb) = (io.state(ip(0)), io.state(ip(last)));
        io.set_potential(port::END_A, pa);
        io.set_potential(port::END_B, pb);
        for (t, &(e, xi)) in self.taps.iter().enumerate() {
            let p = (1.0 - xi) * io.state(ip(e)) + xi * io.state(ip(e + 1));
            io.set_potential(tap(t), p);
        }
    }
    fn derivatives(&self, io: &mut Io) {
        let n = state::STRIDE * self.nodes();
        let inflow: Vec<f64> = (0..tap(self.taps.len())).map(|k| io.inflow(k)).collect();
        let mut f = vec![0.0; n];
        self.rhs(io.states(n), &inflow, &mut f);
        for (k, v) in f.into_iter().enumerate() {
            io.set_deriv(k, v);
        }
    }
    fn eval_outputs(&self, io: &mut Io, out: &mut [f64]) {
        let n = state::STRIDE * self.nodes();
        out[output::P_END_A] = io.p(port::END_A);
        out[output::P_END_B] = io.p(port::END_B);
        out[output::MASS] = self.mass(io.states(n));
        for k in 0..self.taps.len() {
            out[output::P_TAP + output::STRIDE * k] = io.p(tap(k));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn friction_factor_is_continuous_at_the_breakpoints() {
        for re in [2000.0, 4000.0] {
            let (lo, hi) = (darcy_friction_factor(re * (1.0 - 1e-9)), darcy_friction_factor(re * (1.0 + 1e-9)));
            // The printed correlation jumps by 0.37 % at Re = 2000 and 0.03 % at 4000.
            assert!((lo - hi).abs() / lo < 5e-3, "Re {re}: {lo} vs {hi}");
        }
        let a = darcy_friction_factor(41_500.0);
        assert!((a - 0.04).abs() < 1e-12);
        // The floor's shortcut returns what the correlation and its floor give.
        assert!(0.13977 * FRICTION_FLOOR_RE.powf(-0.11781) <= 0.04);
    }
}
