//! Property tests: validation and parsing never panic and always name what they refuse; the
//! fuzzy output stays within ±Gu; the FNN stays finite for bounded inputs; the applied torque
//! never exceeds tau_max. Case counts are modest so the suite stays fast in debug builds.

use armlab::preset::{self, PresetError};
use armlab::schema::{self, Key, Shape};
use armlab::sim::Scenario;
use armlab::sim::fnn::{Fnn, FnnParams, Teach};
use armlab::sim::fuzzy::FuzzyParams;
use armlab::sim::{ControllerKind, Lab};
use proptest::prelude::*;

fn nominal() -> Scenario {
    preset::parse(preset::builtin("nominal").unwrap()).unwrap()
}

/// Every number of a preset that `validate` must check, from the parameter registry: each
/// scalar key and each element of a pair (the nominal preset has no paper rows, so theirs are
/// left out).
fn slots() -> &'static [Key] {
    static SLOTS: std::sync::LazyLock<Vec<Key>> = std::sync::LazyLock::new(|| {
        let s = nominal();
        let mut out = Vec::new();
        for p in schema::all() {
            let elems: Vec<Option<usize>> = match p.shape {
                Shape::Number => vec![None],
                Shape::Pair => vec![Some(0), Some(1)],
                _ => continue,
            };
            for elem in elems {
                let k = Key { param: p, elem };
                if k.number(&s).is_some() || p.path.contains(".model.") {
                    out.push(k);
                }
            }
        }
        out
    });
    &SLOTS
}

/// Any f64, weighted towards the awkward ones.
fn nasty_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(f64::MAX),
        -1e3..1e3f64,
        any::<f64>(),
    ]
}

/// Up to six (slot, value) edits; a later edit of the same slot wins.
fn edits() -> impl Strategy<Value = Vec<(usize, f64)>> {
    prop::collection::vec((0..slots().len(), nasty_f64()), 1..6)
}

