//! The command line as clap reads it: [`Cli`], its [`Command`]s and each command's arguments,
//! with the few conversions from a flag's choice to the type the rest of armlab takes (a
//! [`MarkerArg`] to a plot marker, a [`PanelArg`] to a workbench panel, [`TuiArgs`] to the
//! workbench's own options). Every `--help` text is written here, in the doc comments.

use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};

/// armlab: a terminal lab workbench for 2-link robot-arm control.
#[derive(Debug, Parser)]
// The workbench's options belong to the bare command (and `tui`): `armlab --fps 10 run X` is
// an error, not a flag silently ignored.
#[command(name = "armlab", version, about, long_about = None, args_conflicts_with_subcommands = true)]
pub struct Cli {
    /// What to do; without one, the workbench opens on the built-in default preset.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// Options of the workbench (when no command is given).
    #[command(flatten)]
    pub tui: TuiArgs,
}

/// Options of the live workbench.
#[derive(Debug, Clone, clap::Args)]
pub struct TuiArgs {
    /// Frames drawn per second at most.
    #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=120))]
    pub fps: u32,
    /// Plot marker: braille is finest; dot or block for fonts without Braille.
    #[arg(long, value_enum, default_value_t = MarkerArg::Braille)]
    pub marker: MarkerArg,
    /// Override a preset key (repeatable): `--set plant.m2=6`, `--set computed_torque.kp=[300, 280]`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Journal every parameter change, compensator switch and reset, with its step, into FILE
    /// (JSON lines; `armlab replay FILE` reproduces the run). FILE must not exist.
    #[arg(long, value_name = "FILE", conflicts_with = "replay")]
    pub record: Option<PathBuf>,
    /// Play a recorded session back live, each change at its step.
    #[arg(long, value_name = "FILE", conflicts_with = "sweep")]
    pub replay: Option<PathBuf>,
    /// Open the robustness map of a sweep CSV (`armlab sweep … --out FILE.csv`); Enter on a
    /// cell opens that point in the workbench.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "record")]
    pub sweep: Option<PathBuf>,
}

impl TuiArgs {
    /// The workbench's options these flags give.
    pub fn options(&self) -> crate::tui::run::Options {
        crate::tui::run::Options {
            fps: self.fps,
            marker: self.marker.marker(),
            set: self.set.clone(),
            record: self.record.clone(),
            replay: self.replay.clone(),
            sweep: self.sweep.clone(),
        }
    }
}

/// Plot markers offered on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MarkerArg {
    /// Braille patterns (2×4 dots a cell).
    Braille,
    /// A plain dot a cell.
    Dot,
    /// Half blocks.
    Block,
}

impl MarkerArg {
    /// The plot marker of this choice.
    pub fn marker(self) -> ratatui::symbols::Marker {
        use ratatui::symbols::Marker;
        match self {
            MarkerArg::Braille => Marker::Braille,
            MarkerArg::Dot => Marker::Dot,
            MarkerArg::Block => Marker::HalfBlock,
        }
    }
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Replay a preset headless and print its measures beside the paper's.
    Run(RunArgs),
    /// Run the three tabled presets and print the paper's Tables 2–4 beside armlab's.
    Paper {
        /// Print JSON instead of tables.
        #[arg(long)]
        json: bool,
    },
    /// Run a preset over a grid of parameter values and/or Monte Carlo draws, in parallel:
    /// one CSV row of measures per run.
    Sweep(SweepArgs),
    /// Search a controller's gains for the least objective (msse, mse, msat, weighted sums,
    /// over several scenarios) with Nelder-Mead, CMA-ES or particle swarm; write the tuned
    /// preset, and with --history one CSV row per evaluation.
    Tune(TuneArgs),
    /// Open the live workbench on a preset.
    Tui {
        /// A preset file or built-in stem; the default is case1-m2-3.
        preset: Option<String>,
        /// Workbench options.
        #[command(flatten)]
        args: TuiArgs,
    },
    /// Replay a recorded session (`tui --record`) or an export's sidecar headless: the same
    /// changes at the same steps, the same measures bit for bit.
    Replay(ReplayArgs),
    /// Print the workbench as it looks, paused, at simulated time T: plain text, or ANSI colours.
    Frame(FrameArgs),
    /// Render a preset's figures (positions, errors, torques, learning curve, rule surface, FNN)
    /// as SVG and/or PNG files into a folder; --paper for the three tabled cases and tables.md;
    /// --sweep for a sweep CSV's robustness maps or distribution.
    Figures(FiguresArgs),
    /// Write the fuzzy controller and each joint's FNN (after running the preset to --at T) as
    /// fuzzylite .fll and/or MATLAB .fis files into a folder: <stem>-fuzzy, <stem>-fnn1,
    /// <stem>-fnn2.
    Fis(FisArgs),
}

