//! The reference pages that are generated rather than written: the command-line reference of
//! docs/cli.md from the clap definitions ([`crate::cli::args`]) and the key table of
//! docs/keys.md from the keymap ([`crate::app::keymap`]). The preset schema of docs/schema.md is
//! [`crate::schema::markdown_table`]. `tests/docs.rs` keeps each file equal to its generator.
//!
//! Pure text out, no I/O. This module reads the top floors (cli, app) and nothing imports it.

use clap::CommandFactory;

use crate::app::keymap::{KEYMAP, key_label};
use crate::cli::args::Cli;

/// Every command's `--help` text, as `armlab … --help` prints it, one section per command in
/// the order `armlab --help` lists them (subcommands after their parent).
pub fn cli_markdown() -> String {
    let mut out = String::new();
    section(&Cli::command(), &["armlab"], &mut out);
    out
}

/// What `path --help` prints: clap's own rendering of the help request.
fn help_of(path: &[&str]) -> String {
    let mut args = path.to_vec();
    args.push("--help");
    match Cli::command().try_get_matches_from(args) {
        Err(e) => e.render().to_string(),
        Ok(_) => unreachable!("--help is an error clap renders"),
    }
}

/// One command's section, then its subcommands' (clap's own `help` left out).
fn section(cmd: &clap::Command, path: &[&str], out: &mut String) {
    let help = help_of(path);
    let help: Vec<&str> = help.trim_end().lines().map(str::trim_end).collect();
    out.push_str(&format!(
        "### `{}`\n\n```text\n{}\n```\n\n",
        path.join(" "),
        help.join("\n")
    ));
    for sub in cmd.get_subcommands().filter(|s| s.get_name() != "help") {
        let mut child = path.to_vec();
        child.push(sub.get_name());
        section(sub, &child, out);
    }
}

/// The workbench's keymap as a Markdown table, in help order: the keys, what they do (the help
/// overlay's line) and when the footer shows them, with its label.
pub fn keys_markdown() -> String {
    let mut s = String::from("| keys | action | footer |\n|---|---|---|\n");
    for b in KEYMAP {
        let keys = b
            .keys
            .iter()
            .map(|k| format!("`{}`", key_label(k)))
            .collect::<Vec<_>>()
            .join(" ");
        let footer = match (b.footer, b.panels.is_empty()) {
            (None, _) => String::new(),
            (Some(label), true) => format!("`{label}`, always"),
            (Some(label), false) => {
                let panels: Vec<&str> = b.panels.iter().map(|p| p.title()).collect();
                format!("`{label}`, with {} in focus", panels.join(", "))
            }
        };
        let cell = |t: &str| t.replace('|', "\\|");
        s.push_str(&format!(
            "| {} | {} | {} |\n",
            keys,
            cell(b.help),
            cell(&footer)
        ));
    }
    s
}
