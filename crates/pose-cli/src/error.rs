//! The CLI's errors and their exit statuses: 2 for input the tool cannot read (a malformed line,
//! a bad option, an unreadable file), 1 when the input was read but some frames have no pose.

use std::fmt;

#[derive(Debug)]
pub enum CliError {
    /// A line of an input file: `FILE:LINE: reason`.
    Input { file: String, line: u64, reason: String },
    /// A wrong argument.
    Usage(String),
    /// A file that cannot be read or written.
    Io(String),
    /// Frames that failed (already reported one by one), with the summary.
    Frames(String),
}

impl CliError {
    pub fn status(&self) -> i32 {
        match self {
            CliError::Frames(_) => 1,
            _ => 2,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Input { file, line, reason } => write!(f, "{file}:{line}: {reason}"),
            CliError::Usage(s) | CliError::Io(s) | CliError::Frames(s) => f.write_str(s),
        }
    }
}

impl From<pose_core::Error> for CliError {
    fn from(e: pose_core::Error) -> Self {
        CliError::Usage(e.to_string())
    }
}
