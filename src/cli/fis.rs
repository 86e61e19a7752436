//! `armlab fis`: a preset's fuzzy controller, and each joint's FNN after running the preset to
//! simulated time T, as fuzzylite (`.fll`) and/or MATLAB (`.fis`) files in a folder (issue 12,
//! SPEC §10). Written like exports: the targets and `--at` are checked before anything runs,
//! then every file goes to a temporary file in the folder and is renamed into place, all or
//! nothing, never replacing a file without `--force`.
//!
//! Files, for a preset of stem `S`: `S-fuzzy`, `S-fnn1`, `S-fnn2`, each `.fll` and/or `.fis`.
//! They are in real units (em in rad, ėm in rad/s; τf in N·m, τfn in rad): evaluating one at
//! (em, ėm) gives the controller's output directly. The fuzzy file is the system the controllers
//! evaluate: the built-in table with the preset's gains folded in, or the system the preset
//! imports (`[fuzzy] file`), so exporting an imported copy gives the same file again.

use std::path::PathBuf;

use super::args::{FisArgs, FisFormat};
use super::load::load;
use super::out::{Exit, Failed, emit, warn, wrote};
use crate::files::export::{check_targets, write_files};
use crate::fis::SugenoSystem;
use crate::sim::controller::fuzzy_fnn::FuzzyFnn;
use crate::sim::fuzzy::FuzzyLaw;
use crate::sim::{ControllerKind, Lab, RunStatus, Scenario};

/// The systems' names in the files, without extension, for a preset of stem `stem`: the fuzzy
/// controller, then joint 1's and joint 2's FNN.
pub fn file_stems(stem: &str) -> [String; 3] {
    [
        format!("{stem}-fuzzy"),
        format!("{stem}-fnn1"),
        format!("{stem}-fnn2"),
    ]
}

/// The file names `armlab fis` writes for `stem` in `format`: per system, `.fll` before `.fis`.
pub fn file_names(stem: &str, format: FisFormat) -> Vec<String> {
    file_stems(stem)
        .iter()
        .flat_map(|s| format.extensions().iter().map(move |e| format!("{s}.{e}")))
        .collect()
}

/// When the networks are taken: a time in the run (s), `end` (the whole run).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum At {
    /// After running to this simulated time (s), 0 ≤ T ≤ duration.
    Time(f64),
    /// After the whole run.
    End,
}

impl At {
    /// Parses `--at`: `end`, or a number of seconds within the run of `duration_s`.
    pub fn parse(arg: &str, duration_s: f64) -> Result<At, String> {
        let arg = arg.trim();
        if arg == "end" {
            return Ok(At::End);
        }
        let t: f64 = arg.parse().map_err(|_| {
            format!(
                "--at {arg}: expected a time in seconds (0 … {}) or `end`",
                crate::fmt::num(duration_s)
            )
        })?;
        if !t.is_finite() || t < 0.0 || t > duration_s {
            return Err(format!(
                "--at {arg}: outside the run (0 … {} s; `end` for the whole run)",
                crate::fmt::num(duration_s)
            ));
        }
        Ok(At::Time(t))
    }

    /// The steps to take on `scn` to get there.
    fn steps(self, scn: &Scenario) -> u64 {
        match self {
            At::End => scn.sim.steps(),
            At::Time(t) => ((t / scn.sim.dt_s).round() as u64).min(scn.sim.steps()),
        }
    }

    /// The time in words, for the comments: `T = 12.5 s`, `T = 30 s (the end of the run)`.
    fn words(self, scn: &Scenario) -> String {
        let t = self.steps(scn) as f64 * scn.sim.dt_s;
        match self {
            At::End => format!("T = {} s (the end of the run)", crate::fmt::num(t)),
            At::Time(_) if self.steps(scn) == 0 => "T = 0 s (untrained)".to_string(),
            At::Time(_) => format!("T = {} s", crate::fmt::num(t)),
        }
    }
}

/// The three systems of a loaded scenario: the fuzzy controller the controllers evaluate, and
/// the two FNNs after `at`. [`Failed::Input`] for input that cannot be exported,
/// [`Failed::Diverged`] when fuzzy + FNN diverged before `at`.
pub fn systems(scn: &Scenario, at: At) -> Result<[SugenoSystem; 3], Failed> {
    let fuzzy = match scn.ctl.fuzzy.import() {
        Ok(Some(sys)) => SugenoSystem::clone(sys),
        Ok(None) => scn.ctl.fuzzy.system().map_err(|e| {
            format!("the fuzzy controller (fuzzy.ge, fuzzy.gde, fuzzy.gu, fuzzy.labels): {e}")
        })?,
        Err(_) => return Err(Failed::Input("fuzzy.file: not read".into())),
    };
    // Fuzzy + FNN alone: each controller drives its own plant, so the others change nothing.
    let mut s = scn.clone();
    s.lab.controllers = vec![ControllerKind::FuzzyFnn];
    let mut lab = Lab::new(s);
    let n = at.steps(scn);
    while lab.steps_taken() < n && lab.step().is_some() {}
    let run = lab.run(ControllerKind::FuzzyFnn).expect("fuzzy + FNN runs");
    if let RunStatus::Diverged { t_s, cause } = run.status() {
        return Err(Failed::Diverged(format!(
            "fuzzy + FNN diverged at t = {t_s:.3} s ({cause}), before {}: no file written",
            at.words(scn)
        )));
    }
    let ff = lab
        .controller::<FuzzyFnn>(ControllerKind::FuzzyFnn)
        .expect("fuzzy + FNN runs");
    let net = |j: usize| {
        ff.fnn()[j]
            .system()
            .and_then(|s| s.with_name(format!("armlab_fnn{}", j + 1)))
            .map_err(|e| Failed::Input(format!("joint {}'s FNN: {e}", j + 1)))
    };
    Ok([fuzzy, net(0)?, net(1)?])
}

