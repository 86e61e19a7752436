//! Figures: every SVG parses and rasterises with a real SVG renderer (usvg/resvg, with only the
//! shipped font), every PNG decodes, no figure is blank, each series' colour is drawn in its
//! panels, every character is in the font, and the file set of a preset is what it should be.
//! Runs are shortened to a few seconds here (debug builds are slow); `figures_full.rs` renders a
//! full 30 s run.

use std::io::Cursor;
use std::sync::{Arc, OnceLock};

use armlab::figures::{
    self, FigureData, FigureError, FigureOptions, Format, INITIAL_COLOUR, JOINT_PATH_COLOURS,
};
use armlab::sim::ControllerKind;
use resvg::tiny_skia;
use resvg::usvg;

const STEM: &str = "case1-m2-3";
const SIZE: (u32, u32) = (900, 600);

/// case1-m2-3, shortened to `seconds`.
fn data(seconds: f64) -> FigureData {
    let mut scn = armlab::preset::parse(armlab::preset::builtin(STEM).unwrap()).unwrap();
    scn.sim.duration_s = seconds;
    FigureData::from_lab_run(&scn, STEM)
}

/// One 4 s run shared by the tests (about 0.64 of a trajectory period, so the learning curve,
/// which shows whole periods only, is empty).
fn shared() -> &'static FigureData {
    static D: OnceLock<FigureData> = OnceLock::new();
    D.get_or_init(|| data(4.0))
}

fn render(d: &FigureData, format: Format, size: (u32, u32)) -> Vec<(String, Vec<u8>)> {
    figures::render(d, &FigureOptions { format, size }).expect("render")
}

/// RGB pixels of a figure.
struct Img {
    w: u32,
    h: u32,
    px: Vec<[u8; 3]>,
}

impl Img {
    fn at(&self, x: u32, y: u32) -> [u8; 3] {
        self.px[(y * self.w + x) as usize]
    }

    /// Pixels within `tol` (per channel) of `c` in the rectangle [x0, x1) × [y0, y1).
    fn count_near(&self, c: [u8; 3], (x0, y0, x1, y1): (u32, u32, u32, u32), tol: u8) -> usize {
        let mut n = 0;
        for y in y0..y1.min(self.h) {
            for x in x0..x1.min(self.w) {
                let p = self.at(x, y);
                if (0..3).all(|k| p[k].abs_diff(c[k]) <= tol) {
                    n += 1;
                }
            }
        }
        n
    }

    /// Share of pixels in the rectangle that are not white.
    fn ink(&self, (x0, y0, x1, y1): (u32, u32, u32, u32)) -> f64 {
        let mut n = 0usize;
        for y in y0..y1 {
            for x in x0..x1 {
                if self.at(x, y) != [255, 255, 255] {
                    n += 1;
                }
            }
        }
        n as f64 / ((x1 - x0) as f64 * (y1 - y0) as f64)
    }

    /// Distinct colours (quantised to 4 bits a channel) with at least `min` pixels.
    fn palette(&self, (x0, y0, x1, y1): (u32, u32, u32, u32), min: usize) -> usize {
        let mut counts = std::collections::HashMap::new();
        for y in y0..y1 {
            for x in x0..x1 {
                let p = self.at(x, y);
                *counts
                    .entry([p[0] >> 4, p[1] >> 4, p[2] >> 4])
                    .or_insert(0usize) += 1;
            }
        }
        counts.values().filter(|&&n| n >= min).count()
    }
}

fn fontdb() -> Arc<usvg::fontdb::Database> {
    static DB: OnceLock<Arc<usvg::fontdb::Database>> = OnceLock::new();
    DB.get_or_init(|| {
        let mut db = usvg::fontdb::Database::new();
        db.load_font_data(figures::FONT_TTF.to_vec());
        assert_eq!(db.len(), 1, "the shipped font loads");
        db.set_sans_serif_family(figures::FONT_FAMILY);
        Arc::new(db)
    })
    .clone()
}

fn parse_svg(bytes: &[u8]) -> usvg::Tree {
    let opt = usvg::Options {
        fontdb: fontdb(),
        ..Default::default()
    };
    usvg::Tree::from_data(bytes, &opt).expect("the SVG parses")
}

