//! Colours and glyphs. Four colour modes, from true colour to none (NO_COLOR); in every mode
//! series differ by more than colour (marker, label), and the heatmap carries a glyph ramp
//! wherever it cannot carry a smooth colour scale.

use ratatui::style::{Color, Modifier, Style};
use ratatui::symbols::Marker;

use crate::sim::ControllerKind;
use crate::sim::controller::Ansi;

/// What the terminal can show.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColorMode {
    /// No colour at all (NO_COLOR): modifiers and glyphs only.
    Mono,
    /// The 16 ANSI colours.
    Ansi16,
    /// The xterm 256-colour palette.
    Indexed256,
    /// 24-bit colour.
    TrueColor,
}

impl ColorMode {
    /// From the environment: NO_COLOR (set and non-empty) wins, then COLORTERM, then TERM.
    pub fn detect(no_color: Option<&str>, colorterm: Option<&str>, term: Option<&str>) -> Self {
        if no_color.is_some_and(|v| !v.is_empty()) {
            return ColorMode::Mono;
        }
        if colorterm.is_some_and(|v| v == "truecolor" || v == "24bit") {
            return ColorMode::TrueColor;
        }
        match term {
            Some(t) if t.contains("256") || t.contains("direct") => ColorMode::Indexed256,
            Some("dumb") => ColorMode::Mono,
            _ => ColorMode::Ansi16,
        }
    }

    /// True when the heatmap can show a smooth colour scale.
    pub fn smooth(self) -> bool {
        matches!(self, ColorMode::Indexed256 | ColorMode::TrueColor)
    }
}

/// The plot markers that tell series apart without a full palette, in the order controllers get
/// them after the chosen `--marker`.
const SERIES_SHAPES: [Marker; 5] = [
    Marker::Braille,
    Marker::Bar,
    Marker::Dot,
    Marker::HalfBlock,
    Marker::Quadrant,
];
const _: () = assert!(
    SERIES_SHAPES.len() >= ControllerKind::ALL.len(),
    "every controller kind needs a marker shape of its own"
);

/// The glyph ramp of the heatmap, lowest value first.
pub const RAMP: [char; 8] = ['▁', '▂', '▃', '▄', '▅', '▆', '▇', '█'];

/// Styles of one session.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Theme {
    /// Colour mode.
    pub mode: ColorMode,
    /// The plot marker chosen with `--marker`.
    pub marker: Marker,
}

impl Theme {
    /// A theme.
    pub fn new(mode: ColorMode, marker: Marker) -> Self {
        Theme { mode, marker }
    }

    fn color(&self, rgb: (u8, u8, u8), ansi: Color) -> Style {
        match self.mode {
            ColorMode::Mono => Style::new(),
            ColorMode::Ansi16 => Style::new().fg(ansi),
            ColorMode::Indexed256 => Style::new().fg(Color::Indexed(cube(rgb))),
            ColorMode::TrueColor => Style::new().fg(Color::Rgb(rgb.0, rgb.1, rgb.2)),
        }
    }

    /// The series style of one controller: a colour of its own in every colour mode but none
    /// (the registry's, [`ControllerKind::style`]).
    pub fn series(&self, kind: ControllerKind) -> Style {
        let s = kind.style();
        let ansi = match s.ansi {
            Ansi::Green => Color::Green,
            Ansi::Magenta => Color::Magenta,
            Ansi::LightBlue => Color::LightBlue,
            Ansi::Yellow => Color::Yellow,
            Ansi::LightCyan => Color::LightCyan,
        };
        self.color((s.rgb[0], s.rgb[1], s.rgb[2]), ansi)
    }

    /// Fuzzy + FNN's series style.
    pub fn ff(&self) -> Style {
        self.series(ControllerKind::FuzzyFnn)
    }

    /// The plot marker of one controller. With a full palette every series uses the chosen
    /// marker; without one (16 colours, none) each controller has a marker shape of its own.
    pub fn series_marker(&self, kind: ControllerKind) -> Marker {
        if self.mode.smooth() {
            return self.marker;
        }
        let i = ControllerKind::ALL
            .iter()
            .position(|&k| k == kind)
            .unwrap_or(0);
        // The chosen marker first, then the other shapes in order: one of its own for every
        // kind (SERIES_SHAPES has one more than the kinds, so the chosen one can be left out).
        let mut order = vec![self.marker];
        order.extend(SERIES_SHAPES.iter().copied().filter(|m| *m != self.marker));
        order[i]
    }

