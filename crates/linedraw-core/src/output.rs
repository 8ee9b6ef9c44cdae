//! Writing output files atomically: into a temporary file beside the target, then renamed, so
//! that a failed or interrupted write never leaves a partial file under the target name.

use crate::error::WriteError;
use std::io::Write;
use std::path::Path;

/// Writes `bytes` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), WriteError> {
    write_atomic_with(path, |w| w.write_all(bytes))
}

/// Writes to `path` atomically what `write` writes (through a buffer, into a temporary file in
/// the same directory, synced, then renamed onto `path`): for outputs too large to hold in
/// memory whole. Where `write` or any step fails the temporary is removed and `path` is left
/// as it was.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), WriteError> {
    let err = |source| WriteError {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path.file_name().ok_or_else(|| {
        err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a file name",
        ))
    })?;
    // Unique per process and per call, so that two writers of the same file (threads or
    // processes) never share a temporary: each renames a whole file into place.
    static NEXT: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);
    let n = NEXT.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let tmp = dir.join(temporary_name(
        &name.to_string_lossy(),
        std::process::id(),
        n,
    ));
    let result = (|| {
        let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
        write(&mut w)?;
        let f = w
            .into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(err)
}

/// The name of [`write_atomic`]'s temporary for the file `name`, written by process `pid` in
/// its `n`-th call: `.NAME.tmpPID-N`, hidden, beside the target.
fn temporary_name(name: &str, pid: u32, n: u64) -> String {
    format!(".{name}.tmp{pid}-{n}")
}

/// The process id that wrote `name` if it is one of [`write_atomic`]'s temporaries
/// (`.NAME.tmpPID-N`), else `None`.
pub fn temporary_writer(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?;
    let at = rest.rfind(".tmp")?;
    let (pid, n) = rest[at + 4..].split_once('-')?;
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (at > 0 && digits(pid) && digits(n)).then(|| pid.parse().ok())?
}

/// Removes from `dir` (not its sub-folders) the temporaries of [`write_atomic`] whose writing
/// process no longer runs on this machine: what a killed run left half written. A temporary
/// of a live process (a writer still at work) is kept. Liveness is read from `/proc`; where
/// there is none, nothing is removed. Returns how many were removed; a missing `dir` is 0.
pub fn remove_stale_temporaries(dir: &Path) -> std::io::Result<usize> {
    let proc = Path::new("/proc/self");
    if !proc.exists() {
        return Ok(0);
    }
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    let mut removed = 0;
    for entry in entries {
        let entry = entry?;
        let Some(pid) = entry.file_name().to_str().and_then(temporary_writer) else {
            continue;
        };
        if Path::new(&format!("/proc/{pid}")).exists() || !entry.file_type()?.is_file() {
            continue;
        }
        match std::fs::remove_file(entry.path()) {
            Ok(()) => removed += 1,
            // Another cleaner was first.
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e),
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_whole_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("linedraw-atomic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.txt");
        write_atomic(&target, b"hello").unwrap();
        write_atomic(&target, b"second").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"second");
        let names: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
        // A directory that does not exist is an error naming the path, not a panic.
        let bad = dir.join("missing").join("x.svg");
        let e = write_atomic(&bad, b"x").unwrap_err();
        assert!(e.to_string().contains("missing"));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn temporaries_are_recognised_and_only_dead_writers_are_removed() {
        assert_eq!(
            temporary_writer(&temporary_name("v000.png", 42, 7)),
            Some(42)
        );
        for name in [
            "v000.png",
            ".v000.png",
            ".tmp1-2",
            ".a.tmp-1",
            ".a.tmp1-",
            ".a.tmpx-1",
        ] {
            assert_eq!(temporary_writer(name), None, "{name}");
        }
        let dir = std::env::temp_dir().join(format!("linedraw-stale-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // A pid above the kernel's largest (2^22) runs nowhere; ours runs.
        let dead = dir.join(temporary_name("v000.png", 4_194_305, 0));
        let live = dir.join(temporary_name("v001.png", std::process::id(), 0));
        let kept = dir.join("v002.png");
        for f in [&dead, &live, &kept] {
            std::fs::write(f, b"x").unwrap();
        }
        assert_eq!(remove_stale_temporaries(&dir).unwrap(), 1);
        assert!(!dead.exists() && live.exists() && kept.exists());
        assert_eq!(remove_stale_temporaries(&dir.join("missing")).unwrap(), 0);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