/// `armlab run PRESET …`.
#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    /// A preset file, or the stem of a built-in preset (e.g. case1-m2-3).
    pub preset: String,
    /// Override a preset key (repeatable): `--set plant.m2=6`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write per-step CSV files and a metadata sidecar into this folder.
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// Replace existing export files.
    #[arg(long, requires = "export")]
    pub force: bool,
    /// Threads to step the controllers on (default: the cores, one per controller at most).
    ///
    /// 1 steps them in lockstep on one thread, which takes the least CPU; more run groups of
    /// them side by side, which takes the least time. The results are the same bit for bit.
    /// Not with --export, which records the lockstep steps.
    #[arg(
        long,
        value_name = "J",
        value_parser = clap::value_parser!(u16).range(1..=1024),
        conflicts_with = "export"
    )]
    pub jobs: Option<u16>,
}

/// `armlab replay FILE …`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReplayArgs {
    /// A journal (`tui --record FILE`) or an export sidecar (`*.meta.json`).
    pub file: PathBuf,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Also write the CSV files and sidecar an `e` export at the session's last step writes.
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// Replace existing export files.
    #[arg(long, requires = "export")]
    pub force: bool,
}

/// `armlab frame PRESET …`.
#[derive(Debug, Clone, clap::Args)]
pub struct FrameArgs {
    /// A preset file or built-in stem.
    pub preset: String,
    /// Override a preset key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Simulated time of the frame (s).
    #[arg(long, value_name = "T", default_value_t = 0.0)]
    pub at: f64,
    /// Terminal size, columns x rows (60x20 … 400x200).
    #[arg(long, value_name = "WxH", default_value = "120x40")]
    pub size: String,
    /// Colours: none (plain text), 16, 256 or truecolor (ANSI escapes).
    #[arg(long, value_enum, default_value_t = ColorArg::None)]
    pub color: ColorArg,
    /// The focused panel (at small sizes, the tab shown; `rules` or `surface` share a slot).
    #[arg(long, value_enum, default_value_t = PanelArg::Errors)]
    pub focus: PanelArg,
    /// The selected joint (1 or 2): the surface, rules and FNN panels show it.
    #[arg(long, value_name = "J", default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=2))]
    pub joint: u8,
    /// A reference run to compare against (a preset file or built-in stem), run to the same
    /// time (or to its end): its errors dim behind the live ones, ref and Δ % in the measures.
    #[arg(long, value_name = "PRESET")]
    pub reference: Option<String>,
    /// Override a key of the reference's preset (repeatable; needs --reference).
    #[arg(
        long = "reference-set",
        value_name = "KEY=VALUE",
        requires = "reference"
    )]
    pub reference_set: Vec<String>,
}

/// `armlab figures …`.
#[derive(Debug, Clone, clap::Args)]
pub struct FiguresArgs {
    /// A preset file or built-in stem (not with --paper, --sweep or --tune).
    #[arg(required_unless_present_any = ["paper", "sweep", "tune"], conflicts_with_all = ["paper", "sweep", "tune"])]
    pub preset: Option<String>,
    /// Override a preset key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with_all = ["paper", "sweep", "tune"])]
    pub set: Vec<String>,
    /// The three tabled presets with every controller, tables.md (the verdict tables), and the
    /// paper's figure set: per case, controller and joint, the position and error of every
    /// preset of the case overlaid (paper-case1-…, paper-case2-…), drawn for print.
    #[arg(long, conflicts_with_all = ["sweep", "tune"])]
    pub paper: bool,
    /// A tune's history (`armlab tune … --history FILE.csv`, its sidecar beside it): the
    /// objective against the evaluation with the best so far, and the varied keys' paths.
    #[arg(long, value_name = "FILE.csv", conflicts_with = "sweep")]
    pub tune: Option<PathBuf>,
    /// A sweep CSV (`armlab sweep … --out FILE.csv`, its sidecar beside it): the msse maps
    /// per controller and computed torque over fuzzy + FNN, or the Monte Carlo distribution.
    #[arg(long, value_name = "FILE.csv")]
    pub sweep: Option<PathBuf>,
    /// The folder to write into (it must exist).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// File format.
    #[arg(long, value_enum, default_value_t = FigureFormat::Svg)]
    pub format: FigureFormat,
    /// Figure size in pixels, width x height (480x360 … 4000x4000).
    #[arg(long, value_name = "WxH", default_value = "1200x800")]
    pub size: String,
    /// Replace existing files.
    #[arg(long)]
    pub force: bool,
}