    /// Secondary text, axes, the initial memberships.
    pub fn faint(&self) -> Style {
        match self.mode {
            ColorMode::Mono => Style::new().add_modifier(Modifier::DIM),
            _ => self.color((110, 110, 110), Color::DarkGray),
        }
    }

    /// Limits and failures.
    pub fn alarm(&self) -> Style {
        self.color((240, 70, 60), Color::Red)
            .add_modifier(Modifier::BOLD)
    }

    /// The current operating point / input marker.
    pub fn marker_style(&self) -> Style {
        self.color((250, 210, 60), Color::Yellow)
            .add_modifier(Modifier::BOLD)
    }

    /// Borders of unfocused panels.
    pub fn border(&self) -> Style {
        self.faint()
    }

    /// Border and title of the focused panel.
    pub fn focused(&self) -> Style {
        self.color((90, 200, 240), Color::Cyan)
            .add_modifier(Modifier::BOLD)
    }

    /// Titles and labels that stand out.
    pub fn strong(&self) -> Style {
        Style::new().add_modifier(Modifier::BOLD)
    }

    /// The selected row of a list.
    pub fn selected(&self) -> Style {
        Style::new().add_modifier(Modifier::REVERSED)
    }

    /// The divergence banner.
    pub fn banner(&self) -> Style {
        match self.mode {
            ColorMode::Mono => Style::new().add_modifier(Modifier::REVERSED | Modifier::BOLD),
            ColorMode::Ansi16 => Style::new()
                .fg(Color::White)
                .bg(Color::Red)
                .add_modifier(Modifier::BOLD),
            _ => {
                let s = Style::new().add_modifier(Modifier::BOLD);
                if self.mode == ColorMode::TrueColor {
                    s.fg(Color::Rgb(255, 255, 255)).bg(Color::Rgb(170, 30, 30))
                } else {
                    s.fg(Color::Indexed(231)).bg(Color::Indexed(124))
                }
            }
        }
    }

    /// A heatmap cell for `v` in [−1, 1] (the surface over ±Gu): its glyph and style.
    pub fn heat(&self, v: f64) -> (char, Style) {
        let u = if v.is_finite() {
            ((v.clamp(-1.0, 1.0) + 1.0) / 2.0).min(1.0)
        } else {
            0.5
        };
        let level = ((u * RAMP.len() as f64) as usize).min(RAMP.len() - 1);
        match self.mode {
            ColorMode::Mono => (RAMP[level], Style::new()),
            ColorMode::Ansi16 => {
                const C: [Color; 8] = [
                    Color::Blue,
                    Color::LightBlue,
                    Color::Cyan,
                    Color::LightCyan,
                    Color::LightYellow,
                    Color::Yellow,
                    Color::LightRed,
                    Color::Red,
                ];
                (RAMP[level], Style::new().fg(C[level]))
            }
            ColorMode::Indexed256 => (' ', Style::new().bg(Color::Indexed(cube(diverging(u))))),
            ColorMode::TrueColor => {
                let (r, g, b) = diverging(u);
                (' ', Style::new().bg(Color::Rgb(r, g, b)))
            }
        }
    }