fn rasterise(tree: &usvg::Tree) -> Img {
    let size = tree.size().to_int_size();
    let mut pixmap = tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    pixmap.fill(tiny_skia::Color::WHITE);
    resvg::render(tree, tiny_skia::Transform::identity(), &mut pixmap.as_mut());
    let px = pixmap
        .pixels()
        .iter()
        .map(|p| {
            let c = p.demultiply();
            [c.red(), c.green(), c.blue()]
        })
        .collect();
    Img {
        w: size.width(),
        h: size.height(),
        px,
    }
}

fn decode_png(bytes: &[u8]) -> Img {
    let dec = png::Decoder::new(Cursor::new(bytes));
    let mut reader = dec.read_info().expect("PNG header");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).expect("PNG data");
    assert_eq!(info.color_type, png::ColorType::Rgb);
    assert_eq!(info.bit_depth, png::BitDepth::Eight);
    let px = buf[..info.buffer_size()]
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    Img {
        w: info.width,
        h: info.height,
        px,
    }
}

/// The text of every text node of the tree.
fn texts(tree: &usvg::Tree) -> Vec<String> {
    fn walk(g: &usvg::Group, out: &mut Vec<String>) {
        for n in g.children() {
            match n {
                usvg::Node::Group(g) => walk(g, out),
                usvg::Node::Text(t) => out.push(t.chunks().iter().map(|c| c.text()).collect()),
                _ => {}
            }
        }
    }
    let mut out = vec![];
    walk(tree.root(), &mut out);
    out
}

fn expected_names(ext: &[&str], with_fnn: bool) -> Vec<String> {
    let mut v = vec![];
    for f in figures::figure_names(with_fnn) {
        for e in ext {
            v.push(format!("{STEM}-{f}.{e}"));
        }
    }
    v
}

fn colour(key: &str) -> [u8; 3] {
    figures::controller_colour(key).unwrap()
}

/// The panel rectangles of a figure below its header: two rows, or 2 × 2 for the memberships,
/// two columns (and the colour bar) for the weights, one for the surface.
fn panels(name: &str, w: u32, h: u32) -> Vec<(u32, u32, u32, u32)> {
    let top = figures::header_height((w, h));
    let mid = top + (h - top) / 2;
    if name.ends_with("fnn-memberships") {
        let cx = w / 2;
        vec![
            (0, top, cx, mid),
            (cx, top, w, mid),
            (0, mid, cx, h),
            (cx, mid, w, h),
        ]
    } else if name.ends_with("fnn-weights") {
        let gw = w - w * 130 / 1200;
        vec![(0, top, gw / 2, h), (gw / 2, top, gw, h)]
    } else if name.ends_with("surface") {
        vec![(0, top, w, h)]
    } else {
        vec![(0, top, w, mid), (0, mid, w, h)]
    }
}

/// Checks one rendered figure (either format): size, not blank, and the colours it must show.
fn check_figure(name: &str, img: &Img, d: &FigureData, size: (u32, u32)) {
    assert_eq!((img.w, img.h), size, "{name}: size");
    let body = (0, figures::header_height(size), img.w, img.h);
    let ink = img.ink(body);
    assert!(ink > 0.02, "{name}: blank ({:.3} of the body inked)", ink);
    // Title text is drawn: dark pixels in the title row.
    let title_dark = img.count_near([0, 0, 0], (0, 0, img.w, size.1 / 20), 90);
    assert!(title_dark > 200, "{name}: no title text ({title_dark} px)");
    let stem = name.rsplit_once('.').unwrap().0;
    let kind = stem.strip_prefix(&format!("{STEM}-")).unwrap();
    let rects = panels(name, img.w, img.h);
    let present = |c: [u8; 3], r: (u32, u32, u32, u32), min: usize, what: &str| {
        let n = img.count_near(c, r, 12);
        assert!(
            n >= min,
            "{name}: {what} colour {c:?} has {n} px in panel {r:?}, expected ≥ {min}"
        );
    };
    match kind {
        "learning" if d.duration_s < d.period_s() => {
            // Whole periods only: a run shorter than one draws no point (a partial period's
            // RMS is a different average).
            for r in &rects {
                for c in &d.controllers {
                    let n = img.count_near(colour(&c.key), *r, 12);
                    assert!(
                        n < 10,
                        "{name}: {} drawn ({n} px) with no whole period",
                        c.key
                    );
                }
            }
        }
        "positions" | "error" | "error-log" | "torque" | "learning" => {
            for r in &rects {
                for c in &d.controllers {
                    let min = if kind == "learning" { 20 } else { 60 };
                    present(colour(&c.key), *r, min, &c.key);
                }
            }
        }
        "fnn-output" => {
            for r in &rects {
                present(colour("fuzzy_fnn"), *r, 60, "τfn");
            }
        }
        "fnn-memberships" => {
            for r in &rects {
                present(colour("fuzzy_fnn"), *r, 60, "final memberships");
                present(INITIAL_COLOUR, *r, 60, "initial memberships");
            }
        }
        "surface" => {
            let r = rects[0];
            let n = img.palette(r, 200);
            assert!(n >= 12, "{name}: only {n} colours in the heat map");
            present(JOINT_PATH_COLOURS[1], r, 40, "joint 2 path");
        }
        "fnn-weights" => {
            for r in &rects {
                let n = img.palette(*r, 150);
                assert!(n >= 4, "{name}: only {n} colours in {r:?}");
            }
        }
        other => panic!("unexpected figure {other}"),
    }
}