/// `armlab fis PRESET …`.
#[derive(Debug, Clone, clap::Args)]
pub struct FisArgs {
    /// A preset file or built-in stem.
    pub preset: String,
    /// Override a preset key (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// When the FNNs are taken: simulated time in seconds (0: untrained), or `end` (after
    /// the whole run). The fuzzy controller does not learn.
    #[arg(
        long,
        value_name = "T|end",
        default_value = "0",
        allow_hyphen_values = true
    )]
    pub at: String,
    /// File format: fuzzylite (fll), MATLAB (fis), or both.
    #[arg(long, value_enum, default_value_t = FisFormat::Both)]
    pub format: FisFormat,
    /// The folder to write into (it must exist).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Replace existing files.
    #[arg(long)]
    pub force: bool,
}

/// `armlab sweep PRESET …`: run a preset over a grid of values and/or Monte Carlo draws.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct SweepArgs {
    /// `merge`: join shards into one CSV.
    #[command(subcommand)]
    pub command: Option<SweepCommand>,
    /// A preset file, or the stem of a built-in preset (e.g. case1-m2-3).
    #[arg(required = true)]
    pub preset: Option<String>,
    /// Vary a key over START:STOP:N (N values, both ends included) or a list v1,v2,…
    /// (repeatable: the grid is the product, the last flag changing fastest).
    #[arg(long = "vary", value_name = "KEY=START:STOP:N|KEY=v1,v2,…")]
    pub vary: Vec<String>,
    /// Monte Carlo: this many draws per grid point (needs --dist).
    #[arg(long, value_name = "N", requires = "dist")]
    pub samples: Option<u64>,
    /// The Monte Carlo seed (default 0); run i's seed is derived from (S, i).
    #[arg(long, value_name = "S", requires = "samples")]
    pub seed: Option<u64>,
    /// Draw a key from uniform(a,b), normal(mu,sd) or pct(±P) of the base value (repeatable).
    #[arg(long = "dist", value_name = "KEY=LAW", requires = "samples")]
    pub dist: Vec<String>,
    /// Override a preset key for every run (repeatable): `--set sim.duration_s=10`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// The controllers to run (sets lab.controllers): `--controllers fuzzy_fnn,computed_torque`.
    #[arg(long, value_name = "A,B,…")]
    pub controllers: Option<String>,
    /// Runs at once (default: the number of cores).
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub jobs: Option<u16>,
    /// The CSV to write (its sidecar is FILE.meta.json beside it).
    #[arg(long, value_name = "FILE.csv", required = true)]
    pub out: Option<PathBuf>,
    /// Continue an interrupted sweep: check the sidecar's spec, run only the missing runs.
    #[arg(long, conflicts_with = "force")]
    pub resume: bool,
    /// Replace an existing --out.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// No progress on standard error.
    #[arg(long)]
    pub quiet: bool,
    /// Run only the runs whose index is ≡ I (mod N), for job arrays; join with `sweep merge`.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
}

/// `armlab tune PRESET --vary KEY=LO:HI … --out TUNED.toml`.
#[derive(Debug, Clone, clap::Args)]
pub struct TuneArgs {
    /// A preset file, or the stem of a built-in preset (e.g. case1-m2-3).
    pub preset: String,
    /// A key to tune and its range (repeatable): `--vary fuzzy.ge=10:200`. A range with
    /// LO > 0 and HI/LO ≥ 100 is searched on a log scale.
    #[arg(long = "vary", value_name = "KEY=LO:HI", required = true)]
    pub vary: Vec<String>,
    /// The tuned preset to write (its comments say how it was found).
    #[arg(long, value_name = "TUNED.toml")]
    pub out: PathBuf,
    /// What to minimise, of the controller's measures: msse, mse, msat, tv (the worse joint's;
    /// msse[1] for one joint) and weighted sums: `msse+1e-6*msat`.
    #[arg(long, value_name = "EXPR", default_value = "msse")]
    pub objective: String,
    /// The controller whose keys vary and whose measures count (default: the one whose table
    /// the first --vary key is in).
    #[arg(long, value_name = "KIND")]
    pub controller: Option<String>,
    /// Run only that controller in the evaluations (the others do not change its measures).
    #[arg(long)]
    pub alone: bool,
    /// Evaluate every candidate on each of these values too (repeatable: the scenarios are the
    /// product): `--over plant.m2=1,3,7`.
    #[arg(long = "over", value_name = "KEY=v1,v2,…")]
    pub over: Vec<String>,
    /// How the scenarios' objectives become one: the worst or the mean.
    #[arg(long, value_name = "HOW", default_value = "worst", value_parser = ["worst", "mean"])]
    pub reduce: String,
    /// The optimiser: argmin's nelder-mead or particle swarm (pso), or CMA-ES (cmaes crate).
    #[arg(long, value_name = "METHOD", default_value = "cmaes", value_parser = ["nelder-mead", "cmaes", "pso"])]
    pub method: String,
    /// Evaluations at most (each runs every scenario once).
    #[arg(long, value_name = "N", default_value_t = 200, value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    pub budget: u64,
    /// The seed of the stochastic methods (and of each scenario's run seed).
    #[arg(long, value_name = "S", default_value_t = 0)]
    pub seed: u64,
    /// Override a preset key for every evaluation, and in the tuned preset (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// A candidate with any clamped step is infeasible.
    #[arg(long)]
    pub no_clamp: bool,
    /// Candidates evaluated at once (default: the number of cores); the history is the same
    /// for every J.
    #[arg(long, value_name = "J", value_parser = clap::value_parser!(u16).range(1..=1024))]
    pub jobs: Option<u16>,
    /// Write one CSV row per evaluation here (its sidecar is FILE.meta.json beside it).
    #[arg(long, value_name = "FILE.csv")]
    pub history: Option<PathBuf>,
    /// Continue the tune of --history from its last row (the same flags; --jobs may differ).
    #[arg(long, requires = "history", conflicts_with = "force")]
    pub resume: bool,
    /// Replace an existing --out and --history.
    #[arg(long)]
    pub force: bool,
    /// Print the result as JSON.
    #[arg(long)]
    pub json: bool,
    /// No progress on standard error.
    #[arg(long)]
    pub quiet: bool,
}

