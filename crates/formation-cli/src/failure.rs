//! How a command fails: bad input (exit status 2) or a run that could not
//! finish (exit status 1).

/// How a command failed, which decides the exit status.
pub enum Failure {
    /// Bad input: exit 2, nothing written.
    Invalid(anyhow::Error),
    /// A run that could not finish: exit 1.
    Run(anyhow::Error),
}

/// Bad input.
pub fn invalid(e: impl Into<anyhow::Error>) -> Failure {
    Failure::Invalid(e.into())
}