#[test]
fn the_file_set_of_a_preset() {
    let d = shared();
    let files = render(d, Format::Both, SIZE);
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    assert_eq!(names, expected_names(&["svg", "png"], true));
    assert_eq!(names.len(), 18);
    // The names a caller checks its targets with before rendering are the ones rendered.
    assert_eq!(names, figures::file_names(STEM, true, Format::Both));
    let svg = render(d, Format::Svg, SIZE);
    assert_eq!(svg.len(), 9);
    assert!(svg.iter().all(|(n, _)| n.ends_with(".svg")));
    let png = render(d, Format::Png, SIZE);
    assert_eq!(
        png.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        expected_names(&["png"], true)
    );
    // Without the fuzzy + FNN internals the four FNN figures are left out.
    let mut no_fnn = d.clone();
    no_fnn.fnn = None;
    let files = render(&no_fnn, Format::Svg, SIZE);
    assert_eq!(
        files.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        expected_names(&["svg"], false)
    );
    assert_eq!(files.len(), 5);
}

#[test]
fn every_svg_parses_rasterises_and_shows_its_series() {
    let d = shared();
    for (name, bytes) in render(d, Format::Svg, SIZE) {
        let text = std::str::from_utf8(&bytes).expect("UTF-8 SVG");
        assert!(text.starts_with("<svg"), "{name}");
        let tree = parse_svg(&bytes);
        let img = rasterise(&tree);
        check_figure(&name, &img, d, SIZE);
    }
}

#[test]
fn every_png_decodes_and_shows_its_series() {
    let d = shared();
    for (name, bytes) in render(d, Format::Png, SIZE) {
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
        let img = decode_png(&bytes);
        check_figure(&name, &img, d, SIZE);
    }
}

#[test]
fn every_character_drawn_is_in_the_shipped_font() {
    use ab_glyph::Font;
    let font = ab_glyph::FontRef::try_from_slice(figures::FONT_TTF).unwrap();
    let d = shared();
    let mut seen = 0;
    for (name, bytes) in render(d, Format::Svg, SIZE) {
        let tree = parse_svg(&bytes);
        let all = texts(&tree);
        assert!(all.len() > 10, "{name}: {} texts", all.len());
        for t in &all {
            for c in t.chars() {
                assert!(
                    font.glyph_id(c).0 != 0,
                    "{name}: {c:?} (U+{:04X}) in {t:?} is not in the font",
                    c as u32
                );
                seen += 1;
            }
        }
        // Titles name the preset; the error figures name the paper's figures.
        let joined = all.join("\n");
        assert!(joined.contains("Case 1, m2 = 3 kg"), "{name}");
        assert!(joined.contains("paper Table 2"), "{name}");
        if name.ends_with("-error.svg") || name.ends_with("-error-log.svg") {
            assert!(joined.contains("Fig. 5 (computed torque)"), "{name}");
            assert!(joined.contains("Fig. 7 (fuzzy + FNN)"), "{name}");
            assert!(joined.contains("Fig. 6 (computed torque)"), "{name}");
            assert!(joined.contains("Fig. 8 (fuzzy + FNN)"), "{name}");
        }
    }
    assert!(seen > 1000);
}

