//! Which rules of a fuzzy controller fire, and how often: the statistics `armlab run --json`
//! reports per fuzzy controller and joint (the share of steps each rule fired above 1 %
//! strength, and the rules that never did), gathered from the controller's own inputs em, ėm
//! step by step.

use serde::Serialize;

use crate::fis::SugenoSystem;
use crate::sim::fuzzy::{Fuzzifier, FuzzyLaw, FuzzyParams};
use crate::sim::{ByController, ControllerKind, Lab, LabStep};

/// A rule counts as fired at a step when its strength is at least this.
pub const FIRED: f64 = 0.01;

/// One rule's share of the steps.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RuleShare {
    /// `NS·ZO → NS`: the labels of em and ėm, and the output's.
    pub rule: String,
    /// Share of the steps it fired above [`FIRED`] strength.
    pub share: f64,
}

/// One joint's rule usage over a run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointRules {
    /// The strength a rule must reach to count as fired.
    pub threshold: f64,
    /// The rules that fired, most often first.
    pub fired: Vec<RuleShare>,
    /// The rules that never fired above the threshold, in table order.
    pub never: Vec<String>,
}

/// Counts rule firings of every fuzzy controller (fuzzy + FNN, fuzzy) of a lab, per joint.
pub struct RuleCounter {
    per: ByController<Counts>,
}

struct Counts {
    /// The table's input side and its row length (labels of ėm), for the fast lookup.
    fuzzifier: Fuzzifier,
    stride: usize,
    /// The controller evaluates the built-in table, whose rule (a, b) is `a·labels + b` of
    /// `system` (the fast lookup applies); otherwise every rule is looked at.
    table: bool,
    system: SugenoSystem,
    slots: [usize; 2],
    counts: [Vec<u64>; 2],
    steps: [u64; 2],
}

impl RuleCounter {
    /// A counter for the fuzzy controllers of `lab` (none when no fuzzy controller runs).
    pub fn new(lab: &Lab) -> Self {
        let scn = lab.scenario();
        let mut per = ByController::new();
        for kind in [ControllerKind::FuzzyFnn, ControllerKind::Fuzzy] {
            let Some(run) = lab.run(kind) else { continue };
            let defs = run.controller().signals();
            let slot = |k: &str| defs.iter().position(|d| d.key == k);
            let (Some(em), Some(dem)) = (slot("em"), slot("dem")) else {
                continue;
            };
            let Some(system) = scn.fuzzy.rule_base() else {
                continue;
            };
            let n = system.rules().len();
            let law = scn.fuzzy.law();
            // The table's own parameters (an import's label count, not `labels`).
            let params: &FuzzyParams = match &law {
                FuzzyLaw::Table(p) => p,
                _ => &scn.fuzzy,
            };
            per.insert(
                kind,
                Counts {
                    table: matches!(law, FuzzyLaw::Table(_)),
                    fuzzifier: params.fuzzifier(),
                    stride: params.labels.max(3),
                    system,
                    slots: [em, dem],
                    counts: [vec![0; n], vec![0; n]],
                    steps: [0; 2],
                },
            );
        }
        RuleCounter { per }
    }

    /// Counts one step's firings (the built-in table's at most four active rules per joint; an
    /// imported system's firing rules, all of them looked at).
    pub fn push(&mut self, step: &LabStep) {
        for (kind, c) in self.per.iter_mut() {
            let Some(r) = step.get(kind) else { continue };
            let stride = c.stride;
            for j in 0..2 {
                let (em, dem) = (r.signals[c.slots[0]][j], r.signals[c.slots[1]][j]);
                if !(em.is_finite() && dem.is_finite()) {
                    continue;
                }
                if c.table {
                    // The block's four rules, counted without branches: a rule of strength 0
                    // is below FIRED, and a + 1, b + 1 are labels of the table.
                    let cell = c.fuzzifier.cell(em, dem);
                    let row = &mut c.counts[j];
                    for (di, wa) in cell.wa.into_iter().enumerate() {
                        for (dj, wb) in cell.wb.into_iter().enumerate() {
                            row[(cell.a + di) * stride + cell.b + dj] +=
                                u64::from(wa * wb >= FIRED);
                        }
                    }
                } else {
                    for f in c.system.firing(em, dem) {
                        if f.strength >= FIRED {
                            c.counts[j][f.rule] += 1;
                        }
                    }
                }
                c.steps[j] += 1;
            }
        }
    }

    /// The usage per fuzzy controller and joint.
    pub fn report(&self) -> ByController<[JointRules; 2]> {
        self.per.map(|_, c| {
            [0, 1].map(|j| {
                let steps = c.steps[j].max(1) as f64;
                let mut fired: Vec<RuleShare> = c.counts[j]
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| **n > 0)
                    .map(|(r, n)| RuleShare {
                        rule: c.system.rule_name(r),
                        share: *n as f64 / steps,
                    })
                    .collect();
                fired.sort_by(|a, b| b.share.total_cmp(&a.share));
                let never = c.counts[j]
                    .iter()
                    .enumerate()
                    .filter(|(_, n)| **n == 0)
                    .map(|(r, _)| c.system.rule_name(r))
                    .collect();
                JointRules {
                    threshold: FIRED,
                    fired,
                    never,
                }
            })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_lookup_is_the_systems_firing() {
        let p = crate::preset::parse(crate::preset::builtin("case1-m2-3").unwrap())
            .unwrap()
            .fuzzy;
        let sys = SugenoSystem::from_fuzzy(&p).unwrap();
        let n = p.labels;
        for (em, dem) in [
            (0.0, 0.0),
            (3e-3, -1e-2),
            (-0.015, 0.2),
            (1.0, -9.0),
            (0.0117, 0.05),
        ] {
            let (act, k) = p.active_rules(em, dem);
            let mut fast: Vec<(usize, f64)> =
                act[..k].iter().map(|&(a, b, w)| (a * n + b, w)).collect();
            let mut full: Vec<(usize, f64)> = sys
                .firing(em, dem)
                .iter()
                .map(|f| (f.rule, f.strength))
                .collect();
            fast.sort_by_key(|x| x.0);
            full.sort_by_key(|x| x.0);
            assert_eq!(fast.len(), full.len(), "{em} {dem}");
            for (a, b) in fast.iter().zip(&full) {
                assert_eq!(a.0, b.0);
                assert!((a.1 - b.1).abs() < 1e-12, "{a:?} {b:?}");
            }
        }
        assert_eq!(sys.rule_name(3 * n + 3), "ZO·ZO → ZO");
    }
}
