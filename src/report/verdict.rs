//! A verdict beside every cell of the paper's tables: does armlab's number agree with the
//! paper's, and if not, why.
//!
//! Each of armlab's measures that has a paper value is `≈` when it is within the measure's
//! [`Tolerance`], otherwise `departs`, with one [`Reason`] from a fixed, documented list and the
//! measurement behind it. The reasons are not asserted: each is tested against the run's own
//! per-step data (collected by [`Evidence`] while the run steps) and given only when the
//! measurement supports it; a departure no rule explains is [`Reason::Unexplained`].
//!
//! | reason | measure | given when |
//! |---|---|---|
//! | [`Reason::TorqueLimitBound`] | mse | the paper's value is below [`mse_bound`], the least mse the torque limit allows from q(0) |
//! | [`Reason::OpeningTransient`] | mse | at least [`TRANSIENT_SHARE`] of Σe² falls in the first [`OPENING_S`] |
//! | [`Reason::OpeningTorque`] | msat | msat without the first [`OPENING_S`] agrees with the paper's |
//! | [`Reason::BandFromMsse`] | ts | the joint that settles last has its band set by its own msse |
//! | [`Reason::FnnWindup`] | ts | that joint settles within [`WINDUP_GAP_S`] of the end of its FNN wind-up |
//! | [`Reason::TighterTracking`] | msse, mse | armlab is below the paper and nothing above applies |
//! | [`Reason::Coincidence`] | mse, msat, ts | within the band, but not when measured as a reason above measures it where the cell departs |
//! | [`Reason::Diverged`] | any | armlab's run has no value |

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

use crate::fmt;
use crate::report::{ControllerReport, Report};
use crate::sim::metrics::Measure;
use crate::sim::plant::Trig;
use crate::sim::scenario::PaperRow;
use crate::sim::{ByController, ControllerKind, Lab, LabStep, Scenario};

/// The opening: the first second of a run, where the error from q(0) is closed.
pub const OPENING_S: f64 = 1.0;

/// The share of Σe² in the opening above which an mse is said to measure the opening transient.
pub const TRANSIENT_SHARE: f64 = 0.9;

/// A cell this close to its band's edge (a factor 1.02 for a ratio band, 2 % of the width for
/// ts's ±0.5 s) is reported as at the edge ([`Cell::edge`]).
pub const EDGE: f64 = 0.02;

/// How close (s) a joint's settling must follow the end of its FNN wind-up (em beyond the fuzzy
/// input range ±1/Ge) for the wind-up to be its cause.
pub const WINDUP_GAP_S: f64 = 0.5;

/// The tolerance within which armlab's value of `m` agrees with the paper's (docs/reproduction.md
/// says why each).
pub fn tolerance(m: Measure) -> Tolerance {
    match m {
        Measure::Msse | Measure::Mse => Tolerance::Ratio(1.5),
        Measure::Msat => Tolerance::Ratio(1.1),
        Measure::Ts => Tolerance::Within(0.5),
    }
}

/// The paper's table unit of `m`: (factor to it, its exponent suffix, the SI unit), as its
/// tables give them (msse 1e-4 rad, mse 1e-3 rad², msat N²m², ts s).
pub fn table_unit(m: Measure) -> (f64, &'static str, &'static str) {
    match m {
        Measure::Msse => (1e4, "e-4", "rad"),
        Measure::Mse => (1e3, "e-3", "rad²"),
        Measure::Msat => (1.0, "", "N²m²"),
        Measure::Ts => (1.0, "", "s"),
    }
}

/// When armlab's value `a` agrees with the paper's `p`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tolerance {
    /// a/p within [1/f, f].
    Ratio(f64),
    /// |a − p| ≤ this (in the measure's unit).
    Within(f64),
}

impl Tolerance {
    /// True when `a` agrees with `p`.
    pub fn agrees(self, a: f64, p: f64) -> bool {
        match self {
            Tolerance::Ratio(f) => {
                let r = a / p;
                r.is_finite() && (1.0 / f..=f).contains(&r)
            }
            Tolerance::Within(d) => (a - p).abs() <= d,
        }
    }