/// Subcommands of `armlab sweep`.
#[derive(Debug, Subcommand)]
pub enum SweepCommand {
    /// Join the shards of one sweep (`--shard I/N` outputs) into one CSV in run order.
    Merge(MergeArgs),
}

/// `armlab sweep merge CSV… --out FILE.csv`.
#[derive(Debug, Clone, clap::Args)]
pub struct MergeArgs {
    /// The shard CSVs (each with its FILE.meta.json).
    #[arg(required = true, value_name = "CSV")]
    pub inputs: Vec<PathBuf>,
    /// The joined CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub out: PathBuf,
    /// Replace an existing --out.
    #[arg(long)]
    pub force: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Panels `armlab frame --focus` can focus.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PanelArg {
    /// Tracking errors and torques.
    Errors,
    /// The fuzzy rule surface.
    Surface,
    /// The fuzzy rule base.
    Rules,
    /// The FNN.
    Fnn,
    /// The measures.
    Metrics,
    /// Live tuning.
    Tuning,
    /// The arm: links, desired pose, trail.
    Arm,
}

impl PanelArg {
    /// The workbench panel.
    pub fn panel(self) -> crate::app::Panel {
        use crate::app::Panel;
        match self {
            PanelArg::Errors => Panel::Errors,
            PanelArg::Surface => Panel::Surface,
            PanelArg::Rules => Panel::Rules,
            PanelArg::Fnn => Panel::Fnn,
            PanelArg::Metrics => Panel::Metrics,
            PanelArg::Tuning => Panel::Tuning,
            PanelArg::Arm => Panel::Arm,
        }
    }
}

/// What `armlab frame` shows besides the time: size, colours, focus and joint.
#[derive(Debug, Clone, Copy)]
pub struct FrameView {
    /// Columns.
    pub w: u16,
    /// Rows.
    pub h: u16,
    /// Colours.
    pub color: ColorArg,
    /// The focused panel.
    pub focus: PanelArg,
    /// The selected joint, 0-based.
    pub joint: usize,
}

/// Colour modes offered on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorArg {
    /// Plain text, no escapes.
    None,
    /// The 16 ANSI colours.
    #[value(name = "16")]
    Ansi16,
    /// The xterm 256-colour palette.
    #[value(name = "256")]
    Indexed256,
    /// 24-bit colour.
    Truecolor,
}

/// `armlab figures --format`: the file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FigureFormat {
    /// SVG only.
    Svg,
    /// PNG only.
    Png,
    /// SVG and PNG.
    Both,
}

impl From<FigureFormat> for crate::figures::Format {
    fn from(f: FigureFormat) -> crate::figures::Format {
        use crate::figures::Format;
        match f {
            FigureFormat::Svg => Format::Svg,
            FigureFormat::Png => Format::Png,
            FigureFormat::Both => Format::Both,
        }
    }
}

/// `armlab fis --format`: the file formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FisFormat {
    /// The fuzzylite language (fuzzylite 6, pyfuzzylite, QtFuzzyLite).
    Fll,
    /// MATLAB's Fuzzy Logic Toolbox text format (readfis; Octave's fuzzy-logic-toolkit).
    Fis,
    /// Both.
    Both,
}

impl FisFormat {
    /// The file extensions it writes, in order.
    pub fn extensions(self) -> &'static [&'static str] {
        match self {
            FisFormat::Fll => &["fll"],
            FisFormat::Fis => &["fis"],
            FisFormat::Both => &["fll", "fis"],
        }
    }
}
