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

/// Why a nudge from `v` to `new` is refused, if it is.
fn refusal(v: f64, new: f64) -> Option<String> {
    if !new.is_finite() {
        Some("not a finite number".to_string())
    } else if new.abs() > TUNE_CEILING && new.abs() > v.abs() {
        Some(format!("above {}", sig4(TUNE_CEILING)))
    } else if new != 0.0 && new.abs() < TUNE_FLOOR && new.abs() < v.abs() {
        Some(format!("below {}", sig4(TUNE_FLOOR)))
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
    /// there); anything but a finite number is refused and the line stays open.
    pub(super) fn confirm_input(&mut self) -> Vec<Effect> {
        let Overlay::Input { key, text } = &self.view.overlay else {
            return Vec::new();
        };
        let (key, text) = (*key, text.trim().to_string());
        match text.parse::<f64>() {
            Ok(v) if v.is_finite() => {
                let before = key.number(self.lab().scenario());
                let out = self.set_param(key, v);
                if key.number(self.lab().scenario()) != before || Some(v) == before {
                    self.view.overlay = Overlay::None;
                }
                out
            }
            _ => {
                self.say(
                    format!(
                        "{} = {} refused: expected a number (allowed: {}); Esc cancels",
                        key.path(),
                        crate::fmt::printable(&text).into_owned(),
                        key.param.allowed()
                    ),
                    true,
                );
                Vec::new()
            }
        }
    }
}
