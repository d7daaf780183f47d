//! The machine a run ran on, as the report lists it: host name, operating system, kernel, CPU
//! model, logical cores, memory, and the marths version. Read from /proc and /etc/os-release
//! where they exist (Linux); an entry that cannot be read says "unknown".

/// (what, value) pairs in report order.
pub fn describe() -> Vec<(&'static str, String)> {
    let read = |p: &str| std::fs::read_to_string(p).ok();
    let unknown = || "unknown".to_string();
    let field = |text: Option<String>, key: &str| {
        text.and_then(|t| {
            t.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_once([':', '=']))
                .map(|(_, v)| v.trim().trim_matches('"').to_string())
        })
    };
    vec![
        (
            "host",
            read("/proc/sys/kernel/hostname")
                .map(|h| h.trim().to_string())
                .unwrap_or_else(unknown),
        ),
        (
            "operating system",
            field(read("/etc/os-release"), "PRETTY_NAME=")
                .unwrap_or_else(|| std::env::consts::OS.into()),
        ),
        (
            "kernel",
            read("/proc/sys/kernel/osrelease")
                .map(|k| k.trim().to_string())
                .unwrap_or_else(unknown),
        ),
        (
            "CPU",
            field(read("/proc/cpuinfo"), "model name")
                .unwrap_or_else(|| std::env::consts::ARCH.into()),
        ),
        (
            "logical cores",
            std::thread::available_parallelism()
                .map(|n| n.get().to_string())
                .unwrap_or_else(|_| unknown()),
        ),
        (
            "memory",
            field(read("/proc/meminfo"), "MemTotal:").unwrap_or_else(unknown),
        ),
        ("marths", env!("CARGO_PKG_VERSION").to_string()),
    ]
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_entry_has_a_value() {
        let m = super::describe();
        assert_eq!(m.len(), 7);
        assert!(m.iter().all(|(_, v)| !v.is_empty()), "{m:?}");
        assert_eq!(m[6].1, env!("CARGO_PKG_VERSION"));
    }
}