/// The comments of each file: what it is, the preset, armlab's version, T, the units (ASCII of
/// armlab's own, for MATLAB and Octave on any locale).
pub fn comments(stem: &str, scn: &Scenario, at: At) -> [Vec<String>; 3] {
    let version = env!("CARGO_PKG_VERSION");
    let preset = format!("preset {stem} ({:?})", scn.name);
    let mut fuzzy = vec![
        format!("armlab {version}: the fuzzy controller of {preset}"),
        format!(
            "it does not learn: the same at any T; exported with {}",
            at.words(scn)
        ),
    ];
    let f = &scn.ctl.fuzzy;
    if matches!(f.law(), FuzzyLaw::Table(_)) {
        fuzzy.push(format!(
            "the built-in table in real units: Ge = {} 1/rad, Gde = {} s/rad, Gu = {} N*m folded in",
            crate::fmt::num(f.ge),
            crate::fmt::num(f.gde),
            crate::fmt::num(f.gu)
        ));
    } else {
        fuzzy.push("the system the preset imports ([fuzzy] file)".to_string());
    }
    fuzzy.push("inputs em (rad), dem (rad/s); output tau_f (N*m)".to_string());
    let net = |j: usize| {
        vec![
            format!(
                "armlab {version}: joint {}'s FNN compensator of {preset} at {}",
                j + 1,
                at.words(scn)
            ),
            format!(
                "input scaling [{}, {}] folded in; gaussmf sd = sigma / (scale * sqrt(2))",
                crate::fmt::num(scn.ctl.fnn.input_scale[0]),
                crate::fmt::num(scn.ctl.fnn.input_scale[1])
            ),
            "inputs em (rad), dem (rad/s); output tau_fn (rad), added to the reference".to_string(),
        ]
    };
    [fuzzy, net(0), net(1)]
}

/// `armlab fis`.
pub fn run(a: &FisArgs) -> Result<Exit, Failed> {
    let loaded = load(&a.preset, &a.set)?;
    let scn = &loaded.scenario;
    let at = At::parse(&a.at, scn.sim.duration_s)?;
    // Refuse a bad target before running anything.
    let names = file_names(&loaded.stem, a.format);
    let paths: Vec<PathBuf> = names.iter().map(|n| a.out.join(n)).collect();
    check_targets(&a.out, &paths, a.force)?;
    let systems = systems(scn, at)?;
    let notes = comments(&loaded.stem, scn, at);
    let mut files = Vec::with_capacity(names.len());
    for ((sys, note), stem) in systems.iter().zip(&notes).zip(file_stems(&loaded.stem)) {
        for ext in a.format.extensions() {
            let text = match *ext {
                "fll" => sys.to_fll(note),
                _ => sys.to_fis(note),
            };
            files.push((format!("{stem}.{ext}"), text.into_bytes()));
        }
    }
    let written = write_files(&a.out, &files, a.force)?;
    let status = emit(
        &crate::fmt::printable_lines(&wrote(&written)),
        Exit::Success,
    );
    // After the results, as every diagnostic.
    for sys in &systems {
        for w in tolerance_warnings(sys) {
            warn(&w);
        }
    }
    Ok(status)
}

/// fuzzylite's comparison tolerance (`fuzzylite::macheps`): it takes an input within this of a
/// vertex as on it.
pub const FUZZYLITE_MACHEPS: f64 = 1e-6;

/// Where fuzzylite will not evaluate `sys` as armlab does: inputs whose triangle and trapezoid
/// vertices are so close together that fuzzylite's absolute tolerance ([`FUZZYLITE_MACHEPS`])
/// is more than 0.1 % of their spacing (a large Ge or Gde). Near those vertices fuzzylite takes
/// the input as on the vertex; the file is still exact, and other tools read it as armlab does.
pub fn tolerance_warnings(sys: &SugenoSystem) -> Vec<String> {
    let mut out = Vec::new();
    for v in sys.inputs() {
        let mut xs: Vec<f64> = v
            .terms
            .iter()
            .flat_map(|t| match t.membership {
                crate::fis::Membership::Triangle(a, b, c) => vec![a, b, c],
                crate::fis::Membership::Trapezoid(a, b, c, d) => vec![a, b, c, d],
                crate::fis::Membership::Gaussian { .. } => vec![],
            })
            .filter(|x| x.is_finite())
            .collect();
        xs.sort_by(f64::total_cmp);
        let gap = xs
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|&g| g > 0.0)
            .fold(f64::INFINITY, f64::min);
        if gap.is_finite() && FUZZYLITE_MACHEPS > 1e-3 * gap {
            out.push(format!(
                "{}: input {}: vertices {gap:.3e} apart; fuzzylite takes an input within {} of a \
                 vertex as on it, so near its vertices fuzzylite's output differs from armlab's \
                 (the file itself is exact)",
                sys.name(),
                v.name,
                crate::fmt::num(FUZZYLITE_MACHEPS),
            ));
        }
    }
    out
}
