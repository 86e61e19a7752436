//! Which rules of a fuzzy controller fire, and how often: the statistics `armlab run --json`
//! reports per fuzzy controller and joint (the share of steps each rule fired above 1 %
//! strength, and the rules that never did), gathered from the controller's own inputs em, ėm
//! step by step.

use serde::{Deserialize, Serialize};

use crate::fis::SugenoSystem;
use crate::sim::fuzzy::{Fuzzifier, FuzzyLaw, FuzzyParams};
use crate::sim::{ByController, ControllerKind, Lab, LabStep};

/// A rule counts as fired at a step when its strength is at least this.
pub const FIRED: f64 = 0.01;

/// One rule's share of the steps.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RuleShare {
    /// `NS·ZO → NS`: the labels of em and ėm, and the output's.
    pub rule: String,
    /// Share of the steps it fired above [`FIRED`] strength.
    pub share: f64,
}

/// One joint's rule usage over a run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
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
    /// The table's input side, for the fast lookup.
    fuzzifier: Fuzzifier,
    /// The controller evaluates the built-in table, whose rule (a, b) is
    /// [`Fuzzifier::rule`] of `system` (the fast lookup applies); otherwise every rule is looked
    /// at.
    table: bool,
    system: SugenoSystem,
    /// For the table: the rule of `system` whose antecedent is the table's rule k (an import may
    /// list the table's rules in another order).
    order: Vec<usize>,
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
            let Some(system) = scn.ctl.fuzzy.rule_base() else {
                continue;
            };
            let n = system.rules().len();
            let law = scn.ctl.fuzzy.law();
            // The table's own parameters (an import's label count, not `labels`).
            let params: &FuzzyParams = match &law {
                FuzzyLaw::Table(p) => p,
                _ => &scn.ctl.fuzzy,
            };
            let fuzzifier = params.fuzzifier();
            let mut order: Vec<usize> = (0..n).collect();
            for (r, rule) in system.rules().iter().enumerate() {
                if let Some(k) = order.get_mut(fuzzifier.rule(rule.inputs[0], rule.inputs[1])) {
                    *k = r;
                }
            }
            per.insert(
                kind,
                Counts {
                    table: matches!(law, FuzzyLaw::Table(_)),
                    fuzzifier,
                    system,
                    order,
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
            for j in 0..2 {
                let (em, dem) = (r.signals[c.slots[0]][j], r.signals[c.slots[1]][j]);
                if !(em.is_finite() && dem.is_finite()) {
                    continue;
                }
                if c.table {
                    count_cell(&c.fuzzifier, &c.order, em, dem, &mut c.counts[j]);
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

/// Counts the firings of the built-in table at (em, ėm) into `row` (one count per rule of the
/// rule base, the table's rule k at `order[k]`): the
/// block's four rules without branches (a rule of strength 0 is below [`FIRED`], and the
/// block's labels are always the table's).
#[inline]
fn count_cell(fz: &Fuzzifier, order: &[usize], em: f64, dem: f64, row: &mut [u64]) {
    let cell = fz.cell(em, dem);
    for (di, wa) in cell.wa.into_iter().enumerate() {
        for (dj, wb) in cell.wb.into_iter().enumerate() {
            row[order[fz.rule(cell.a + di, cell.b + dj)]] += u64::from(wa * wb >= FIRED);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_fast_lookup_counts_what_the_systems_firing_does() {
        let base = crate::preset::parse(crate::preset::builtin("case1-m2-3").unwrap())
            .unwrap()
            .ctl
            .fuzzy;
        // Every label count, even ones and those below 3 too (validation refuses them; the
        // library does not).
        for labels in 1..=15 {
            let p = FuzzyParams {
                labels,
                ..base.clone()
            };
            let sys = p.system().unwrap();
            let fz = p.fuzzifier();
            assert_eq!(sys.rules().len(), fz.side() * fz.side(), "labels {labels}");
            let (mut fast, mut full) = (vec![0; sys.rules().len()], vec![0; sys.rules().len()]);
            let identity: Vec<usize> = (0..sys.rules().len()).collect();
            // A grid over twice the universe, its vertices exactly, and the edges.
            let (em_max, emd_max) = (1.0 / p.ge, 1.0 / p.gde);
            let mut points = Vec::new();
            for i in -40..=40 {
                for k in -40..=40 {
                    points.push((i as f64 / 20.0 * em_max, k as f64 / 20.0 * emd_max));
                }
            }
            points.extend([(0.0, 0.0), (em_max, -emd_max), (1e9, -1e9), (-0.0, 3e-3)]);
            let mut looked = 0;
            for (em, dem) in points {
                let firing = sys.firing(em, dem);
                // Where a strength is the threshold itself, the two computations of it may
                // round to either side: such points say nothing about the lookup.
                if firing.iter().any(|f| (f.strength - FIRED).abs() < 1e-12) {
                    continue;
                }
                looked += 1;
                count_cell(&fz, &identity, em, dem, &mut fast);
                for f in firing {
                    full[f.rule] += u64::from(f.strength >= FIRED);
                }
            }
            assert!(looked > 6000, "labels {labels}: {looked} points");
            assert_eq!(fast, full, "labels {labels}");
            assert!(fast.iter().sum::<u64>() >= looked, "labels {labels}");
        }
        let sys = base.system().unwrap();
        assert_eq!(sys.rule_name(base.fuzzifier().rule(3, 3)), "ZO·ZO → ZO");
    }
}
