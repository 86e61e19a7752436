//! The tuning panel's line editor for an exact value: `tui-input`'s [`Input`] (the text and a
//! cursor, edited by grapheme) with what the workbench adds: a length limit, the whole text
//! selected when the line opens and after a rejected entry (the first character typed replaces
//! it; an arrow, Home or End keeps it and moves), and the reason of the last rejection. The
//! state lives here, in the app; the UI only draws it.

use tui_input::{Input, InputRequest};

/// The longest text the line takes (characters).
pub const MAX_CHARS: usize = 40;

/// An editing key of the input line (besides typing a character and Backspace).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LineEdit {
    /// The cursor one character left.
    Left,
    /// The cursor one character right.
    Right,
    /// The cursor to the start.
    Home,
    /// The cursor to the end.
    End,
    /// Delete the character under the cursor.
    Delete,
    /// Delete the whole line (Ctrl-U).
    Clear,
}

/// The input line's text, cursor, selection and last rejection.
#[derive(Clone, Debug, Default)]
pub struct LineEditor {
    input: Input,
    /// The whole text is selected: typing replaces it, Backspace or Delete clears it.
    selected: bool,
    /// Why the last entry was refused, until the text is edited.
    rejected: Option<String>,
}

impl PartialEq for LineEditor {
    fn eq(&self, other: &Self) -> bool {
        self.value() == other.value()
            && self.cursor() == other.cursor()
            && self.selected == other.selected
            && self.rejected == other.rejected
    }
}

impl LineEditor {
    /// A line holding `text`, the cursor at its end, the whole text selected.
    pub fn new(text: &str) -> Self {
        LineEditor {
            input: Input::new(text.chars().take(MAX_CHARS).collect()),
            selected: true,
            rejected: None,
        }
    }

    /// The text.
    pub fn value(&self) -> &str {
        self.input.value()
    }

    /// Characters before the cursor.
    pub fn cursor(&self) -> usize {
        self.input.cursor()
    }

    /// True while the whole text is selected (the next character typed replaces it).
    pub fn selected(&self) -> bool {
        self.selected && !self.value().is_empty()
    }

    /// The first column of the text to show in `width` columns, so that the cursor is seen.
    pub fn scroll(&self, width: usize) -> usize {
        self.input.visual_scroll(width)
    }

    /// Why the last entry was refused, while the text is as it was.
    pub fn rejected(&self) -> Option<&str> {
        self.rejected.as_deref()
    }

    /// Notes that the text was refused, and why: the text stays, selected, to be typed over
    /// or edited.
    pub fn reject(&mut self, why: String) {
        self.rejected = Some(why);
        self.selected = true;
    }

    /// Types `c` at the cursor (over the selection); nothing beyond [`MAX_CHARS`].
    pub fn type_char(&mut self, c: char) {
        if self.selected() {
            self.input.reset();
        }
        self.selected = false;
        if self.value().chars().count() < MAX_CHARS {
            self.input.handle(InputRequest::InsertChar(c));
        }
        self.rejected = None;
    }

    /// Backspace: the character before the cursor (or the selection).
    pub fn backspace(&mut self) {
        self.edit_text(InputRequest::DeletePrevChar);
    }

    /// An editing key.
    pub fn edit(&mut self, e: LineEdit) {
        let motion = match e {
            LineEdit::Left => InputRequest::GoToPrevChar,
            LineEdit::Right => InputRequest::GoToNextChar,
            LineEdit::Home => InputRequest::GoToStart,
            LineEdit::End => InputRequest::GoToEnd,
            LineEdit::Delete => return self.edit_text(InputRequest::DeleteNextChar),
            LineEdit::Clear => return self.edit_text(InputRequest::DeleteLine),
        };
        self.selected = false;
        self.input.handle(motion);
    }

    /// A change of the text: over a selection, the selection goes.
    fn edit_text(&mut self, r: InputRequest) {
        if self.selected() {
            self.input.reset();
        } else {
            self.input.handle(r);
        }
        self.selected = false;
        self.rejected = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn typed(e: &mut LineEditor, s: &str) {
        s.chars().for_each(|c| e.type_char(c));
    }

    #[test]
    fn typing_replaces_the_selection_and_keys_edit_at_the_cursor() {
        let mut e = LineEditor::new("45");
        assert!(e.selected() && e.cursor() == 2);
        typed(&mut e, "50");
        assert_eq!((e.value(), e.cursor()), ("50", 2));
        e.edit(LineEdit::Home);
        typed(&mut e, "1");
        assert_eq!((e.value(), e.cursor()), ("150", 1));
        e.edit(LineEdit::Right);
        e.backspace();
        assert_eq!((e.value(), e.cursor()), ("10", 1));
        e.edit(LineEdit::Delete);
        assert_eq!(e.value(), "1");
        e.edit(LineEdit::End);
        typed(&mut e, ".5");
        assert_eq!(e.value(), "1.5");
        e.edit(LineEdit::Clear);
        assert_eq!((e.value(), e.cursor()), ("", 0));
    }

    #[test]
    fn a_rejected_entry_stays_selected_until_edited() {
        let mut e = LineEditor::new("45");
        e.edit(LineEdit::End);
        typed(&mut e, "e13");
        e.reject("above 1e12".into());
        assert_eq!((e.value(), e.rejected()), ("45e13", Some("above 1e12")));
        // New keys do not append to the rejected text: they replace it.
        typed(&mut e, "7");
        assert_eq!((e.value(), e.rejected()), ("7", None));
        e.reject("no".into());
        // An arrow keeps the text, to fix it in place.
        e.edit(LineEdit::Left);
        assert!(!e.selected());
        assert_eq!((e.value(), e.cursor()), ("7", 0));
    }

    #[test]
    fn the_line_takes_at_most_forty_characters() {
        let mut e = LineEditor::new("");
        typed(&mut e, &"9".repeat(50));
        assert_eq!(e.value().len(), MAX_CHARS);
    }
}
