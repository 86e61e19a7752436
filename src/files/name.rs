//! The names of the files armlab writes: plain file names in the folder chosen.

/// Why `name` cannot be the name of a file armlab writes in its folder: empty, `.` or `..`,
/// with a path separator (`/`, `\\`), or with a control character. A journal's stem, a preset's
/// stem and every file name of an export go through here: nothing is written outside the
/// folder chosen, and no name carries a terminal escape.
pub fn plain_name(name: &std::ffi::OsStr) -> Result<(), &'static str> {
    let Some(name) = name.to_str() else {
        return Err("not UTF-8");
    };
    if name.is_empty() {
        Err("empty")
    } else if name == "." || name == ".." {
        Err("`.` and `..` are folders")
    } else if name.contains(['/', '\\']) {
        Err("a path separator (/ or \\) in it")
    } else if name.chars().any(char::is_control) {
        Err("a control character in it")
    } else {
        Ok(())
    }
}