    /// When `a` lies within [`EDGE`] of the band's edge (inside or out): how far, in words
    /// (`0.3 % inside 1/1.5`).
    pub fn edge(self, a: f64, p: f64) -> Option<String> {
        match self {
            Tolerance::Ratio(f) => {
                let r = a / p;
                if !(r.is_finite() && r > 0.0) {
                    return None;
                }
                let (edge, name) = if r < 1.0 {
                    (1.0 / f, format!("1/{}", fmt::decimals3(f)))
                } else {
                    (f, fmt::decimals3(f))
                };
                let off = if r < 1.0 { r / edge } else { edge / r };
                let side = if off >= 1.0 { "inside" } else { "outside" };
                (off.max(1.0 / off) <= 1.0 + EDGE).then(|| {
                    format!(
                        "r = {:.4}, {} % {side} the band's edge {name}",
                        r,
                        fmt::decimals3(((off.max(1.0 / off)) - 1.0) * 100.0)
                    )
                })
            }
            Tolerance::Within(d) => {
                let gap = d - (a - p).abs();
                (gap.abs() <= EDGE * 2.0 * d).then(|| {
                    format!(
                        "|armlab − paper| = {} s, {} s {} the band's edge ±{} s",
                        fmt::decimals3((a - p).abs()),
                        fmt::decimals3(gap.abs()),
                        if gap >= 0.0 { "inside" } else { "outside" },
                        fmt::decimals3(d)
                    )
                })
            }
        }
    }
}

/// The verdict on one cell.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Verdict {
    /// Within the measure's tolerance.
    #[serde(rename = "≈")]
    Agrees,
    /// Outside it.
    #[serde(rename = "departs")]
    Departs,
}

/// Why a cell departs: the documented list (docs/reproduction.md, "Verdicts").
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Reason {
    /// The paper's mse is below the least mse the torque limit allows from q(0) ([`mse_bound`]).
    TorqueLimitBound,
    /// The mse is dominated by the opening transient from q(0): what it compares is how fast
    /// each implementation closes the opening error, set by gains the paper does not give.
    OpeningTransient,
    /// msat carries the opening, where the drive works at or near the torque limit; without the
    /// opening it agrees.
    OpeningTorque,
    /// The settling band is tied to the run's own msse, so ts moves with the msse.
    BandFromMsse,
    /// ts is set by how long the FNN takes to unwind the output it built up in the opening.
    FnnWindup,
    /// armlab tracks tighter than the paper with its calibrated gains and rates.
    TighterTracking,
    /// Within the band only by a coincidence that a reason above explains away where the cell
    /// departs: the same measurement taken the way that reason takes it (msat without the
    /// opening, an mse that is the opening transient, ts in the band the paper's msse gives)
    /// lies outside the band.
    Coincidence,
    /// armlab's run diverged: it has no value.
    Diverged,
    /// No documented cause applies.
    Unexplained,
}

impl Reason {
    /// A few words for tables.
    pub fn short(self) -> &'static str {
        match self {
            Reason::TorqueLimitBound => "below the torque-limit bound",
            Reason::OpeningTransient => "opening transient",
            Reason::OpeningTorque => "opening torque",
            Reason::BandFromMsse => "band tied to its msse",
            Reason::FnnWindup => "FNN wind-up",
            Reason::TighterTracking => "tighter than the paper",
            Reason::Coincidence => "within the band by coincidence",
            Reason::Diverged => "diverged",
            Reason::Unexplained => "unexplained",
        }
    }
}

/// One cell: armlab's value, the paper's, their ratio and the verdict.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// armlab's value (SI units; null when n/a).
    pub armlab: Option<f64>,
    /// The paper's value (SI units).
    pub paper: f64,
    /// armlab / paper.
    pub ratio: Option<f64>,
    /// `≈` or `departs`.
    pub verdict: Verdict,
    /// Why it departs (null when it agrees).
    pub reason: Option<Reason>,
    /// The measurement behind the reason, in words (null when it agrees).
    pub detail: Option<String>,
    /// For [`Reason::TorqueLimitBound`]: the bound (rad²).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound: Option<f64>,
    /// Within [`EDGE`] of its band's edge, inside or out: how far, in words (absent otherwise).
    /// Such a cell keeps its verdict and is marked, since the paper's printed digits alone
    /// could move it across.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub edge: Option<String>,
}

/// The verdicts on one controller's row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Verdicts {
    /// msse, joint 1 and 2.
    pub msse: [Cell; 2],
    /// mse, joint 1 and 2.
    pub mse: [Cell; 2],
    /// msat, joint 1 and 2.
    pub msat: [Cell; 2],
    /// ts (the larger of the joints' against the paper's one figure).
    pub ts: Cell,
}

