//! What the app prints to stdout: [`say`] writes and flushes, and a closed pipe
//! (`marths ... | head`) ends the output quietly.

/// Print to stdout; a closed pipe ends the output quietly.
pub fn say(text: &str) {
    use std::io::Write;
    let mut o = std::io::stdout().lock();
    let _ = o.write_all(text.as_bytes()).and_then(|_| o.flush());
}
