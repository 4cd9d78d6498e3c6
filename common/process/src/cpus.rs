//! The CPU limit a process runs under, read from its cgroup: v1 `cpu.cfs_quota_us` over
//! `cpu.cfs_period_us`, v2 `cpu.max`. `std::thread::available_parallelism`, which picks the
//! default thread counts, already honours this limit (rounded down, at least 1); this module
//! says what the limit is, so a start-up log line can show why a container got the threads it
//! got. Where both hierarchies exist (the hybrid layout), the v1 `cpu` controller is the one in
//! force, as for `std`.

use std::fmt;
use std::path::{Path, PathBuf};

/// The CPU bandwidth limit of a cgroup.
#[derive(Clone, Debug, PartialEq)]
pub struct CpuQuota {
    /// The cgroup version the limit was read from: 1 or 2.
    pub version: u8,
    /// CPU time the cgroup may use per period, in µs; `None`: no limit.
    pub quota_us: Option<u64>,
    /// The length of the period, in µs.
    pub period_us: u64,
    /// The cgroup directory that holds the limit (the tightest one on the way to the root).
    pub dir: PathBuf,
}

impl CpuQuota {
    /// The CPUs the quota allows (e.g. 0.25), or `None` without a limit.
    pub fn cpus(&self) -> Option<f64> {
        self.quota_us
            .map(|q| q as f64 / self.period_us.max(1) as f64)
    }
}

impl fmt::Display for CpuQuota {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.cpus() {
            Some(cpus) => write!(f, "{cpus} CPUs")?,
            None => f.write_str("no limit")?,
        }
        // How each version writes "no limit".
        let none = if self.version == 1 { "-1" } else { "max" };
        let quota = self
            .quota_us
            .map_or_else(|| none.to_string(), |q| q.to_string());
        let (dir, period) = (self.dir.display(), self.period_us);
        match self.version {
            1 => write!(
                f,
                " (cgroup v1 {dir}: cpu.cfs_quota_us {quota}, cpu.cfs_period_us {period})"
            ),
            _ => write!(f, " (cgroup v2 {dir}: cpu.max \"{quota} {period}\")"),
        }
    }
}

/// The CPU limit of this process's cgroup, or why it cannot be read (not Linux, no cgroup
/// `cpu` controller mounted).
pub fn cpu_quota() -> Result<CpuQuota, String> {
    let read = |path: &str| std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"));
    let cgroups = read("/proc/self/cgroup")?;
    let mountinfo = read("/proc/self/mountinfo")?;
    let (version, group) =
        own_cgroup(&cgroups).ok_or("/proc/self/cgroup names no cgroup with the cpu controller")?;
    let (root, mount) = cgroup_mount(&mountinfo, version)
        .ok_or_else(|| format!("no cgroup v{version} cpu controller is mounted"))?;
    // The cgroup's path is relative to the hierarchy's root; the mount shows `root` of it.
    let relative = group
        .strip_prefix(root)
        .unwrap_or("")
        .trim_start_matches('/');
    let start = match relative {
        "" => PathBuf::from(mount),
        r => Path::new(mount).join(r),
    };
    tightest(&start, Path::new(mount), version)
        .ok_or_else(|| format!("no cgroup CPU limit file under {}", start.display()))
}

/// The cgroup of this process that holds its CPU limit, from `/proc/self/cgroup`: `(1, path)`
/// for a v1 hierarchy with the `cpu` controller, else `(2, path)` for the v2 one.
fn own_cgroup(proc_self_cgroup: &str) -> Option<(u8, &str)> {
    let mut v2 = None;
    for line in proc_self_cgroup.lines() {
        let mut fields = line.splitn(3, ':');
        let (_, controllers, path) = (fields.next()?, fields.next()?, fields.next()?);
        if controllers.is_empty() {
            v2 = Some((2, path));
        } else if controllers.split(',').any(|c| c == "cpu") {
            return Some((1, path));
        }
    }
    v2
}

/// The `(root, mount point)` of the cgroup hierarchy of `version` that holds the `cpu`
/// controller, from `/proc/self/mountinfo` (fields: id, parent, device, root, mount point,
/// options, optional fields, `-`, type, source, super options).
fn cgroup_mount(mountinfo: &str, version: u8) -> Option<(&str, &str)> {
    mountinfo.lines().find_map(|line| {
        let (mount, fs) = line.split_once(" - ")?;
        let mount: Vec<&str> = mount.split(' ').collect();
        let mut fs = fs.split(' ');
        let (kind, _source, options) = (fs.next()?, fs.next()?, fs.next().unwrap_or(""));
        let wanted = match version {
            1 => kind == "cgroup" && options.split(',').any(|o| o == "cpu"),
            _ => kind == "cgroup2",
        };
        (wanted && mount.len() >= 5).then(|| (mount[3], mount[4]))
    })
}

/// The tightest limit from `dir` up to `mount` (a child cannot use more than its parents).
fn tightest(dir: &Path, mount: &Path, version: u8) -> Option<CpuQuota> {
    let mut best: Option<CpuQuota> = None;
    for d in dir.ancestors().take_while(|d| d.starts_with(mount)) {
        let Some((quota_us, period_us)) = read_limit(d, version) else {
            continue;
        };
        let q = CpuQuota {
            version,
            quota_us,
            period_us,
            dir: d.to_path_buf(),
        };
        let tighter = match (&best, q.cpus()) {
            (None, _) => true,
            (Some(b), Some(c)) => b.cpus().is_none_or(|bc| c < bc),
            (Some(_), None) => false,
        };
        if tighter {
            best = Some(q);
        }
    }
    best
}