#[test]
fn case_two_names_figures_nine_to_twelve() {
    let mut scn = armlab::preset::parse(armlab::preset::builtin("case2-b100").unwrap()).unwrap();
    scn.sim.duration_s = 0.5;
    let d = FigureData::from_lab_run(&scn, "case2-b100");
    assert_eq!(d.paper_case, Some(figures::PaperCase::Disturbance));
    assert_eq!(d.paper_table, Some(4));
    let files = render(&d, Format::Svg, SIZE);
    let (_, err) = files
        .iter()
        .find(|(n, _)| n == "case2-b100-error.svg")
        .unwrap();
    let joined = texts(&parse_svg(err)).join("\n");
    for fig in [
        "Fig. 9 (computed torque)",
        "Fig. 11 (fuzzy + FNN)",
        "Fig. 10 (computed torque)",
        "Fig. 12 (fuzzy + FNN)",
    ] {
        assert!(joined.contains(fig), "{fig} missing");
    }
    // Presets that are not the paper's cases name no paper figure.
    for stem in ["nominal", "diverge-demo"] {
        let mut scn = armlab::preset::parse(armlab::preset::builtin(stem).unwrap()).unwrap();
        scn.sim.duration_s = 0.2;
        assert_eq!(
            FigureData::from_lab_run(&scn, stem).paper_case,
            None,
            "{stem}"
        );
    }
}

/// Four controllers: the four known keys, their colours and dashes all drawn.
#[test]
fn four_controllers_all_show_and_differ_in_grey() {
    let keys = ["fuzzy_fnn", "computed_torque", "fuzzy", "pid"];
    let greys: Vec<f64> = keys
        .iter()
        .map(|k| {
            let c = colour(k);
            0.299 * c[0] as f64 + 0.587 * c[1] as f64 + 0.114 * c[2] as f64
        })
        .collect();
    for a in 0..4 {
        for b in a + 1..4 {
            assert_ne!(colour(keys[a]), colour(keys[b]));
            assert!(
                (greys[a] - greys[b]).abs() >= 10.0,
                "{} and {} have grey levels {:.0} and {:.0}",
                keys[a],
                keys[b],
                greys[a],
                greys[b]
            );
        }
    }
    // A real four-controller run: every run is drawn, in the one display order.
    let mut scn = armlab::preset::parse(armlab::preset::builtin(STEM).unwrap()).unwrap();
    scn.sim.duration_s = 4.0;
    scn.lab.controllers = vec![
        ControllerKind::Pid,
        ControllerKind::Fuzzy,
        ControllerKind::ComputedTorque,
        ControllerKind::FuzzyFnn,
    ];
    let d = FigureData::from_lab_run(&scn, STEM);
    let got: Vec<&str> = d.controllers.iter().map(|c| c.key.as_str()).collect();
    assert_eq!(got, keys);
    assert!(d.fnn.is_some());
    let files = render(&d, Format::Png, SIZE);
    assert_eq!(files.len(), 9);
    for (name, bytes) in files {
        check_figure(&name, &decode_png(&bytes), &d, SIZE);
    }
}

/// A set without fuzzy + FNN has no FNN internals, and so no surface or FNN figures; the two
/// controllers it has are both drawn.
#[test]
fn a_set_without_fuzzy_fnn_draws_the_five_run_figures() {
    let mut scn = armlab::preset::parse(armlab::preset::builtin(STEM).unwrap()).unwrap();
    scn.sim.duration_s = 4.0; // under one period: no point on the learning curve
    scn.lab.controllers = vec![ControllerKind::ComputedTorque, ControllerKind::Pid];
    let d = FigureData::from_lab_run(&scn, STEM);
    assert!(d.fnn.is_none());
    let got: Vec<&str> = d.controllers.iter().map(|c| c.key.as_str()).collect();
    assert_eq!(got, ["computed_torque", "pid"]);
    let files = render(&d, Format::Svg, SIZE);
    assert_eq!(
        files.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        expected_names(&["svg"], false)
    );
    for (name, bytes) in files {
        check_figure(&name, &rasterise(&parse_svg(&bytes)), &d, SIZE);
    }
}

