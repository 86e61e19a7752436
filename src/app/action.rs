//! What can happen to the workbench ([`Action`]: a key, the clock, a finished effect) and what
//! it asks the world for ([`Effect`]), with the one effect that carries work of its own, an
//! [`ExportJob`].

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicU64;

use crate::files::export::StepLog;
use crate::files::journal;
use crate::preset::{Loaded, PresetEntry, Source};
use crate::report::Report;
use crate::sim::Scenario;

/// Everything a key, the clock or a finished effect can ask for.
#[derive(Clone, Debug, PartialEq)]
pub enum Action {
    /// Quit (asks first when there is unsaved tuning).
    Quit,
    /// Ctrl-C: quit (asks first when there is unsaved tuning; a second one quits at once).
    Interrupt,
    /// Close the open overlay, otherwise quit.
    Back,
    /// Pause or resume.
    TogglePause,
    /// Step this many milliseconds of simulated time (at least one step).
    Step {
        /// Simulated milliseconds.
        ms: u32,
    },
    /// Next speed setting.
    Faster,
    /// Previous speed setting.
    Slower,
    /// Back to t = 0 with the current parameters.
    Reset,
    /// Open the preset picker.
    OpenPicker,
    /// Open the overlay that chooses which controllers the plots show.
    OpenControllers,
    /// Open or close the help overlay.
    ToggleHelp,
    /// Focus the next panel.
    FocusNext,
    /// Focus the previous panel.
    FocusPrev,
    /// Focus the tuning panel.
    FocusTuning,
    /// Select joint 0 or 1.
    Joint(usize),
    /// Previous joint, parameter or overlay entry.
    Up,
    /// Next joint, parameter or overlay entry.
    Down,
    /// `←`: tuning: lower the selected parameter by 10 %; elsewhere (paused): back in time.
    Left,
    /// `→`: tuning: raise the selected parameter by 10 %; elsewhere (paused): forward in time.
    Right,
    /// Zoom the plot window in (half as long, down to 1 s).
    ZoomIn,
    /// Zoom the plot window out (twice as long, up to the whole run).
    ZoomOut,
    /// Errors: own scales → shared scale → log10 |e| → own scales.
    CycleErrorView,
    /// Switch fuzzy + FNN's compensator off or on (`fnn.enabled`).
    ToggleCompensator,
    /// FNN panel: the membership axis over the visited inputs, or the whole range.
    ToggleFnnRange,
    /// Save the current parameters as a preset (`presets/<stem>-tuned.toml`).
    Save,
    /// Show the focused panel alone, full screen, or back.
    ZoomPanel,
    /// Open the robustness map of the sweep given with `tui --sweep`.
    OpenMap,
    /// A character typed into the open input line.
    TextKey(char),
    /// Backspace in the open input line.
    TextBackspace,
    /// An editing key in the open input line: the cursor, Delete, Ctrl-U.
    TextEdit(super::editor::LineEdit),
    /// Tuning: raise (`up`) or lower the selected parameter by 10 % (`big`: ×2 or ÷2).
    Nudge {
        /// Raise rather than lower.
        up: bool,
        /// ×2 / ÷2 instead of ±10 %.
        big: bool,
    },
    /// Tuning: the selected parameter back to the preset's value.
    RestoreParam,
    /// FNN panel: switch between input 1 (em) and input 2 (ėm).
    ToggleInput,
    /// Export the run so far.
    Export,
    /// Overlay: open (picker, map) or toggle (controllers) the selected entry; the input line:
    /// set the value typed.
    Confirm,
    /// Map: the next measure (msse → mse → msat → ts → clamped steps → msse).
    MapMeasure,
    /// Map: joint 1 ↔ joint 2.
    MapJoint,
    /// Map: the next controller, then the CT / FF ratio (when both ran), then the first.
    MapShown,
    /// Map: log ↔ linear colour scale.
    MapScale,
    /// Pin a reference run to compare against: the run so far, or (`preset`) the preset's
    /// untouched run, from t = 0 to its end.
    PinReference {
        /// The preset's untouched run rather than this one.
        preset: bool,
    },
    /// Clear the reference run.
    ClearReference,
    /// The plots' time cursor on or off.
    ToggleCursor,
    /// Move the time cursor (`←` `→` move it by a sample while it is on).
    CursorMove {
        /// How far.
        by: CursorStep,
        /// Forward in time rather than back.
        forward: bool,
    },
    /// Unsaved-tuning dialog: save the parameters as a preset, then go on.
    SaveAndLeave,
    /// Unsaved-tuning dialog: go on without saving.
    DiscardAndLeave,
    /// Text was pasted (bracketed paste): ignored, but said so, so that it does not run as keys.
    Pasted {
        /// Characters pasted.
        chars: usize,
    },
    /// Wall time passed: advance the simulation by `dt_wall_s` × speed, at most `max_steps` steps
    /// (also the step count per tick at "max" speed).
    Tick {
        /// Wall-clock seconds since the last tick.
        dt_wall_s: f64,
        /// Step budget of this tick.
        max_steps: u64,
    },
    /// An [`Effect::Export`] finished: the files written, or the whole message of its failure.
    ExportDone(Result<Vec<PathBuf>, String>),
    /// An [`Effect::ListPresets`] finished.
    PresetsListed(Vec<PresetEntry>),
    /// An [`Effect::LoadPreset`] finished: the preset, or the whole message of its failure.
    PresetLoaded(Box<Result<Loaded, String>>),
    /// An [`Effect::SavePreset`] finished: the file written, or the whole message of its failure.
    PresetSaved(Result<PathBuf, String>),
    /// Something the edge has to say (a journal that cannot be written).
    Notice {
        /// The message.
        text: String,
        /// True for a failure.
        error: bool,
    },
}

