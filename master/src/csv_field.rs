//! One field of the CSV files the master writes (summary.csv, leaderboard.csv): quoted when it
//! holds a comma, a quote or a line break (RFC 4180, quotes doubled), line breaks turned into
//! spaces, so that every row stays on one line for line-based tools.

/// The field `s` as CSV.
pub fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"").replace(['\n', '\r'], " "))
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn quotes_only_what_needs_it() {
        assert_eq!(super::field("ok"), "ok");
        assert_eq!(super::field("a,b"), "\"a,b\"");
        assert_eq!(super::field("say \"x\"\nnext"), "\"say \"\"x\"\" next\"");
    }
}