    /// A level `u` in [0, 1] (a firing strength, a share): a bar glyph of its height, so it
    /// reads without colour, coloured from cool to hot where colours are on.
    pub fn level(&self, u: f64) -> (char, Style) {
        let u = if u.is_finite() {
            u.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let level = ((u * RAMP.len() as f64) as usize).min(RAMP.len() - 1);
        let style = match self.mode {
            ColorMode::Mono => Style::new(),
            ColorMode::Ansi16 => {
                const C: [Color; 8] = [
                    Color::Blue,
                    Color::LightBlue,
                    Color::Cyan,
                    Color::Green,
                    Color::LightYellow,
                    Color::Yellow,
                    Color::LightRed,
                    Color::Red,
                ];
                Style::new().fg(C[level])
            }
            ColorMode::Indexed256 => Style::new().fg(Color::Indexed(cube(sequential(u)))),
            ColorMode::TrueColor => {
                let (r, g, b) = sequential(u);
                Style::new().fg(Color::Rgb(r, g, b))
            }
        };
        (RAMP[level], style)
    }

    /// A glyph drawn over heatmap cell `v` (operating points): readable on that cell.
    pub fn over_heat(&self, v: f64) -> Style {
        let (_, bg) = self.heat(v);
        match self.mode {
            ColorMode::Mono => Style::new().add_modifier(Modifier::BOLD | Modifier::REVERSED),
            ColorMode::Ansi16 => Style::new()
                .fg(Color::Black)
                .bg(Color::White)
                .add_modifier(Modifier::BOLD),
            _ => {
                let u = (v.clamp(-1.0, 1.0) + 1.0) / 2.0;
                let light = (0.3..0.7).contains(&u);
                let fg = match (self.mode, light) {
                    (ColorMode::TrueColor, true) => Color::Rgb(0, 0, 0),
                    (ColorMode::TrueColor, false) => Color::Rgb(255, 255, 255),
                    (_, true) => Color::Indexed(16),
                    (_, false) => Color::Indexed(231),
                };
                bg.fg(fg).add_modifier(Modifier::BOLD)
            }
        }
    }
}

/// Slate blue (u = 0) through amber (0.5) to red (1): low levels stay dim on a dark or a light
/// background, high ones stand out.
pub fn sequential(u: f64) -> (u8, u8, u8) {
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round().clamp(0.0, 255.0) as u8;
    let (lo, mid, hi) = (
        (90.0, 110.0, 170.0),
        (230.0, 170.0, 40.0),
        (220.0, 40.0, 30.0),
    );
    let (a, b, t) = if u < 0.5 {
        (lo, mid, u / 0.5)
    } else {
        (mid, hi, (u - 0.5) / 0.5)
    };
    (lerp(a.0, b.0, t), lerp(a.1, b.1, t), lerp(a.2, b.2, t))
}

/// Blue (u = 0) through near-white (0.5) to red (1).
pub fn diverging(u: f64) -> (u8, u8, u8) {
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round().clamp(0.0, 255.0) as u8;
    let (lo, mid, hi) = (
        (40.0, 80.0, 200.0),
        (235.0, 235.0, 235.0),
        (200.0, 40.0, 40.0),
    );
    if u < 0.5 {
        let t = u / 0.5;
        (
            lerp(lo.0, mid.0, t),
            lerp(lo.1, mid.1, t),
            lerp(lo.2, mid.2, t),
        )
    } else {
        let t = (u - 0.5) / 0.5;
        (
            lerp(mid.0, hi.0, t),
            lerp(mid.1, hi.1, t),
            lerp(mid.2, hi.2, t),
        )
    }
}

/// The nearest colour of the xterm 6×6×6 cube.
pub fn cube((r, g, b): (u8, u8, u8)) -> u8 {
    let q = |v: u8| -> u8 {
        // Cube levels 0, 95, 135, 175, 215, 255.
        if v < 48 {
            0
        } else if v < 115 {
            1
        } else {
            ((u16::from(v) - 35) / 40).min(5) as u8
        }
    };
    16 + 36 * q(r) + 6 * q(g) + q(b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_no_color_first() {
        assert_eq!(
            ColorMode::detect(Some("1"), Some("truecolor"), Some("xterm-256color")),
            ColorMode::Mono
        );
        // Set but empty does not count.
        assert_eq!(
            ColorMode::detect(Some(""), None, Some("screen-256color")),
            ColorMode::Indexed256
        );
        assert_eq!(
            ColorMode::detect(None, Some("truecolor"), Some("xterm")),
            ColorMode::TrueColor
        );
        assert_eq!(
            ColorMode::detect(None, None, Some("xterm")),
            ColorMode::Ansi16
        );
    }

    #[test]
    fn every_controller_has_its_own_marker_without_a_palette() {
        for mode in [ColorMode::Mono, ColorMode::Ansi16] {
            for m in [Marker::Braille, Marker::Dot, Marker::Bar, Marker::HalfBlock] {
                let t = Theme::new(mode, m);
                let mut seen: Vec<Marker> = ControllerKind::ALL
                    .iter()
                    .map(|&k| t.series_marker(k))
                    .collect();
                assert_eq!(seen[0], m, "fuzzy + FNN keeps the chosen marker");
                seen.dedup();
                assert_eq!(seen.len(), ControllerKind::ALL.len(), "{mode:?} {m:?}");
            }
        }
        let t = Theme::new(ColorMode::Ansi16, Marker::Braille);
        let mut colours: Vec<_> = ControllerKind::ALL
            .iter()
            .map(|&k| t.series(k).fg)
            .collect();
        colours.dedup();
        assert_eq!(colours.len(), ControllerKind::ALL.len());
    }

    #[test]
    fn ramp_runs_low_to_high() {
        let t = Theme::new(ColorMode::Mono, Marker::Braille);
        assert_eq!(t.heat(-1.0).0, '▁');
        assert_eq!(t.heat(1.0).0, '█');
        assert_eq!(t.heat(0.01).0, '▅');
        assert_eq!(cube((255, 255, 255)), 231);
        assert_eq!(cube((0, 0, 0)), 16);
    }
}
