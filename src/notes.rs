//! What the library has to say, handed to its caller rather than printed:
//! the command line prints it (the report on stdout, the rest on stderr),
//! the Python package turns the warnings into Python warnings and drops the
//! rest (it has the tables).

use std::sync::{Arc, Mutex};

/// One thing the library says.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Note {
    /// The tables as text (`despin run`'s stdout).
    Report(String),
    /// A closing line: runs done, each group's mean, the files written.
    Summary(String),
    /// Something the user should know: a damaged file removed and its
    /// runs redone, a dropped format's files removed, censored runs in an
    /// output, an output with no indices, a round's target not reached.
    Warning(String),
    /// Progress between rounds of a precision campaign.
    Progress(String),
}

/// Where [`Note`]s go: the caller's choice.
#[derive(Clone)]
pub struct Notes(Sink);

#[derive(Clone)]
enum Sink {
    /// The command line: the report to stdout, the rest to stderr.
    Print,
    /// Kept for the caller to read ([`Notes::taken`]).
    Keep(Arc<Mutex<Vec<Note>>>),
}

impl std::fmt::Debug for Notes {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self.0 {
            Sink::Print => "Notes::printing()",
            Sink::Keep(_) => "Notes::kept()",
        })
    }
}

impl Default for Notes {
    fn default() -> Self {
        Notes::printing()
    }
}

impl Notes {
    /// The command line's: the report on stdout, every other note a line on
    /// stderr (`despin: ...` where it is not a summary's own line).
    pub fn printing() -> Notes {
        Notes(Sink::Print)
    }

    /// Kept, in order, for the caller ([`Notes::taken`]).
    pub fn kept() -> Notes {
        Notes(Sink::Keep(Arc::new(Mutex::new(Vec::new()))))
    }

    /// Says `note`.
    pub fn say(&self, note: Note) {
        match &self.0 {
            Sink::Print => match note {
                Note::Report(text) => crate::out!("{text}"),
                Note::Summary(line) => crate::errln!("{line}"),
                Note::Warning(line) | Note::Progress(line) => crate::errln!("despin: {line}"),
            },
            Sink::Keep(kept) => kept.lock().unwrap_or_else(|e| e.into_inner()).push(note),
        }
    }

    /// A warning.
    pub fn warn(&self, line: impl Into<String>) {
        self.say(Note::Warning(line.into()));
    }

    /// A closing line.
    pub fn summary(&self, line: impl Into<String>) {
        self.say(Note::Summary(line.into()));
    }

    /// The notes kept so far, taken out (none for a printing sink).
    pub fn taken(&self) -> Vec<Note> {
        match &self.0 {
            Sink::Print => Vec::new(),
            Sink::Keep(kept) => std::mem::take(&mut *kept.lock().unwrap_or_else(|e| e.into_inner())),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kept_notes_come_back_in_order_once() {
        let notes = Notes::kept();
        notes.warn("removed chunks/3.arrow");
        notes.say(Note::Report("tables".into()));
        notes.summary("  g: 2 ok");
        assert_eq!(
            notes.taken(),
            [
                Note::Warning("removed chunks/3.arrow".into()),
                Note::Report("tables".into()),
                Note::Summary("  g: 2 ok".into())
            ]
        );
        assert!(notes.taken().is_empty());
        // A clone says into the same place.
        notes.clone().warn("again");
        assert_eq!(notes.taken(), [Note::Warning("again".into())]);
    }
}