#[test]
fn bad_input_is_refused_with_a_clear_error() {
    let d = shared();
    let err = figures::render(
        d,
        &FigureOptions {
            format: Format::Svg,
            size: (100, 100),
        },
    )
    .unwrap_err();
    assert!(matches!(err, FigureError::Size { .. }));
    assert!(err.to_string().contains("480..=4000"), "{err}");
    let mut none = d.clone();
    none.controllers.clear();
    let err = figures::render(&none, &FigureOptions::default()).unwrap_err();
    assert!(err.to_string().contains("0 controllers"), "{err}");
    let mut many = d.clone();
    while many.controllers.len() <= figures::MAX_CONTROLLERS {
        many.controllers.push(many.controllers[0].clone());
    }
    assert!(matches!(
        figures::render(&many, &FigureOptions::default()),
        Err(FigureError::Data(_))
    ));
    let mut odd = d.clone();
    odd.stem = "../../etc/x".into();
    let files = render(&odd, Format::Svg, SIZE);
    assert!(
        files
            .iter()
            .all(|(n, _)| !n.contains('/') && n.starts_with("_.._.._etc_x-"))
    );
}

#[test]
fn the_smallest_and_a_wide_size_render() {
    let d = shared();
    for size in [
        (
            *figures::WIDTH_RANGE.start(),
            *figures::HEIGHT_RANGE.start(),
        ),
        (1600, 500),
    ] {
        for (name, bytes) in render(d, Format::Png, size) {
            let img = decode_png(&bytes);
            assert_eq!((img.w, img.h), size, "{name}");
            assert!(img.ink((0, 0, img.w, img.h)) > 0.02, "{name} blank");
        }
    }
}

#[test]
fn a_diverged_controller_is_drawn_and_labelled() {
    let mut scn = armlab::preset::parse(armlab::preset::builtin("diverge-demo").unwrap()).unwrap();
    scn.sim.duration_s = 1.0;
    let d = FigureData::from_lab_run(&scn, "diverge-demo");
    let ff = d.controllers.iter().find(|c| c.key == "fuzzy_fnn").unwrap();
    assert!(ff.diverged_at_s.is_some());
    let files = render(&d, Format::Svg, SIZE);
    assert_eq!(files.len(), 9);
    let (_, err) = files
        .iter()
        .find(|(n, _)| n.ends_with("-error.svg"))
        .unwrap();
    let joined = texts(&parse_svg(err)).join("\n");
    assert!(joined.contains("fuzzy + FNN (diverged at"), "{joined}");
}

