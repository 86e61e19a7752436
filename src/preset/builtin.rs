//! The presets compiled into the binary: the paper's cases, a nominal plant and a divergence
//! demonstration, so that `armlab run case1-m2-3` works on a fresh machine with no files.

/// The presets compiled into the binary: (stem, TOML text). The first is the default.
pub const BUILTIN: &[(&str, &str)] = &[
    ("case1-m2-3", include_str!("../../presets/case1-m2-3.toml")),
    ("case1-m2-2", include_str!("../../presets/case1-m2-2.toml")),
    ("case1-m2-5", include_str!("../../presets/case1-m2-5.toml")),
    ("case1-m2-7", include_str!("../../presets/case1-m2-7.toml")),
    ("case2-b50", include_str!("../../presets/case2-b50.toml")),
    ("case2-b100", include_str!("../../presets/case2-b100.toml")),
    ("case2-b150", include_str!("../../presets/case2-b150.toml")),
    ("nominal", include_str!("../../presets/nominal.toml")),
    (
        "diverge-demo",
        include_str!("../../presets/diverge-demo.toml"),
    ),
];

/// The stems of the three presets the paper tables (Tables 2, 3, 4).
pub const TABLED: [&str; 3] = ["case1-m2-3", "case1-m2-7", "case2-b100"];

/// The built-in preset text of `stem`, if there is one.
pub fn builtin(stem: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(s, _)| *s == stem).map(|(_, t)| *t)
}
