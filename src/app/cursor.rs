//! The plots' time cursor (`m`): a step k of the run, moved by a plotted sample (`←` `→`), a
//! second (Shift) or one step (Ctrl), and what every controller's series read there
//! ([`CursorAt`]): e and τ per joint from the step log (every step), else from the nearest
//! plotted sample, and the reference's e at the same time when one is pinned.

pub use super::action::CursorStep;
use super::workbench::App;
use crate::sim::{ByController, ControllerKind};

/// One controller's values at the cursor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CursorValues {
    /// e = qd − q per joint (rad).
    pub e: [f64; 2],
    /// Applied torque per joint (N·m).
    pub tau: [f64; 2],
}

/// What the cursor reads.
#[derive(Clone, Debug, PartialEq)]
pub struct CursorAt {
    /// Its step.
    pub k: u64,
    /// Its time (s): k·dt, or the plotted sample's when read from one.
    pub t_s: f64,
    /// True when the values are the step's own (from the step log); false when they come from
    /// the nearest plotted sample (past the log's capacity).
    pub exact: bool,
    /// Per controller that has a value there.
    pub values: ByController<CursorValues>,
    /// The reference's e per joint at `t_s` (interpolated between its samples), per controller
    /// it has, when one is pinned.
    pub reference: ByController<[f64; 2]>,
}

impl App {
    /// The last step the run has recorded (0 before any).
    fn last_k(&self) -> u64 {
        self.lab().steps_taken().saturating_sub(1)
    }

    /// `m`: the cursor on (at the plot window's end, where the newest values are) or off.
    pub(super) fn toggle_cursor(&mut self) {
        if self.view.cursor.take().is_some() {
            self.say("cursor off", false);
            return;
        }
        let dt = self.lab().scenario().sim.dt_s;
        let (_, t1) = self.window();
        let k = ((t1 / dt).round() as u64).min(self.last_k());
        self.view.cursor = Some(k);
        self.say(
            "cursor: ←/→ a sample, Shift a second, Ctrl a step · m or Esc removes it",
            false,
        );
    }

    /// Moves the cursor by `by`, forward or back, within the run so far; the plot window follows
    /// it when it leaves the window.
    pub(super) fn move_cursor(&mut self, by: CursorStep, forward: bool) {
        let Some(k) = self.view.cursor else {
            return;
        };
        let dt = self.lab().scenario().sim.dt_s;
        let delta = match by {
            CursorStep::Step => 1,
            CursorStep::Second => ((1.0 / dt).round() as u64).max(1),
            CursorStep::Sample => {
                let every = self.history().every().max(1);
                if forward {
                    every - k % every
                } else if k % every == 0 {
                    every
                } else {
                    k % every
                }
            }
        };
        let k = if forward {
            k.saturating_add(delta).min(self.last_k())
        } else {
            k.saturating_sub(delta)
        };
        self.view.cursor = Some(k);
        let t = k as f64 * dt;
        let (t0, t1) = self.window();
        if t < t0 || t > t1 {
            let now = self.session().now_s();
            let end = t + 0.5 * self.view.window_s;
            self.view.pan_end_s = (end < now).then(|| end.max(self.view.window_s.min(now)));
        }
    }

    /// What the cursor reads, when it is on.
    pub fn cursor_at(&self) -> Option<CursorAt> {
        let k = self.view.cursor?;
        let dt = self.lab().scenario().sim.dt_s;
        let log = self.log();
        let kinds: Vec<ControllerKind> = self.lab().kinds().collect();
        let mut values = ByController::new();
        let (t_s, exact) = if (k as usize) < log.len() {
            for &kind in &kinds {
                if let Some((e, tau)) = log.at(k as usize, kind) {
                    values.insert(kind, CursorValues { e, tau });
                }
            }
            (k as f64 * dt, true)
        } else {
            let t = k as f64 * dt;
            let every = self.history().every() as f64 * dt;
            let near = self
                .history()
                .between(t - every, t + every)
                .iter()
                .min_by(|a, b| (a.t_s - t).abs().total_cmp(&(b.t_s - t).abs()));
            let Some(s) = near else {
                return Some(CursorAt {
                    k,
                    t_s: t,
                    exact: false,
                    values,
                    reference: ByController::new(),
                });
            };
            for (kind, c) in s.ctl.iter() {
                values.insert(kind, CursorValues { e: c.e, tau: c.tau });
            }
            (s.t_s, false)
        };
        let mut reference = ByController::new();
        if let Some(r) = self.reference() {
            for &kind in &kinds {
                if let Some(e) = r.e_at(kind, t_s) {
                    reference.insert(kind, e);
                }
            }
        }
        Some(CursorAt {
            k,
            t_s,
            exact,
            values,
            reference,
        })
    }
}
