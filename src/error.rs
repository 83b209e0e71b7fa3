//! Error values of the library. Each names what is wrong, its value and what is allowed.

/// A non-physical or out-of-range parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value} is not allowed: expected {allowed}")]
pub struct ParamError {
    /// The parameter's name as the user knows it.
    pub name: String,
    /// The offending value, as written.
    pub value: String,
    /// The allowed range in words.
    pub allowed: String,
}

impl ParamError {
    pub fn new(
        name: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// Bad input: the message says what and where. The binary exits with code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);