impl Verdicts {
    /// Every cell with its measure and joint (`None` for ts), in table order.
    pub fn cells(&self) -> Vec<(Measure, Option<usize>, &Cell)> {
        let mut v = Vec::with_capacity(7);
        for (m, cells) in [
            (Measure::Msse, &self.msse),
            (Measure::Mse, &self.mse),
            (Measure::Msat, &self.msat),
        ] {
            for (j, c) in cells.iter().enumerate() {
                v.push((m, Some(j), c));
            }
        }
        v.push((Measure::Ts, None, &self.ts));
        v
    }
}

// ---------------------------------------------------------------------------------------------
// The torque-limit bound on mse

/// The least mse a joint can have from the initial state when its acceleration is bounded by
/// what the torque limit allows (see [`mse_bound`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct MseBound {
    /// |e(0)| (rad).
    pub e0: f64,
    /// d|e|/dt at t = 0 (rad/s; negative when the reference moves towards q).
    pub growth0: f64,
    /// The largest rate (rad/s²) at which |e| can be bent towards zero.
    pub a: f64,
    /// When the bounding parabola reaches zero (s).
    pub t_close: f64,
    /// The bound on mse (rad²).
    pub mse: f64,
}

/// A lower bound on joint `joint`'s mse over the run of `scn`, for any controller whose torque
/// stays within ±τmax.
///
/// With e = qd − q and s = sign e(0), |e| can bend towards zero no faster than
/// `a = max s·q̈ − min s·q̈d`, the largest joint acceleration any torque in the box
/// [−τmax, τmax]² gives (M⁻¹ (τ − C q̇ − g), at q̇(0) and every q on the segment from q(0) to
/// qd(0), the corners of the box) less the reference's own acceleration over the opening.
/// So |e(t)| ≥ x(t) = |e(0)| + v t − a t²/2 (v = s ė(0)) until x reaches zero at t*, and
///
/// ```text
/// mse ≥ (1/T) ∫₀^t* x² dt,   which for v = 0 is (8/15) e(0)² √(2 e(0)/a) / T
/// ```
///
/// The velocity terms beyond q̇(0) and the disturbance are left out: both are zero at t = 0
/// and small over the ~0.1 s the bound covers (a test checks every run of the tabled cases
/// against it). `None` when the initial error is zero or nothing can reduce it.
pub fn mse_bound(scn: &Scenario, joint: usize) -> Option<MseBound> {
    let r0 = scn.trajectory.at(0.0);
    let q0 = Vector2::from(scn.initial.q_rad);
    let dq0 = Vector2::from(scn.initial.dq_rad_s);
    let e0 = r0.q[joint] - q0[joint];
    let de0 = r0.dq[joint] - dq0[joint];
    if !(e0.is_finite() && de0.is_finite()) || e0 == 0.0 {
        return None;
    }
    let s = e0.signum();
    let tmax = scn.plant.tau_max;
    let zero = Vector2::zeros();
    let mut best = f64::NEG_INFINITY;
    const GRID: usize = 20;
    for i in 0..=GRID {
        let lam = i as f64 / GRID as f64;
        let q = q0 + (r0.q - q0) * lam;
        let trig = Trig::of(&q);
        for t1 in [-tmax, tmax] {
            for t2 in [-tmax, tmax] {
                let acc = scn
                    .plant
                    .acceleration(&trig, &dq0, &Vector2::new(t1, t2), &zero);
                best = best.max(s * acc[joint]);
            }
        }
    }
    // The reference's acceleration at its least helpful over the opening.
    let min_ref = (0..=100)
        .map(|k| s * scn.trajectory.at(k as f64 * OPENING_S / 100.0).ddq[joint])
        .fold(f64::INFINITY, f64::min);
    let a = best - min_ref;
    let duration = scn.sim.steps() as f64 * scn.sim.dt_s;
    if !(a.is_finite() && a > 0.0 && duration > 0.0) {
        return None;
    }
    let x0 = e0.abs();
    let v = s * de0;
    let t = (v + (v * v + 2.0 * a * x0).sqrt()) / a;
    // ∫₀^t (x0 + v τ − a τ²/2)² dτ, expanded.
    let integral = x0 * x0 * t + x0 * v * t.powi(2) + (v * v - a * x0) * t.powi(3) / 3.0
        - a * v * t.powi(4) / 4.0
        + a * a * t.powi(5) / 20.0;
    Some(MseBound {
        e0: x0,
        growth0: v,
        a,
        t_close: t,
        mse: integral / duration,
    })
}