/// A full-length 30 s run: the adapter's data agree with the Lab's own measures (the decimated
/// traces keep every extreme, the clamped steps are all there, the per-period RMS adds up to the
/// mse), and every figure renders at the default size in both formats.
#[test]
fn a_full_30_s_run_renders_and_its_data_add_up() {
    use armlab::sim::Lab;
    let scn = armlab::preset::parse(armlab::preset::builtin(STEM).unwrap()).unwrap();
    assert_eq!(scn.sim.duration_s, 30.0);
    let d = FigureData::from_lab_run(&scn, STEM);
    assert_eq!(d.duration_s, 30.0);
    assert_eq!(d.paper_case, Some(figures::PaperCase::Payload));

    // The Lab's own view of the same run, at the full rate.
    let mut lab = Lab::new(scn.clone());
    let n = lab.total_steps() as usize;
    let kinds: Vec<ControllerKind> = lab.kinds().collect();
    assert_eq!(
        kinds,
        ControllerKind::PAPER,
        "the preset runs the paper's two"
    );
    assert_eq!(d.controllers.len(), kinds.len());
    let mut e: Vec<[Vec<f64>; 2]> = kinds.iter().map(|_| [vec![], vec![]]).collect();
    lab.run_to_end(|s| {
        for (k, kind) in kinds.iter().enumerate() {
            if let Some(r) = s.get(*kind) {
                for j in 0..2 {
                    e[k][j].push(r.e[j]);
                }
            }
        }
    });
    let period = d.period_s();
    for (k, kind) in kinds.iter().enumerate() {
        let c = &d.controllers[k];
        assert_eq!(c.key, kind.key());
        let measures = lab.measures(*kind);
        for j in 0..2 {
            // Never a point per step: about 2900 of the 30 000.
            for tr in [&c.q[j], &c.e[j], &c.tau[j]] {
                assert!(tr.points.len() <= 3000, "{} points", tr.points.len());
                assert!(tr.points.windows(2).all(|w| w[0].0 < w[1].0));
            }
            // Every clamped step is kept.
            assert_eq!(c.clamped_s[j].len() as u64, lab.clamped_steps(*kind)[j]);
            // Min–max decimation keeps the extremes exactly: the largest |e| of the last 10 s is
            // the msse.
            let msse = c.e[j]
                .points
                .iter()
                .filter(|p| p.0 >= 20.0 - 1e-9)
                .map(|p| p.1.abs())
                .fold(0.0, f64::max);
            assert_eq!(Some(msse), measures[j].msse, "{} joint {j}", kind.key());
            let full_max = e[k][j].iter().map(|v| v.abs()).fold(0.0, f64::max);
            let kept_max = c.e[j].points.iter().map(|p| p.1.abs()).fold(0.0, f64::max);
            assert_eq!(full_max, kept_max);
            // The RMS per period: four whole periods and the 0.87 tail, adding up to the mse.
            let rms = &c.rms_per_period[j];
            assert_eq!(rms.len(), 5);
            let mut counts = [0usize; 5];
            for i in 0..n {
                let t = i as f64 * d.dt_s;
                counts[(t / period).floor() as usize] += 1;
            }
            let total: f64 = rms
                .iter()
                .zip(counts)
                .map(|(&(_, r), m)| r * r * m as f64)
                .sum();
            let mse = measures[j].mse.unwrap();
            assert!(
                ((total / n as f64) - mse).abs() <= 1e-9 * mse,
                "{} vs {mse}",
                total / n as f64
            );
        }
    }
    let fnn = d.fnn.as_ref().unwrap();
    assert!(
        fnn.operating
            .iter()
            .all(|p| p.len() <= 4001 && p.len() > 10)
    );
    assert!(fnn.initial[0].w.iter().all(|&w| w == 0.0));
    assert!(fnn.last[0].w[..9].iter().any(|&w| w != 0.0));

    let files = render(&d, Format::Both, figures::DEFAULT_SIZE);
    assert_eq!(
        files.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        expected_names(&["svg", "png"], true)
    );
    for (name, bytes) in &files {
        let img = if name.ends_with(".svg") {
            assert!(bytes.len() < 400 * 1024, "{name}: {} bytes", bytes.len());
            rasterise(&parse_svg(bytes))
        } else {
            decode_png(bytes)
        };
        check_figure(name, &img, &d, figures::DEFAULT_SIZE);
    }
    // The README's figure (docs/) is this run's error plot, as `armlab figures case1-m2-3
    // --format png` makes it: at most 1 % of its pixels may differ (a stale figure differs in
    // far more).
    let (_, png) = files
        .iter()
        .find(|(n, _)| n == "case1-m2-3-error.png")
        .unwrap();
    let fresh = decode_png(png);
    let stored = decode_png(
        &std::fs::read(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/docs/case1-m2-3-error.png"
        ))
        .expect("docs/case1-m2-3-error.png"),
    );
    assert_eq!((stored.w, stored.h), (fresh.w, fresh.h));
    let differ = stored
        .px
        .iter()
        .zip(&fresh.px)
        .filter(|(a, b)| a != b)
        .count();
    assert!(
        differ * 100 <= fresh.px.len(),
        "docs/case1-m2-3-error.png differs from a fresh rendering in {differ} pixels: regenerate \
         it with the command in the README"
    );
}

// ---------------------------------------------------------------------------------------------
// Sweeps

/// A sweep CSV made by the built binary in `dir` (12 s runs: the msse window, the last 10 s,
/// starts after the opening), and its figure data.
fn sweep(dir: &std::path::Path, name: &str, args: &[&str]) -> figures::SweepData {
    let csv = dir.join(format!("{name}.csv"));
    assert_cmd::Command::cargo_bin("armlab")
        .unwrap()
        .args([
            "sweep",
            "case1-m2-3",
            "--set",
            "sim.duration_s=12",
            "--quiet",
            "--out",
        ])
        .arg(&csv)
        .args(args)
        .assert()
        .code(0);
    let table = armlab::sweep::table::SweepTable::load(&csv).expect("the sweep reads back");
    armlab::cli::figures::sweep_data(&table, &csv)
}