/// How far one cursor key moves it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CursorStep {
    /// One simulation step (dt).
    Step,
    /// To the next plotted sample (the history's spacing, 10 ms until a long run halves it).
    Sample,
    /// One second of simulated time.
    Second,
}

/// What `update` asks the edge to do.
#[derive(Debug)]
pub enum Effect {
    /// Write the run so far as CSV files plus sidecar (on a worker thread), then
    /// [`Action::ExportDone`].
    Export(Box<ExportJob>),
    /// List the presets (the folder's files and the built-ins), then [`Action::PresetsListed`].
    ListPresets {
        /// The folder to list, if any.
        dir: Option<PathBuf>,
    },
    /// Read and validate a preset, then [`Action::PresetLoaded`].
    LoadPreset(Source),
    /// Read a preset (path or built-in stem) with `--set` overrides (a sweep's point), then
    /// [`Action::PresetLoaded`].
    LoadPoint {
        /// The preset as the sweep named it.
        preset: String,
        /// The point's overrides.
        set: Vec<String>,
    },
    /// Write preset text as `<dir>/<stem>.toml` (else `<stem>-2.toml`, …), never replacing a
    /// file, then [`Action::PresetSaved`].
    SavePreset {
        /// The folder (created when missing).
        dir: PathBuf,
        /// The file stem wanted.
        stem: String,
        /// The TOML text.
        text: String,
    },
    /// Append one line to the session journal (`--record`), if one is open.
    Record(String),
}

/// An export, as data: the log snapshot, where it goes, and what the sidecar says. The edge
/// carries it out ([`crate::tui::effects::export`], on a worker thread).
#[derive(Debug)]
pub struct ExportJob {
    /// The target folder (created when missing).
    pub dir: PathBuf,
    /// The file stem (the job picks `stem`, `stem-2`, … so nothing is overwritten).
    pub stem: String,
    /// The steps to write (a snapshot: the run goes on).
    pub log: StepLog,
    /// The sidecar's report.
    pub report: Report,
    /// The parameter changes of this run, with their steps, and the values it started with.
    pub changes: Vec<journal::Entry>,
    /// The parameters at t = 0 of this run.
    pub initial: Scenario,
    /// Rows written so far, for the status line.
    pub progress: Arc<AtomicU64>,
}