// ---------------------------------------------------------------------------------------------
// Evidence: what the verdicts measure, collected while the run steps

/// What one joint of one run shows, beyond the measures.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointEvidence {
    /// Samples seen.
    pub n: u64,
    /// |e(0)| (rad).
    pub e0: f64,
    /// Σ e² over the run and over the opening (rad²).
    pub sum_e2: f64,
    /// Σ e² over the first [`OPENING_S`].
    pub sum_e2_opening: f64,
    /// Σ τ² over the run (N²·m²).
    pub sum_tau2: f64,
    /// Σ τ² over the first [`OPENING_S`].
    pub sum_tau2_opening: f64,
    /// The settling band the paper's msse would give, max(band_rel·|e(0)|, band_msse·msse_paper).
    pub paper_band: Option<f64>,
    /// The last sample with |e| above [`Self::paper_band`].
    pub last_above_paper_band: Option<u64>,
    /// The last sample in which em was beyond the fuzzy input range (|Ge·em| ≥ 1).
    pub em_saturated_last: Option<u64>,
    /// The largest |τfn| (rad).
    pub tau_fn_peak: f64,
}

impl JointEvidence {
    /// Share of Σe² in the opening.
    pub fn opening_share(&self) -> Option<f64> {
        (self.sum_e2 > 0.0).then(|| self.sum_e2_opening / self.sum_e2)
    }
}

/// One run's evidence.
#[derive(Clone, Debug)]
struct RunEvidence {
    /// Slots of em and τfn in the run's signals, when it has them (fuzzy + FNN).
    em_tfn: Option<(usize, usize)>,
    paper_msse: Option<[f64; 2]>,
    joints: [JointEvidence; 2],
}

/// The per-step data the verdicts need, collected from a [`Lab`]'s steps: Σe² and Στ² in the
/// opening, the last exit from the band the paper's msse would give, and fuzzy + FNN's
/// wind-up (how long em stays beyond ±1/Ge, and the peak of τfn).
#[derive(Clone, Debug)]
pub struct Evidence {
    dt: f64,
    opening_steps: u64,
    ge: f64,
    band_rel: f64,
    band_msse: f64,
    runs: ByController<RunEvidence>,
}

impl Evidence {
    /// An empty collector for the controllers of `lab` (at t = 0).
    pub fn new(lab: &Lab) -> Self {
        let scn = lab.scenario();
        let runs = ByController::from_kinds(lab.kinds(), |k| {
            let defs = lab.run(k).map_or(&[][..], |r| r.controller().signals());
            let slot = |key: &str| defs.iter().position(|d| d.key == key);
            RunEvidence {
                em_tfn: slot("em").zip(slot("tau_fn")),
                paper_msse: crate::report::paper_row(scn, k).map(|p| p.msse),
                joints: [JointEvidence::default(); 2],
            }
        });
        Evidence {
            dt: scn.sim.dt_s,
            opening_steps: (OPENING_S / scn.sim.dt_s).round() as u64,
            ge: scn.ctl.fuzzy.ge,
            band_rel: scn.measures.band_rel,
            band_msse: scn.measures.band_msse,
            runs,
        }
    }

    /// Takes one lockstep sample.
    pub fn push(&mut self, step: &LabStep) {
        let opening = step.k < self.opening_steps;
        for (kind, run) in self.runs.iter_mut() {
            let Some(r) = step.get(kind) else { continue };
            for (j, ev) in run.joints.iter_mut().enumerate() {
                let e = r.e[j];
                let tau = r.tau[j];
                if ev.n == 0 {
                    ev.e0 = e.abs();
                    ev.paper_band = run
                        .paper_msse
                        .map(|m| (self.band_rel * ev.e0).max(self.band_msse * m[j]));
                }
                ev.n += 1;
                ev.sum_e2 += e * e;
                ev.sum_tau2 += tau * tau;
                if opening {
                    ev.sum_e2_opening += e * e;
                    ev.sum_tau2_opening += tau * tau;
                }
                if ev.paper_band.is_some_and(|b| e.abs() > b) {
                    ev.last_above_paper_band = Some(step.k);
                }
                if let Some((em, tfn)) = run.em_tfn {
                    if (self.ge * r.signals[em][j]).abs() >= 1.0 {
                        ev.em_saturated_last = Some(step.k);
                    }
                    ev.tau_fn_peak = ev.tau_fn_peak.max(r.signals[tfn][j].abs());
                }
            }
        }
    }