fn check_sweep_figure(name: &str, img: &Img, d: &figures::SweepData, size: (u32, u32)) {
    assert_eq!((img.w, img.h), size, "{name}");
    let top = figures::header_height(size);
    let ink = img.ink((0, top, img.w, img.h));
    assert!(ink > 0.05, "{name}: blank ({ink:.3} inked)");
    let title_dark = img.count_near([0, 0, 0], (0, 0, img.w, size.1 / 20), 90);
    assert!(title_dark > 200, "{name}: no title text");
    let mid = top + (img.h - top) / 2;
    let rows = [(0, top, img.w, mid), (0, mid, img.w, img.h)];
    match &d.shape {
        figures::SweepShape::Grid { .. } => {
            // The heat map's cells fill most of each joint's panel (left of the colour bar)
            // with the map's colours (none of them grey), in more than one colour.
            let bar = img.w - img.w * 130 / 1200;
            for (x0, y0, _, y1) in rows {
                let r = (x0, y0, bar, y1);
                let mut coloured = 0usize;
                for y in y0..y1 {
                    for x in x0..bar {
                        let p = img.at(x, y);
                        let (hi, lo) = (*p.iter().max().unwrap(), *p.iter().min().unwrap());
                        if hi - lo > 40 {
                            coloured += 1;
                        }
                    }
                }
                let share = coloured as f64 / ((bar - x0) as f64 * (y1 - y0) as f64);
                assert!(share > 0.3, "{name}: {share:.2} of a panel in colour");
                let n = img.palette(r, 150);
                assert!(n >= 3, "{name}: only {n} colours in a panel");
            }
        }
        figures::SweepShape::Distribution { controllers } => {
            for r in rows {
                for c in controllers {
                    let n = img.count_near(colour(&c.key), r, 12);
                    assert!(n >= 40, "{name}: {} has {n} px in {r:?}", c.key);
                }
            }
        }
    }
}

#[test]
fn a_grid_sweep_gives_a_map_per_controller_and_the_ratio() {
    let dir = tempfile::tempdir().unwrap();
    let d = sweep(
        dir.path(),
        "grid",
        &[
            "--vary",
            "plant.m2=1:5:3",
            "--vary",
            "disturbance.b=0:100:2",
        ],
    );
    let figures::SweepShape::Grid {
        x,
        y,
        maps,
        runs_per_cell,
        ..
    } = &d.shape
    else {
        panic!("a grid");
    };
    assert_eq!(x.values, [1.0, 3.0, 5.0]);
    assert_eq!(x.name, "plant.m2 (kg)");
    assert_eq!(y.as_ref().unwrap().values, [0.0, 100.0]);
    assert_eq!(*runs_per_cell, 1);
    let keys: Vec<&str> = maps.iter().map(|m| m.key.as_str()).collect();
    assert_eq!(keys, ["fuzzy_fnn", "computed_torque", "ratio"]);
    for m in maps {
        for j in 0..2 {
            assert_eq!(m.cells[j].len(), 3);
            assert!(m.cells[j].iter().all(|col| {
                col.len() == 2
                    && col
                        .iter()
                        .all(|c| matches!(c, figures::MapCell::Value(v) if *v > 0.0))
            }));
        }
    }
    let files = figures::render_sweep(
        &d,
        &FigureOptions {
            format: Format::Both,
            size: SIZE,
        },
    )
    .unwrap();
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    assert_eq!(names, figures::sweep_file_names(&d, Format::Both));
    assert_eq!(
        names,
        [
            "grid-map-fuzzy_fnn.svg",
            "grid-map-fuzzy_fnn.png",
            "grid-map-computed_torque.svg",
            "grid-map-computed_torque.png",
            "grid-map-ratio.svg",
            "grid-map-ratio.png"
        ]
    );
    for (name, bytes) in &files {
        let img = if name.ends_with(".svg") {
            rasterise(&parse_svg(bytes))
        } else {
            decode_png(bytes)
        };
        check_sweep_figure(name, &img, &d, SIZE);
    }
}

#[test]
fn a_monte_carlo_sweep_gives_its_distribution() {
    let dir = tempfile::tempdir().unwrap();
    let d = sweep(
        dir.path(),
        "mc",
        &[
            "--samples",
            "12",
            "--seed",
            "3",
            "--dist",
            "plant.m1=pct(±20)",
        ],
    );
    let figures::SweepShape::Distribution { controllers } = &d.shape else {
        panic!("a distribution");
    };
    assert_eq!(d.runs, 12);
    for c in controllers {
        for j in 0..2 {
            assert_eq!(c.values[j].len() + c.diverged, 12);
            assert!(c.values[j].windows(2).all(|w| w[0] <= w[1]), "sorted");
        }
    }
    let files = figures::render_sweep(
        &d,
        &FigureOptions {
            format: Format::Both,
            size: SIZE,
        },
    )
    .unwrap();
    assert_eq!(
        files.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        ["mc-distribution.svg", "mc-distribution.png"]
    );
    for (name, bytes) in &files {
        let img = if name.ends_with(".svg") {
            rasterise(&parse_svg(bytes))
        } else {
            decode_png(bytes)
        };
        check_sweep_figure(name, &img, &d, SIZE);
    }
}