/// The `(quota, period)` in µs of one cgroup directory, if it has the files.
fn read_limit(dir: &Path, version: u8) -> Option<(Option<u64>, u64)> {
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
    match version {
        1 => parse_v1(&read("cpu.cfs_quota_us")?, &read("cpu.cfs_period_us")?),
        _ => parse_cpu_max(&read("cpu.max")?),
    }
}

/// cgroup v1: `cpu.cfs_quota_us` (-1: no limit) and `cpu.cfs_period_us`.
fn parse_v1(quota: &str, period: &str) -> Option<(Option<u64>, u64)> {
    let quota: i64 = quota.trim().parse().ok()?;
    let period: u64 = period.trim().parse().ok()?;
    Some((u64::try_from(quota).ok(), period))
}

/// cgroup v2: `cpu.max` is `QUOTA PERIOD` or `max PERIOD`.
fn parse_cpu_max(text: &str) -> Option<(Option<u64>, u64)> {
    let mut fields = text.split_whitespace();
    let quota = match fields.next()? {
        "max" => None,
        q => Some(q.parse().ok()?),
    };
    let period = fields.next().map_or(Some(100_000), |p| p.parse().ok())?;
    Some((quota, period))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `/proc/self/cgroup` and `/proc/self/mountinfo` in a Docker 20.10 container on a cgroup v1
    /// host (host cgroup namespace): the group is the container's, mounted as the root.
    const V1_CGROUP: &str = "12:pids:/docker/ab12\n4:cpu,cpuacct:/docker/ab12\n0::/system.slice\n";
    const V1_MOUNTINFO: &str = "\
845 844 0:62 / /sys/fs/cgroup ro,nosuid - tmpfs tmpfs rw,mode=755
850 845 0:29 /docker/ab12 /sys/fs/cgroup/cpu,cpuacct ro,nosuid shared:9 - cgroup cgroup rw,cpu,cpuacct
851 845 0:30 /docker/ab12 /sys/fs/cgroup/cpuset ro,nosuid - cgroup cgroup rw,cpuset
";
    /// The same on a cgroup v2 host (private cgroup namespace).
    const V2_CGROUP: &str = "0::/\n";
    const V2_MOUNTINFO: &str =
        "700 690 0:27 / /sys/fs/cgroup ro,nosuid,nodev,noexec - cgroup2 cgroup rw,nsdelegate\n";

    #[test]
    fn finds_the_v1_cpu_hierarchy_before_the_v2_one() {
        assert_eq!(own_cgroup(V1_CGROUP), Some((1, "/docker/ab12")));
        assert_eq!(
            cgroup_mount(V1_MOUNTINFO, 1),
            Some(("/docker/ab12", "/sys/fs/cgroup/cpu,cpuacct"))
        );
        // `cpuset` is not `cpu`.
        assert_eq!(own_cgroup("3:cpuset:/\n"), None);
    }

    #[test]
    fn finds_the_v2_hierarchy() {
        assert_eq!(own_cgroup(V2_CGROUP), Some((2, "/")));
        assert_eq!(cgroup_mount(V2_MOUNTINFO, 2), Some(("/", "/sys/fs/cgroup")));
        assert_eq!(cgroup_mount(V2_MOUNTINFO, 1), None);
    }

    #[test]
    fn reads_quotas_and_their_absence() {
        assert_eq!(
            parse_v1("25000\n", "100000\n"),
            Some((Some(25_000), 100_000))
        );
        assert_eq!(parse_v1("-1\n", "100000\n"), Some((None, 100_000)));
        assert_eq!(
            parse_cpu_max("150000 100000\n"),
            Some((Some(150_000), 100_000))
        );
        assert_eq!(parse_cpu_max("max 100000\n"), Some((None, 100_000)));
        assert_eq!(parse_cpu_max("lots\n"), None);
    }

    #[test]
    fn says_the_cpus_and_where_they_come_from() {
        let v1 = CpuQuota {
            version: 1,
            quota_us: Some(25_000),
            period_us: 100_000,
            dir: "/sys/fs/cgroup/cpu".into(),
        };
        assert_eq!(
            v1.to_string(),
            "0.25 CPUs (cgroup v1 /sys/fs/cgroup/cpu: cpu.cfs_quota_us 25000, cpu.cfs_period_us 100000)"
        );
        let v2 = CpuQuota {
            version: 2,
            quota_us: None,
            period_us: 100_000,
            dir: "/sys/fs/cgroup".into(),
        };
        assert_eq!(
            v2.to_string(),
            "no limit (cgroup v2 /sys/fs/cgroup: cpu.max \"max 100000\")"
        );
    }

    #[test]
    fn the_tightest_limit_on_the_way_to_the_root_wins() {
        let tmp = std::env::temp_dir().join(format!("bha-cpus-{}", std::process::id()));
        let child = tmp.join("a/b");
        std::fs::create_dir_all(&child).unwrap();
        std::fs::write(tmp.join("cpu.max"), "max 100000\n").unwrap();
        std::fs::write(tmp.join("a/cpu.max"), "50000 100000\n").unwrap();
        std::fs::write(child.join("cpu.max"), "200000 100000\n").unwrap();
        let q = tightest(&child, &tmp, 2).unwrap();
        std::fs::remove_dir_all(&tmp).unwrap();
        assert_eq!(q.cpus(), Some(0.5));
        assert_eq!(q.dir, tmp.join("a"));
    }
}