    /// The evidence of one joint of one controller.
    pub fn joint(&self, kind: ControllerKind, joint: usize) -> Option<&JointEvidence> {
        self.runs.get(kind).map(|r| &r.joints[joint])
    }

    /// The time of sample `k` (s).
    fn t(&self, k: u64) -> f64 {
        k as f64 * self.dt
    }
}

// ---------------------------------------------------------------------------------------------
// Judging

/// Sets the verdicts of every controller of `report` that has a paper row, from the evidence
/// of the same run.
pub fn attach(report: &mut Report, ev: &Evidence) {
    let scn = report.params.clone();
    let kinds: Vec<ControllerKind> = report.controllers.kinds().collect();
    for kind in kinds {
        let Some(c) = report.controllers.get_mut(kind) else {
            continue;
        };
        c.verdicts = c.paper.map(|p| judge(&scn, kind, c, &p, ev));
    }
}

/// The verdicts on `c` (controller `kind` of a run of `scn`) against the paper's row `p`.
///
/// One rule for every cell: it is `≈` when its value is within the band *and* each reason
/// that explains departures of its measure, measured the way that reason measures it, keeps
/// it there (msat without the opening, [`Reason::OpeningTorque`]; an mse with less than
/// [`TRANSIENT_SHARE`] of Σe² in the opening, [`Reason::OpeningTransient`]; ts in the band
/// the paper's msse gives, [`Reason::BandFromMsse`]); otherwise it departs, for the reason
/// found, or [`Reason::Coincidence`] when the band held only by what that reason explains
/// away. A cell within [`EDGE`] of its band's edge keeps its verdict and says so.
pub fn judge(
    scn: &Scenario,
    kind: ControllerKind,
    c: &ControllerReport,
    p: &PaperRow,
    ev: &Evidence,
) -> Verdicts {
    let j = |joint: usize| ev.joint(kind, joint).copied().unwrap_or_default();
    let msse = [0, 1].map(|i| {
        make_cell(
            Measure::Msse,
            c.msse[i],
            p.msse[i],
            &|a| tighter_or_unexplained(Measure::Msse, a, p.msse[i]),
            &|_| None,
        )
    });
    let mse = [0, 1].map(|i| {
        make_cell(
            Measure::Mse,
            c.mse[i],
            p.mse[i],
            &|a| why_mse(scn, i, a, p.mse[i], &j(i)),
            &|a| mse_coincidence(a, p.mse[i], &j(i)),
        )
    });
    let msat = [0, 1].map(|i| {
        make_cell(
            Measure::Msat,
            c.msat[i],
            p.msat[i],
            &|a| why_msat(scn, a, p.msat[i], &j(i), ev),
            &|a| msat_coincidence(scn, a, p.msat[i], &j(i), ev),
        )
    });
    let ts = make_cell(
        Measure::Ts,
        c.ts_max,
        p.ts,
        &|a| why_ts(scn, c, a, p.ts, [j(0), j(1)], ev),
        &|a| ts_coincidence(c, a, p.ts, [j(0), j(1)], ev),
    );
    Verdicts {
        msse,
        mse,
        msat,
        ts,
    }
}