/// The text of every text node with its font size (px).
fn sized_texts(tree: &usvg::Tree) -> Vec<(String, f32)> {
    fn walk(g: &usvg::Group, out: &mut Vec<(String, f32)>) {
        for n in g.children() {
            match n {
                usvg::Node::Group(g) => walk(g, out),
                usvg::Node::Text(t) => {
                    for c in t.chunks() {
                        for s in c.spans() {
                            out.push((c.text().to_string(), s.font_size().get()));
                        }
                    }
                }
                _ => {}
            }
        }
    }
    let mut out = vec![];
    walk(tree.root(), &mut out);
    out
}

/// The paper's figure set: per case, controller and joint one figure, the case's presets
/// overlaid and named in the legend, each drawn in its own colour in both panels; printed
/// 85 mm wide (240.9 pt), every text is at least 9 pt.
#[test]
fn the_paper_layout_overlays_the_cases_and_prints_at_nine_points() {
    let run = |stem: &str| {
        let mut scn = armlab::preset::parse(armlab::preset::builtin(stem).unwrap()).unwrap();
        scn.sim.duration_s = 2.0;
        scn.lab.controllers = vec![ControllerKind::ComputedTorque, ControllerKind::FuzzyFnn];
        FigureData::from_lab_run(&scn, stem)
    };
    let set = figures::PaperSet {
        case: figures::PaperCase::Payload,
        runs: vec![
            ("m2 = 2 kg".into(), run("case1-m2-2")),
            ("m2 = 7 kg (Table 3)".into(), run("case1-m2-7")),
        ],
    };
    let opts = FigureOptions {
        format: Format::Both,
        size: SIZE,
    };
    let files = figures::render_paper(std::slice::from_ref(&set), &opts).expect("render");
    let names: Vec<String> = files.iter().map(|(n, _)| n.clone()).collect();
    // The controllers in the one display order, fuzzy + FNN first.
    let keys = ["fuzzy_fnn", "computed_torque"];
    assert_eq!(
        names,
        figures::paper_file_names(&[figures::PaperCase::Payload], &keys, Format::Both)
    );
    assert_eq!(names.len(), 8);
    assert_eq!(names[0], "paper-case1-fuzzy_fnn-joint1.svg");
    assert_eq!(names[7], "paper-case1-computed_torque-joint2.png");
    let size = figures::paper_size(&opts);
    assert_eq!(size, (900, 1170));
    let min_px = 9.0 / 240.94 * size.0 as f32;
    for (name, bytes) in &files {
        let img = if name.ends_with(".svg") {
            let tree = parse_svg(bytes);
            let texts = sized_texts(&tree);
            let all: Vec<&str> = texts.iter().map(|t| t.0.as_str()).collect();
            for want in ["m2 = 2 kg", "m2 = 7 kg (Table 3)", "qd"] {
                assert!(
                    all.contains(&want),
                    "{name}: no legend entry {want:?} in {all:?}"
                );
            }
            for (t, px) in &texts {
                assert!(
                    *px >= min_px,
                    "{name}: {t:?} at {px} px < {min_px} px (9 pt)"
                );
            }
            rasterise(&tree)
        } else {
            decode_png(bytes)
        };
        assert_eq!((img.w, img.h), size, "{name}");
        // Each case's colour is drawn in both panels (position, error) below the header.
        let top = img.h / 5;
        let mid = top + (img.h - top) / 2;
        for colour in [[0x00, 0x72, 0xb2], [0xd5, 0x5e, 0x00]] {
            for r in [(0, top, img.w, mid), (0, mid, img.w, img.h)] {
                let n = img.count_near(colour, r, 12);
                assert!(
                    n >= 60,
                    "{name}: case colour {colour:?} has {n} px in {r:?}"
                );
            }
        }
    }
}
