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

/// A number as a message quotes it, as short as it reads: `1500`, `0.001`, `1e308`, `5e-324`
/// (not 300 digits).
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let plain = self.0.to_string();
        if plain.len() <= 20 {
            f.write_str(&plain)
        } else {
            write!(f, "{:e}", self.0)
        }
    }
}

/// Bad input: the message says what and where. The binary exits with code 2.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// An error and its causes, joined by `": "`, as `{:#}` prints them, without a cause that
/// only repeats the message before it: a library error that wraps another and also prints it
/// (Parquet's `External: No space left on device (os error 28)` over the same I/O error)
/// says it once.
pub fn chain_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if text.is_empty() {
            text = part;
        } else if !text.ends_with(&part) {
            text.push_str(": ");
            text.push_str(&part);
        }
    }
    text
}

#[cfg(test)]
mod tests {
    use super::chain_text;

    #[test]
    fn a_cause_that_repeats_the_message_before_it_is_said_once() {
        let io = std::io::Error::from_raw_os_error(28);
        let e = anyhow::Error::new(parquet::errors::ParquetError::External(Box::new(io)))
            .context("cannot write out/timeseries.parquet");
        assert_eq!(
            chain_text(&e),
            format!(
                "cannot write out/timeseries.parquet: External: {}",
                std::io::Error::from_raw_os_error(28)
            )
        );
        // Causes that say something new are all kept, in order.
        let e = anyhow::anyhow!("inner").context("middle").context("outer");
        assert_eq!(chain_text(&e), "outer: middle: inner");
        assert_eq!(chain_text(&e), format!("{e:#}"));
    }
}