/// One cell of measure `m`: armlab's value `a` (none when its run diverged) against the
/// paper's `pv`; `why` explains a value outside the band, `coincidence` finds a value inside it
/// that holds only by what a reason explains away elsewhere.
fn make_cell(
    m: Measure,
    a: Option<f64>,
    pv: f64,
    why: &dyn Fn(f64) -> Why,
    coincidence: &dyn Fn(f64) -> Option<Why>,
) -> Cell {
    let Some(a) = a else {
        return Cell {
            armlab: None,
            paper: pv,
            ratio: None,
            verdict: Verdict::Departs,
            reason: Some(Reason::Diverged),
            detail: Some("armlab's run diverged: no value".into()),
            bound: None,
            edge: None,
        };
    };
    let ratio = (pv != 0.0).then(|| a / pv);
    let edge = tolerance(m).edge(a, pv);
    let w = if tolerance(m).agrees(a, pv) {
        match coincidence(a) {
            None => {
                return Cell {
                    armlab: Some(a),
                    paper: pv,
                    ratio,
                    verdict: Verdict::Agrees,
                    reason: None,
                    detail: None,
                    bound: None,
                    edge,
                };
            }
            Some(w) => w,
        }
    } else {
        why(a)
    };
    Cell {
        armlab: Some(a),
        paper: pv,
        ratio,
        verdict: Verdict::Departs,
        reason: Some(w.reason),
        detail: Some(w.detail),
        bound: w.bound,
        edge,
    }
}

/// An mse within the band that is the opening transient (at least [`TRANSIENT_SHARE`] of its
/// Σe² in the opening): [`Reason::OpeningTransient`] says such an mse measures how fast the
/// opening error is closed, not tracking, so its agreement is a coincidence.
fn mse_coincidence(a: f64, p: f64, ev: &JointEvidence) -> Option<Why> {
    let s = ev.opening_share()?;
    (s >= TRANSIENT_SHARE).then(|| {
        why(
            Reason::Coincidence,
            format!(
                "{:.2}× the paper's, inside the band, but {} % of its Σe² falls in the first \
                 {OPENING_S} s: like the mse that depart as the opening transient, it measures \
                 how fast the error from q(0) is closed, not tracking",
                a / p,
                fmt::percent(s)
            ),
        )
    })
}

/// The msat of a joint without the opening (mean of τ² over the rest of the run), if the run is
/// longer than the opening.
fn steady_msat(ev: &JointEvidence, e: &Evidence) -> Option<f64> {
    let rest_steps = ev.n.saturating_sub(e.opening_steps);
    (rest_steps > 0).then(|| (ev.sum_tau2 - ev.sum_tau2_opening) / rest_steps as f64)
}

/// An msat within the band whose part without the opening lies outside it: where msat departs,
/// [`Reason::OpeningTorque`] takes the opening out, so here the opening's torque makes up the
/// difference by coincidence.
fn msat_coincidence(
    scn: &Scenario,
    a: f64,
    p: f64,
    ev: &JointEvidence,
    e: &Evidence,
) -> Option<Why> {
    let steady = steady_msat(ev, e)?;
    (!tolerance(Measure::Msat).agrees(steady, p)).then(|| {
        why(
            Reason::Coincidence,
            format!(
                "{:.2}× the paper's with the opening, but the rest of the run alone has {}, \
                 {:.2}× the paper's: the first {OPENING_S} s (at up to ±{} N·m), which the \
                 opening-torque cells leave out, makes up the difference",
                a / p,
                in_unit(Measure::Msat, steady),
                steady / p,
                fmt::decimals3(scn.plant.tau_max)
            ),
        )
    })
}

/// A ts within the band that would fall outside it in the band the paper's msse gives, when
/// its band is set by its own msse ([`Reason::BandFromMsse`]).
fn ts_coincidence(
    c: &ControllerReport,
    a: f64,
    p: f64,
    ev: [JointEvidence; 2],
    e: &Evidence,
) -> Option<Why> {
    let j = match c.ts {
        [Some(t0), Some(t1)] if t1 > t0 => 1,
        _ => 0,
    };
    let jev = &ev[j];
    jev.paper_band?;
    let t_paper = jev.last_above_paper_band.map_or(0.0, |k| e.t(k + 1));
    (!tolerance(Measure::Ts).agrees(t_paper, p)).then(|| {
        why(
            Reason::Coincidence,
            format!(
                "{} s, inside the band, but in the band the paper's msse gives joint {} settles \
                 at {} s: its ts is tied to its own msse",
                fmt::decimals3(a),
                j + 1,
                fmt::decimals3(t_paper)
            ),
        )
    })
}

/// A reason with its measurement.
struct Why {
    reason: Reason,
    detail: String,
    bound: Option<f64>,
}

fn why(reason: Reason, detail: String) -> Why {
    Why {
        reason,
        detail,
        bound: None,
    }
}

