//! Live tuning: nudging the selected parameter, setting an exact value, the compensator switch.
//! Every change goes through the session's journal path and says what it did, or why not.

use super::action::Effect;
use super::view::Overlay;
use super::workbench::App;
use crate::files::journal::Event;
use crate::fmt::sig4;
use crate::schema::Key;
use crate::sim::ControllerKind;

/// A nudge that would take a parameter below this magnitude (other than to exactly 0, which
/// only `b` reaches) is refused: halving forever would end in subnormals.
pub const TUNE_FLOOR: f64 = 1e-9;
/// A nudge that would take a parameter above this magnitude is refused: doubling forever would
/// end at infinity long after the physics stopped making sense.
pub const TUNE_CEILING: f64 = 1e12;

/// The step a nudge takes from 0.
fn default_step(key: Key) -> f64 {
    match key.param.path.as_str() {
        "disturbance.b" => 10.0,
        p if p.starts_with("fnn.eta") => 1e-3,
        _ => 1.0,
    }
}

/// Significant digits a nudged value keeps: those the tuning panel shows (`sig4`).
pub const NUDGE_DIGITS: usize = 4;

/// `x` rounded to [`NUDGE_DIGITS`] significant decimal digits: the f64 nearest that decimal,
/// whose shortest text is the decimal itself (45 × 1.1 is 49.5, not 49.50000000000001). What
/// the panel shows is then what runs, what the journal records and what a saved preset reads
/// back, bit for bit.
pub fn round_nudge(x: f64) -> f64 {
    if x == 0.0 || !x.is_finite() {
        return x;
    }
    let digits = NUDGE_DIGITS - 1;
    format!("{x:.digits$e}").parse().unwrap_or(x)
}

/// The value a nudge up (or down) takes `v` of `key` to: ±10 %, or ×2 / ÷2 when `big`,
/// rounded to [`NUDGE_DIGITS`] significant digits ([`round_nudge`]).
fn nudged(key: Key, v: f64, up: bool, big: bool) -> f64 {
    round_nudge(nudged_exact(key, v, up, big))
}

/// [`nudged`] before the rounding.
fn nudged_exact(key: Key, v: f64, up: bool, big: bool) -> f64 {
    let f = if big { 2.0 } else { 1.1 };
    // Only the disturbance gain is at home at 0 (no disturbance); it reaches 0 from below a
    // tenth of its default step.
    let may_be_zero = key.param.path == "disturbance.b";
    if v == 0.0 {
        if up { default_step(key) } else { 0.0 }
    } else if up {
        v * f
    } else {
        let n = v / f;
        if may_be_zero && n.abs() < default_step(key) * 0.1 {
            0.0
        } else {
            n
        }
    }
}

/// Why a change from `v` to `new` is refused by the tuning limits, if it is: the one home of
/// the limits, for a nudge and a typed value alike (the schema's range is checked after, by
/// the same validation as `--set`).
fn refusal(v: f64, new: f64) -> Option<String> {
    if !new.is_finite() {
        Some("not a finite number".to_string())
    } else if new.abs() > TUNE_CEILING && new.abs() > v.abs() {
        Some(format!("above {TUNE_CEILING:e}"))
    } else if new != 0.0 && new.abs() < TUNE_FLOOR && new.abs() < v.abs() {
        Some(format!("below {TUNE_FLOOR:e}"))
    } else {
        None
    }
}

impl App {
    /// Raises (`up`) or lowers the selected parameter by 10 % (`big`: ×2 or ÷2).
    pub(super) fn nudge(&mut self, up: bool, big: bool) -> Vec<Effect> {
        let key = self.tunable();
        let Some(v) = key.number(self.lab().scenario()) else {
            return Vec::new();
        };
        let new = nudged(key, v, up, big);
        match refusal(v, new) {
            Some(why) => {
                self.refuse(key, &format!("{} is {why}", sig4(new)));
                Vec::new()
            }
            None => self.set_param(key, new),
        }
    }

    /// The selected parameter back to the preset's value.
    pub(super) fn restore_param(&mut self) -> Vec<Effect> {
        let key = self.tunable();
        match key.number(self.preset()) {
            Some(v) => self.set_param(key, v),
            None => Vec::new(),
        }
    }

