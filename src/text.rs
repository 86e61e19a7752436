//! Text that reaches the terminal: anything that came from outside (a preset's name, a file
//! name, a value typed or pasted) is made printable first, so no control character can move the
//! cursor, retitle the window or clear the screen.

/// `s` with every control character escaped (`\u{1b}` for ESC, `\n` for a newline): safe to
/// put on one line of a terminal.
pub fn printable(s: &str) -> String {
    if !s.chars().any(char::is_control) {
        return s.to_string();
    }
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_default().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_characters_are_escaped() {
        assert_eq!(printable("x\u{1b}]0;PWNED\u{7}"), "x\\u{1b}]0;PWNED\\u{7}");
        assert_eq!(printable("a\nb"), "a\\nb");
        assert_eq!(printable("m² · ėm"), "m² · ėm");
    }
}