/// `0.152e-3 rad²` in the table's unit of the measure, or `2.7e-6 rad²` for a value too small
/// for it.
fn in_unit(m: Measure, v: f64) -> String {
    let (k, exp, unit) = table_unit(m);
    if (v * k).abs() >= 0.01 || v == 0.0 {
        format!("{}{exp} {unit}", fmt::sig3(v * k))
    } else {
        format!("{v:.1e} {unit}")
    }
}

fn tighter_or_unexplained(m: Measure, a: f64, p: f64) -> Why {
    if a < p {
        why(
            Reason::TighterTracking,
            format!(
                "armlab's {} is {:.2}× the paper's ({} against {}), with gains and rates \
                 calibrated once for every preset; the paper gives none",
                m.name(),
                a / p,
                in_unit(m, a),
                in_unit(m, p)
            ),
        )
    } else {
        why(
            Reason::Unexplained,
            format!("{:.2}× the paper's; no documented cause applies", a / p),
        )
    }
}

fn why_mse(scn: &Scenario, joint: usize, a: f64, p: f64, ev: &JointEvidence) -> Why {
    let share = ev.opening_share();
    if let Some(b) = mse_bound(scn, joint)
        && p < b.mse
    {
        return Why {
            reason: Reason::TorqueLimitBound,
            detail: format!(
                "the paper's {} is below {}, the least the ±{} N·m limit allows from |e(0)| = {} \
                 rad (bent towards zero at {:.1} rad/s² at most, it closes in no less than {:.0} \
                 ms){}",
                in_unit(Measure::Mse, p),
                in_unit(Measure::Mse, b.mse),
                fmt::decimals3(scn.plant.tau_max),
                fmt::decimals3(b.e0),
                b.a,
                b.t_close * 1e3,
                share.map_or(String::new(), |s| format!(
                    "; {} % of armlab's Σe² is in the first {OPENING_S} s",
                    fmt::percent(s)
                )),
            ),
            bound: Some(b.mse),
        };
    }
    if let Some(s) = share
        && s >= TRANSIENT_SHARE
    {
        let after = (ev.sum_e2 - ev.sum_e2_opening) * scn.sim.dt_s
            / (ev.n as f64 * scn.sim.dt_s).max(f64::MIN_POSITIVE);
        return why(
            Reason::OpeningTransient,
            format!(
                "{} % of Σe² falls in the first {OPENING_S} s, closing the error from q(0); the \
                 rest of the run adds {} to the mse",
                fmt::percent(s),
                in_unit(Measure::Mse, after)
            ),
        );
    }
    tighter_or_unexplained(Measure::Mse, a, p)
}

fn why_msat(scn: &Scenario, a: f64, p: f64, ev: &JointEvidence, e: &Evidence) -> Why {
    if let Some(steady) = steady_msat(ev, e) {
        let opening_part = ev.sum_tau2_opening * scn.sim.dt_s / (ev.n as f64 * scn.sim.dt_s);
        if tolerance(Measure::Msat).agrees(steady, p) {
            return why(
                Reason::OpeningTorque,
                format!(
                    "the first {OPENING_S} s (the opening, at up to ±{} N·m) brings {} of it; the \
                     rest of the run alone has {}, {:.2}× the paper's",
                    fmt::decimals3(scn.plant.tau_max),
                    in_unit(Measure::Msat, opening_part),
                    in_unit(Measure::Msat, steady),
                    steady / p
                ),
            );
        }
    }
    why(
        Reason::Unexplained,
        format!("{:.2}× the paper's; no documented cause applies", a / p),
    )
}

