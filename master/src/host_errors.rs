//! The app's words for the host library's errors: marths_host speaks of its API (a start
//! value, a limit, the `rtf` field), the app of its command line. [`cli`] puts the option
//! that gave the value in front, so `marths run` reports `--set ...`, `--limit ...`,
//! `--rtf ...` and `--on-overrun stop` (a missed deadline) as it did when the host named the
//! flags itself.

use marths_host::Error;

/// The message of `e` as the command line reports it.
pub fn cli(e: Error) -> String {
    match &e {
        Error::StartValue { .. } => format!("--set {e}"),
        Error::Limit { .. } => format!("--limit {e}"),
        Error::DeadlineMissed { .. } => format!("--on-overrun stop: {e}"),
        Error::Options {
            option,
            value,
            message,
            ..
        } => match flag(option) {
            Some(f) => format!("{f} {value}: {message}"),
            None => e.to_string(),
        },
        _ => e.to_string(),
    }
}

/// The command-line option of a field of the host's options.
fn flag(option: &str) -> Option<&'static str> {
    Some(match option {
        "rtf" => "--rtf",
        "priority" => "--rt-priority",
        "cpu" => "--cpu",
        "step" | "step_size" => "--step",
        "stop" | "stop_time" => "--stop",
        "output_interval" => "--output-interval",
        "timeout" => "--timeout",
        "call_timeout" => "--step-timeout",
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_host_errors_get_the_flag_that_gave_the_value() {
        let mut sys_err = marths_host::pacing::period_ns(0.001, 0.0).unwrap_err();
        assert!(sys_err.to_string().starts_with("rtf = 0: "), "{sys_err}");
        assert!(
            cli(sys_err.clone()).starts_with("--rtf 0: the real-time factor target"),
            "{}",
            cli(sys_err)
        );
        sys_err = Error::Limit {
            instance: "plant".into(),
            variable: "nope".into(),
            message: "plant has no Real output \"nope\"".into(),
        };
        assert_eq!(
            cli(sys_err),
            "--limit plant.nope: plant has no Real output \"nope\""
        );
        let missed = Error::DeadlineMissed {
            step: 0,
            time_s: 0.0009765625,
            message: "deadline missed at step 0".into(),
        };
        assert_eq!(cli(missed), "--on-overrun stop: deadline missed at step 0");
    }
}
