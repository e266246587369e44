//! The caps on a whole scan ([`ScanCaps`]): its ticks, its lines and the bytes of its tables.
//! One line keeps [`crate::tol::MAX_TICKS`] for itself; these bound the scan they add up to,
//! so that a config whose scan would run for days or fill a disk (`cscan.max_prf_hz = 1e-3`:
//! 2.5e9 ticks, about 1 TB of `scan.csv`) is refused before it is planned, naming the key
//! that makes it so (`budget.rs` estimates; docs/hardening.md lists the caps).
//!
//! Each cap has a default and an environment variable that sets it, as the input files' caps
//! have theirs (`LIEPLAN_MAX_INPUT_MIB`, `src/input.rs`): [`TICKS_ENV`], [`LINES_ENV`],
//! [`OUTPUT_ENV`], each a whole number > 0. [`TABLES_ENV`] is not a cap but a budget: the
//! memory a scan may keep its lines' tables in (`line/tables.rs`), 0 allowed.
//!
//! A plan (`lieplan plan`) has a cap of its own on the bytes of its tables, [`PLAN_OUTPUT_ENV`]
//! ([`plan_output_bytes`], checked by `write/plan.rs` before a file is created): one plan stays
//! under [`crate::tol::MAX_TICKS`], but `motion.max_acceleration_mm_s2 = 1e-6` or
//! `motion.period_s = 1e-6` kept it there and wrote gigabytes. Its own variable, so that
//! raising a scan's cap for a long scan does not raise a plan's; the same default.

use super::error::ScanError;

/// The environment variable of the ticks of a scan (a whole number).
pub const TICKS_ENV: &str = "LIEPLAN_MAX_SCAN_TICKS";
/// The environment variable of the lines of a scan (a whole number).
pub const LINES_ENV: &str = "LIEPLAN_MAX_SCAN_LINES";
/// The environment variable of the bytes of a scan's tables, in MiB (a whole number).
pub const OUTPUT_ENV: &str = "LIEPLAN_MAX_SCAN_OUTPUT_MIB";

/// The environment variable of the memory a scan keeps its lines' tables in, MiB (a whole
/// number, 0 to keep none: each is then rebuilt when it is needed).
pub const TABLES_ENV: &str = "LIEPLAN_SCAN_TABLES_MIB";

/// Default ticks of a scan: as many as one plan may have (about 28 h at 1 ms, 111 h at 4 ms).
pub const DEFAULT_TICKS: u64 = crate::tol::MAX_TICKS;
/// Default lines of a scan (was `index::MAX_LINES`, for `cscan.index_mm` alone).
pub const DEFAULT_LINES: u64 = 100_000;
/// Default size of a scan's tables (`scan.csv` and `triggers.csv`), MiB: 16 GiB.
pub const DEFAULT_OUTPUT_MIB: u64 = 16 * 1024;
/// The environment variable of the bytes of a plan's tables (`trajectory.csv`, the rivals'
/// `trajectory-<method>.csv`, `joints.csv`), in MiB (a whole number).
pub const PLAN_OUTPUT_ENV: &str = "LIEPLAN_MAX_PLAN_OUTPUT_MIB";
/// Default size of a plan's tables, MiB: 16 GiB, as a scan's (the 10⁷-tick plan of
/// docs/hardening.md, "Scale", writes 4.6 GB).
pub const DEFAULT_PLAN_OUTPUT_MIB: u64 = 16 * 1024;

/// Default memory of a scan's kept tables, MiB: every line's for scans of up to about 5,000
/// lines of 100 mm (13 kB a line), none beyond about 50,000.
pub const DEFAULT_TABLES_MIB: u64 = 64;

const MIB: u64 = 1 << 20;

/// The caps in force.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScanCaps {
    /// Most ticks of a scan ([`TICKS_ENV`]).
    pub ticks: u64,
    /// Most lines of a scan ([`LINES_ENV`]).
    pub lines: u64,
    /// Most bytes of a scan's tables ([`OUTPUT_ENV`], in MiB there).
    pub output_bytes: u64,
    /// Bytes of memory the lines' probe and arc tables may be kept in ([`TABLES_ENV`]), the
    /// rest rebuilt when needed.
    pub tables_bytes: u64,
}

impl ScanCaps {
    /// The caps: each environment variable when set, else its default.
    ///
    /// # Errors
    /// [`ScanError::Budget`] naming the variable when it is set but not a whole number > 0.
    pub fn from_env() -> Result<ScanCaps, ScanError> {
        let output_mib = read(OUTPUT_ENV, DEFAULT_OUTPUT_MIB, u64::MAX / MIB, 1)?;
        Ok(ScanCaps {
            ticks: read(TICKS_ENV, DEFAULT_TICKS, u64::MAX, 1)?,
            lines: read(LINES_ENV, DEFAULT_LINES, usize::MAX as u64, 1)?,
            output_bytes: output_mib * MIB,
            tables_bytes: read(TABLES_ENV, DEFAULT_TABLES_MIB, u64::MAX / MIB, 0)? * MIB,
        })
    }
}

/// The most bytes a plan's tables may take ([`PLAN_OUTPUT_ENV`], in MiB there).
///
/// # Errors
/// `(keys, message)` naming the variable when it is set but not a whole number > 0 (the
/// caller's error type carries them, as [`ScanError::Budget`] does a scan's).
pub fn plan_output_bytes() -> Result<u64, (String, String)> {
    Ok(parse(PLAN_OUTPUT_ENV, DEFAULT_PLAN_OUTPUT_MIB, u64::MAX / MIB, 1)? * MIB)
}

/// [`parse`] as a scan's refusal ([`ScanError::Budget`]).
fn read(var: &'static str, default: u64, most: u64, least: u64) -> Result<u64, ScanError> {
    parse(var, default, most, least).map_err(|(keys, message)| ScanError::Budget { keys, message })
}

/// The whole number in `var`, from `least` to `most`, else `default` when it is not set; else
/// the variable and why (keys, message).
fn parse(var: &'static str, default: u64, most: u64, least: u64) -> Result<u64, (String, String)> {
    let bad = |v: &str| {
        (
            format!("the environment variable {var}"),
            format!(
                "\"{}\" is not a whole number{}",
                crate::quote::quoted(v),
                if least > 0 { " > 0" } else { "" }
            ),
        )
    };
    match std::env::var(var) {
        Err(std::env::VarError::NotPresent) => Ok(default),
        Ok(v) => match v.trim().parse::<u64>() {
            Ok(n) if n >= least && n <= most => Ok(n),
            // a whole number, but more than the unit's bytes or a count can hold
            Ok(n) if n > most => Err((
                format!("the environment variable {var}"),
                format!("{n} is more than the largest value it takes, {most}"),
            )),
            _ => Err(bad(&v)),
        },
        Err(std::env::VarError::NotUnicode(_)) => Err(bad("(not UTF-8)")),
    }
}

/// "raise it with the environment variable VAR=<n>", the end of every refusal by a cap.
pub fn raise_with(var: &str, unit: &str) -> String {
    format!("raise it with the environment variable {var}=<{unit}>")
}

/// The machine's memory, bytes (`MemTotal` of `/proc/meminfo`), or `None` where it cannot be
/// read. For a refusal of work that must hold more than that at once, made whatever the
/// kernel's overcommit setting would let an allocation promise.
pub(crate) fn memory_total_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}