fn why_ts(
    scn: &Scenario,
    c: &ControllerReport,
    a: f64,
    p: f64,
    ev: [JointEvidence; 2],
    e: &Evidence,
) -> Why {
    // The joint that settles last sets ts.
    let j = match c.ts {
        [Some(t0), Some(t1)] if t1 > t0 => 1,
        _ => 0,
    };
    let jev = &ev[j];
    let floor = scn.measures.band_rel * jev.e0;
    if let Some(msse) = c.msse[j] {
        let band = scn.measures.band_msse * msse;
        if band > floor {
            let other = match (jev.paper_band, jev.last_above_paper_band) {
                (Some(b), last) => format!(
                    "; the paper's msse gives {} rad, and a ts of {} s",
                    fmt::sci3(b),
                    fmt::decimals3(last.map_or(0.0, |k| e.t(k + 1)))
                ),
                _ => String::new(),
            };
            return why(
                Reason::BandFromMsse,
                format!(
                    "joint {} settles last, into {}·msse = {} rad (above the {} % floor, {} rad), \
                     which its own steady peaks nearly reach{other}",
                    j + 1,
                    fmt::decimals3(scn.measures.band_msse),
                    fmt::sci3(band),
                    fmt::decimals3(scn.measures.band_rel * 100.0),
                    fmt::sci3(floor),
                ),
            );
        }
    }
    if let Some(k) = jev.em_saturated_last {
        let end = e.t(k + 1);
        if a >= end && a - end <= WINDUP_GAP_S {
            return why(
                Reason::FnnWindup,
                format!(
                    "joint {j1} settles last, into the {} % band ({} rad), {:.2} s after em{j1} \
                     comes back inside the fuzzy input range ±1/Ge = {} rad at {} s: τfn{j1} \
                     built up to {} rad in the opening and unwinds at the FNN's rate",
                    fmt::decimals3(scn.measures.band_rel * 100.0),
                    fmt::sci3(floor),
                    a - end,
                    fmt::decimals3(1.0 / scn.ctl.fuzzy.ge),
                    fmt::decimals3(end),
                    fmt::decimals3(jev.tau_fn_peak),
                    j1 = j + 1,
                ),
            );
        }
    }
    why(
        Reason::Unexplained,
        format!(
            "{} s against {} s; no documented cause applies",
            fmt::sig3(a),
            fmt::sig3(p)
        ),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scenario(stem: &str) -> Scenario {
        crate::preset::parse(crate::preset::builtin(stem).unwrap()).unwrap()
    }

    #[test]
    fn tolerances_are_bands() {
        let r = Tolerance::Ratio(1.5);
        assert!(r.agrees(1.5, 1.0) && r.agrees(1.0, 1.5) && r.agrees(1.0, 1.0));
        assert!(!r.agrees(1.51, 1.0) && !r.agrees(1.0, 1.51) && !r.agrees(1.0, 0.0));
        let w = Tolerance::Within(0.5);
        assert!(w.agrees(2.5, 2.0) && w.agrees(1.5, 2.0) && !w.agrees(2.51, 2.0));
    }

    /// The closed form for a start at rest: (8/15) e0² √(2 e0 / a) / T.
    #[test]
    fn the_bound_from_rest_has_its_closed_form() {
        let scn = scenario("case1-m2-3");
        let b = mse_bound(&scn, 1).unwrap();
        assert_eq!(b.e0, 0.3);
        assert!(b.growth0.abs() < 1e-12);
        let closed = 8.0 / 15.0 * 0.09 * (2.0 * 0.3 / b.a).sqrt() / 30.0;
        assert!(
            (b.mse - closed).abs() < 1e-12 * closed,
            "{} vs {closed}",
            b.mse
        );
        assert!((b.t_close - (0.6 / b.a).sqrt()).abs() < 1e-12);
        // M22 = m2 r2² + J2 = 6.92 kg·m²: about 300 N·m / M22 · (1 + coupling) ≈ 67 rad/s².
        assert!((60.0..75.0).contains(&b.a), "a = {}", b.a);
    }

    /// The bound by brute force: the parabola integrated numerically, for joint 1 too (which
    /// starts with the reference moving towards q).
    #[test]
    fn the_bound_matches_a_numerical_integral() {
        for stem in ["case1-m2-3", "case1-m2-7", "case2-b100"] {
            let scn = scenario(stem);
            for j in 0..2 {
                let b = mse_bound(&scn, j).unwrap();
                let n = 100_000;
                let h = b.t_close / n as f64;
                let sum: f64 = (0..n)
                    .map(|k| {
                        let t = (k as f64 + 0.5) * h;
                        let x = b.e0 + b.growth0 * t - 0.5 * b.a * t * t;
                        x.max(0.0).powi(2) * h
                    })
                    .sum();
                let mse = sum / 30.0;
                assert!((mse - b.mse).abs() < 1e-6 * b.mse, "{stem} j{j}");
            }
        }
    }

    #[test]
    fn no_initial_error_no_bound() {
        let mut scn = scenario("case1-m2-3");
        scn.initial.q_rad = [0.0, 0.5];
        assert!(mse_bound(&scn, 0).is_none() && mse_bound(&scn, 1).is_none());
    }
}
