//! The host's logger (placeholder until the C ABI lands).
#[derive(Clone, Default)]
pub struct Logger;
impl Logger {
    pub fn log_ok(&self, _instance: &str, _category: &str, _message: &str) {}
    pub fn log_warning(&self, _instance: &str, _category: &str, _message: &str) {}
}
