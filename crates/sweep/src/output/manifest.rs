//! The manifest of a result folder (`manifest.json`): what ran, from which
//! build, when, and whether it finished; written atomically.

use std::path::Path;
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{Context, Result};
use serde_json::{Value, json};

/// Seconds since the Unix epoch as an ISO 8601 UTC time.
pub fn iso_time(t: SystemTime) -> String {
    let secs = t.duration_since(UNIX_EPOCH).map_or(0, |d| d.as_secs()) as i64;
    let (days, rem) = (secs.div_euclid(86_400), secs.rem_euclid(86_400));
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Makes the output folder of a one-piece run (a continuation, an
/// envelope): refused where it already holds results, unless `force`.
pub fn fresh_folder(out: &Path, force: bool) -> Result<()> {
    if out.join("manifest.json").exists() && !force {
        anyhow::bail!(
            "{} already holds results: use --force to replace them, or another --out",
            out.display()
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // What a killed atomic write leaves (`NAME.tmpPID`).
    remove_leftovers(out, crate::output::table::is_tmp_name)
}

/// Removes the files and folders of `out` whose names `leftover` picks
/// (what a kill can leave behind); a folder that is not there has none.
pub fn remove_leftovers(out: &Path, leftover: impl Fn(&str) -> bool) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(out) else {
        return Ok(());
    };
    for e in entries.flatten() {
        if !leftover(&e.file_name().to_string_lossy()) {
            continue;
        }
        let p = e.path();
        let r = if p.is_dir() {
            std::fs::remove_dir_all(&p)
        } else {
            std::fs::remove_file(&p)
        };
        r.with_context(|| format!("cannot remove the leftover {}", p.display()))?;
    }
    Ok(())
}

/// Removes a file of a result folder that is about to be written again (a
/// manifest, so that a kill in the new write leaves nothing that looks
/// complete); a file that is not there is fine.
pub fn remove_if_present(path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).with_context(|| format!("cannot remove {}", path.display()))
        }
        _ => Ok(()),
    }
}

/// Writes a text file atomically (temporary name, then rename).
pub fn write_text(path: &Path, text: &str) -> Result<()> {
    let tmp = crate::output::table::tmp_path(path);
    crate::output::table::atomically(&tmp, path, || {
        std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))
    })
}

/// Writes JSON atomically.
pub fn write_json(path: &Path, v: &Value) -> Result<()> {
    write_text(path, &(serde_json::to_string_pretty(v)? + "\n"))
}

/// The version and commit of this build.
pub fn version_info() -> Value {
    json!({
        "drillsweep_version": env!("CARGO_PKG_VERSION"),
        "git_commit": option_env!("DRILLSWEEP_GIT_COMMIT").unwrap_or("unknown"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_times() {
        assert_eq!(iso_time(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        let t = UNIX_EPOCH + std::time::Duration::from_secs(1_781_000_000);
        assert_eq!(iso_time(t), "2026-06-09T10:13:20Z");
    }
}