fn apply(edits: &[(usize, f64)]) -> (Scenario, Vec<(String, f64)>) {
    let mut s = nominal();
    let mut last: Vec<(usize, f64)> = Vec::new();
    for &(i, v) in edits {
        slots()[i].set_number(&mut s, v).unwrap();
        last.retain(|&(j, _)| j != i);
        last.push((i, v));
    }
    (
        s,
        last.into_iter()
            .map(|(i, v)| (slots()[i].path(), v))
            .collect(),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// validate never panics, and every non-finite value is refused by its key path.
    #[test]
    fn validation_names_every_non_finite_value(edits in edits()) {
        let (s, set) = apply(&edits);
        let problems = preset::validate(&s);
        for (key, v) in &set {
            if !v.is_finite() {
                prop_assert!(
                    problems.iter().any(|p| p.key == *key && p.message.contains("not a finite number")),
                    "{key} = {v} not refused: {problems:?}"
                );
            }
        }
        // An accepted scenario runs without panicking.
        if problems.is_empty() {
            let mut lab = Lab::new(s);
            for _ in 0..20 {
                lab.step();
            }
        }
    }

    /// Through TOML text: the same values are refused by parse, each located on its line.
    #[test]
    fn parse_refuses_and_locates_non_finite_values(edits in edits()) {
        let (s, set) = apply(&edits);
        let text = toml::to_string(&s).unwrap();
        let expect_refused = !preset::validate(&s).is_empty();
        match preset::parse(&text) {
            Ok(_) => prop_assert!(!expect_refused),
            Err(PresetError::Invalid(list)) => {
                prop_assert!(expect_refused);
                for p in &list {
                    let at = p.at.as_ref();
                    prop_assert!(at.is_some(), "{} has no location", p.key);
                    let at = at.unwrap();
                    let line = text.lines().nth(at.line - 1).unwrap().trim_end();
                    // Long lines are quoted cut, with an ellipsis.
                    match at.snippet.strip_suffix('…') {
                        Some(head) => prop_assert!(line.starts_with(head) && head.chars().count() == 120),
                        None => prop_assert_eq!(line, at.snippet.as_str()),
                    }
                }
                for (key, v) in &set {
                    if !v.is_finite() {
                        prop_assert!(list.iter().any(|p| p.key == *key), "{key} = {v}: {list:?}");
                    }
                }
            }
            Err(e) => prop_assert!(false, "unexpected syntax error: {e}\n{text}"),
        }
    }

    /// Arbitrary TOML-ish text spliced into a valid preset: parse answers, never panics, and a
    /// syntax error points inside the text.
    #[test]
    fn parse_never_panics_on_spliced_text(
        at in 0usize..4000,
        cut in 0usize..40,
        junk in "[a-z_\\[\\]{}=.,\"'#0-9 \\n\\t+-]{0,60}",
    ) {
        let base = preset::builtin("nominal").unwrap();
        let mut at = at.min(base.len());
        while !base.is_char_boundary(at) { at -= 1; }
        let mut end = (at + cut).min(base.len());
        while !base.is_char_boundary(end) { end -= 1; }
        let text = format!("{}{}{}", &base[..at], junk, &base[end..]);
        check_answer(&text)?;
    }

    /// Pure junk: the same.
    #[test]
    fn parse_never_panics_on_junk(text in "\\PC{0,200}") {
        check_answer(&text)?;
    }

    /// The fuzzy controller's output stays within ±Gu, for any input at all.
    #[test]
    fn fuzzy_output_is_within_gu(
        ge in 1e-3..1e4f64,
        gde in 1e-3..1e4f64,
        gu in 1e-3..1e6f64,
        half in 1usize..49,
        em in nasty_f64(),
        emd in nasty_f64(),
    ) {
        let f = FuzzyParams::table(ge, gde, gu, 2 * half + 1);
        let out = f.eval(em, emd);
        prop_assert!(out.is_finite(), "em={em} emd={emd} -> {out}");
        prop_assert!(out.abs() <= gu * (1.0 + 1e-12), "em={em} emd={emd} -> {out} > {gu}");
    }

    /// The FNN's output and parameters stay finite for bounded inputs and learning signals.
    #[test]
    fn fnn_stays_finite_for_bounded_inputs(
        p in 2usize..=15,
        width in 0.05..2.0f64,
        eta_w in 0.0..0.1f64,
        eta_m in 0.0..0.01f64,
        eta_sigma in 0.0..0.01f64,
        gu in 10.0..1000.0f64,
        ge in 1.0..100.0f64,
        gde in 0.1..5.0f64,
        inputs in prop::collection::vec((-1.0..1.0f64, -10.0..10.0f64), 300),
    ) {
        let params = FnnParams {
            p,
            input_scale: [1.0, 0.01],
            centre_span: [0.5, 0.5],
            width: [width, width],
            weight0: 0.0,
            eta_w,
            eta_m,
            eta_sigma,
            sigma_min: 0.05,
            enabled: true,
            update: armlab::sim::fnn::FnnUpdate::Before,
        };
        let (k1, k2) = (gu * ge, gu * gde);
        let mut fnn = Fnn::new(&params);
        for (k, &(e, de)) in inputs.iter().enumerate() {
            let teach = Teach { l: k1 * e + k2 * de, k1, k2, dt: 1e-3 };
            let out = fnn.step(e, de, &teach, &params);
            prop_assert!(out.is_finite(), "step {k}: output {out}");
            prop_assert!(fnn.is_finite(), "step {k}: parameters not finite");
        }
    }

    /// Whatever the gains, no applied torque of either controller exceeds tau_max.
    #[test]
    fn applied_torque_never_exceeds_tau_max(
        tau_max in 1.0..1000.0f64,
        kp in (0.0..1e4f64, 0.0..1e4f64),
        kv in (0.0..1e3f64, 0.0..1e3f64),
        ge in 0.1..1e3f64,
        gde in 0.01..100.0f64,
        gu in 1.0..1e5f64,
        eta_w in 0.0..10.0f64,
    ) {
        let mut s = nominal();
        s.sim.duration_s = 0.3;
        s.plant.tau_max = tau_max;
        s.ctl.computed_torque.kp = [kp.0, kp.1];
        s.ctl.computed_torque.kv = [kv.0, kv.1];
        s.ctl.fuzzy.ge = ge;
        s.ctl.fuzzy.gde = gde;
        s.ctl.fuzzy.gu = gu;
        s.ctl.fnn.eta_w = eta_w;
        s.ctl.pid.kp = [kp.0, kp.1];
        s.ctl.pid.kd = [kv.0, kv.1];
        s.lab.controllers = ControllerKind::ALL.to_vec();
        prop_assert!(preset::validate(&s).is_empty());
        let mut lab = Lab::new(s);
        let mut records = 0;
        while let Some(step) = lab.step() {
            for (kind, r) in step.records.iter() {
                {
                    records += 1;
                    for j in 0..2 {
                        prop_assert!(
                            r.tau[j].abs() <= tau_max,
                            "{kind:?} joint {} at t = {}: |{}| > {tau_max}", j + 1, step.t_s, r.tau[j]
                        );
                        if r.clamped[j] {
                            prop_assert_eq!(r.tau[j].abs(), tau_max);
                        }
                    }
                }
            }
        }
        prop_assert!(records > 0);
    }
}

/// parse returned, and a syntax error's place is inside the text.
fn check_answer(text: &str) -> Result<(), TestCaseError> {
    match preset::parse(text) {
        Ok(_) => {}
        Err(PresetError::Syntax {
            line,
            column,
            message,
            ..
        }) => {
            prop_assert!(!message.is_empty());
            prop_assert!(
                line >= 1 && line <= text.lines().count().max(1) + 1,
                "line {line}"
            );
            prop_assert!(column >= 1);
        }
        Err(PresetError::Invalid(list)) => prop_assert!(!list.is_empty()),
    }
    Ok(())
}