    /// Applies `v` to `key` if the scenario stays valid; otherwise keeps the old value and says
    /// why.
    pub(super) fn set_param(&mut self, key: Key, v: f64) -> Vec<Effect> {
        if !v.is_finite() {
            self.refuse(key, &format!("{v} is not a finite number"));
            return Vec::new();
        }
        // `{}` prints the shortest text that reads back as the same f64: journals and replays
        // carry the exact value.
        let set = format!("{}={v}", key.path());
        match self.session_mut().apply_set(&set) {
            Ok(()) => {
                let preset = key.number(self.preset()).unwrap_or(f64::NAN);
                self.say(
                    format!(
                        "{} = {} {} (preset {})",
                        key.path(),
                        sig4(v),
                        key.param.unit,
                        sig4(preset)
                    ),
                    false,
                );
                self.record_effect(Event::Set(set))
            }
            Err(why) => {
                let why = why
                    .split_once(": ")
                    .map_or(why.as_str(), |(_, w)| w)
                    .to_string();
                self.refuse(key, &why);
                Vec::new()
            }
        }
    }

    fn refuse(&mut self, key: Key, why: &str) {
        let now = key.number(self.lab().scenario()).unwrap_or(f64::NAN);
        self.say(
            format!(
                "{} refused: {why}; kept {} {}",
                key.path(),
                sig4(now),
                key.param.unit
            ),
            true,
        );
    }

    /// Switches fuzzy + FNN's compensator off or on (`fnn.enabled`).
    pub(super) fn toggle_compensator(&mut self) -> Vec<Effect> {
        if !self.lab().has(ControllerKind::FuzzyFnn) {
            self.say("f: fuzzy + FNN does not run in this preset", false);
            return Vec::new();
        }
        let on = !self.lab().scenario().ctl.fnn.enabled;
        let set = format!("fnn.enabled={on}");
        match self.session_mut().apply_set(&set) {
            Ok(()) => {
                self.say(
                    if on {
                        "FNN compensator on: τfn added to the reference, learning again"
                    } else {
                        "FNN compensator off: τfn = 0, nothing learns (the fuzzy controller alone)"
                    },
                    false,
                );
                self.record_effect(Event::Set(set))
            }
            Err(e) => {
                self.say(e, true);
                Vec::new()
            }
        }
    }

    /// Sets the input line's value, closing it once the value is taken (or was already
    /// there). Anything else is refused with the reason and the allowed values, on the status
    /// line and in the line itself, which stays open with the text selected: typing replaces
    /// it, an arrow edits it. A typed value is held to the same limits as a nudge
    /// ([`refusal`]).
    pub(super) fn confirm_input(&mut self) -> Vec<Effect> {
        let Overlay::Input { key, editor } = &self.view.overlay else {
            return Vec::new();
        };
        let (key, text) = (*key, editor.value().trim().to_string());
        let before = key.number(self.lab().scenario());
        let v = match text.parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return self.reject_input(key, &text, "expected a number");
            }
        };
        if let Some(why) = refusal(before.unwrap_or(0.0), v) {
            return self.reject_input(key, &text, &why);
        }
        let out = self.set_param(key, v);
        if key.number(self.lab().scenario()) != before || Some(v) == before {
            self.view.overlay = Overlay::None;
        } else if let Overlay::Input { editor, .. } = &mut self.view.overlay {
            // set_param said why on the status line (`KEY refused: WHY; kept …`): the line
            // says it too.
            let said = self.view.status.as_ref().map_or("", |s| s.text.as_str());
            let why = said.split_once("refused: ").map_or(said, |(_, w)| w);
            editor.reject(why.split("; kept").next().unwrap_or(why).to_string());
        }
        out
    }

    /// Refuses the input line's entry `text` for `why`: on the status line with the values
    /// allowed, and in the line, which stays open.
    fn reject_input(&mut self, key: Key, text: &str, why: &str) -> Vec<Effect> {
        if let Overlay::Input { editor, .. } = &mut self.view.overlay {
            editor.reject(why.to_string());
        }
        self.say(
            format!(
                "{} = {} refused: {why} (allowed: {}); Esc cancels",
                key.path(),
                crate::fmt::printable(text).into_owned(),
                tuning_allowed(key)
            ),
            true,
        );
        Vec::new()
    }
}

/// The values `key` takes from the tuning panel, in words: the schema's range, and the
/// magnitudes a nudge or a typed value may reach ([`TUNE_FLOOR`] … [`TUNE_CEILING`], or 0).
pub fn tuning_allowed(key: Key) -> String {
    use crate::sim::param::Range;
    let range = key.param.allowed();
    let zero = if matches!(key.param.range, Range::Positive | Range::UpTo(_)) {
        ""
    } else {
        "0 or "
    };
    let sep = if range.is_empty() { "" } else { ", " };
    format!("{range}{sep}|v| {zero}{TUNE_FLOOR:e} … {TUNE_CEILING:e}")
}
