//! The name of the host this process runs on, for default names in logs.

/// The kernel's host name (`/proc/sys/kernel/hostname`, else `$HOSTNAME`), trimmed, with
/// anything but letters, digits, `-`, `_` and `.` replaced by `-`; `None` if neither is set.
pub fn host_name() -> Option<String> {
    let raw = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .or_else(|| std::env::var("HOSTNAME").ok())?;
    let name: String = raw
        .trim()
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect();
    (!name.is_empty()).then_some(name)
}

/// A default name for one process on this host: `HOST-PID` (`bha-worker-PID` if the host has
/// no name). The process id tells apart several processes on one host.
pub fn default_process_name(fallback_prefix: &str) -> String {
    let pid = std::process::id();
    match host_name() {
        Some(host) => format!("{host}-{pid}"),
        None => format!("{fallback_prefix}-{pid}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_name_ends_with_the_process_id_and_is_printable() {
        let name = default_process_name("bha-worker");
        assert!(
            name.ends_with(&format!("-{}", std::process::id())),
            "{name}"
        );
        assert!(name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c)));
        if let Some(host) = host_name() {
            assert!(name.starts_with(&host));
        }
    }
}
