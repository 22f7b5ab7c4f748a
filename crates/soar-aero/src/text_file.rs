//! Reading an input file as text, with a size limit: every text file soar reads (scenario,
//! airframe, sweep case and manifest files, a run's outputs for `soar plot`) goes through
//! [`read_text_file`], so that a wrong path — `/dev/urandom`, a multi-gigabyte log — ends with an
//! error naming the file instead of reading without end or exhausting memory.

use std::io::Read as _;
use std::path::Path;

/// Largest text input file soar reads, bytes: 64 MiB (assumed: the largest input soar writes or
/// ships — a hybrid-table airframe, a sweep's `results.csv` is not read back — is under 1 MiB,
/// and a trajectory.csv of a million samples is about 300 MB only for runs far beyond the
/// thesis'; 64 MiB reads in a fraction of a second).
pub const MAX_TEXT_FILE_BYTES: u64 = 64 << 20;

/// Reads `path` as UTF-8 text of at most `limit` bytes. Reads at most `limit + 1` bytes, so an
/// endless source (a character device, a pipe that never closes its end is the caller's) ends.
///
/// # Errors
/// The file's own I/O error; [`std::io::ErrorKind::FileTooLarge`] naming the limit when the file
/// holds more than `limit` bytes; [`std::io::ErrorKind::InvalidData`] when it is not UTF-8.
pub fn read_text_file_limited(path: &Path, limit: u64) -> std::io::Result<String> {
    let file = std::fs::File::open(path)?;
    if file.metadata()?.is_dir() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "a folder, expected a text file",
        ));
    }
    let mut bytes = Vec::new();
    file.take(limit.saturating_add(1)).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(std::io::Error::new(
            std::io::ErrorKind::FileTooLarge,
            format!(
                "larger than {} (the limit of a text input file): not a file soar reads",
                byte_size(limit)
            ),
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!(
                "not UTF-8 text (invalid byte at offset {}): not a file soar reads",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Reads `path` as UTF-8 text of at most [`MAX_TEXT_FILE_BYTES`] ([`read_text_file_limited`]).
///
/// # Errors
/// As [`read_text_file_limited`].
pub fn read_text_file(path: &Path) -> std::io::Result<String> {
    read_text_file_limited(path, MAX_TEXT_FILE_BYTES)
}

/// As [`read_text_file`], for a file soar itself writes (a sweep's case files and manifest, a
/// run's outputs): anything but a regular file — a named pipe, whose opening would wait for a
/// writer without end, a device, a socket — is refused before it is opened.
///
/// # Errors
/// [`std::io::ErrorKind::InvalidInput`] for a path that is not a regular file; otherwise as
/// [`read_text_file_limited`].
pub fn read_regular_text_file(path: &Path) -> std::io::Result<String> {
    read_regular_text_file_limited(path, MAX_TEXT_FILE_BYTES)
}

/// As [`read_regular_text_file`], with a size limit of `limit` bytes (a run's trajectory.csv may
/// be larger than [`MAX_TEXT_FILE_BYTES`]).
///
/// # Errors
/// As [`read_regular_text_file`].
pub fn read_regular_text_file_limited(path: &Path, limit: u64) -> std::io::Result<String> {
    if !std::fs::metadata(path)?.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "not a regular file (a device, pipe, socket or folder): not a file soar reads",
        ));
    }
    read_text_file_limited(path, limit)
}

fn byte_size(bytes: u64) -> String {
    if bytes >= 1 << 20 && bytes.is_multiple_of(1 << 20) {
        format!("{} MiB", bytes >> 20)
    } else {
        format!("{bytes} bytes")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_file_over_the_limit_or_not_text_is_refused() {
        let dir = std::env::temp_dir().join(format!("soar-aero-text-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("f.txt");
        std::fs::write(&path, "12345").unwrap();
        assert_eq!(read_text_file_limited(&path, 5).unwrap(), "12345");
        let error = read_text_file_limited(&path, 4).unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::FileTooLarge);
        assert!(error.to_string().contains("larger than 4 bytes"), "{error}");
        std::fs::write(&path, b"ab\xff").unwrap();
        let error = read_text_file(&path).unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::InvalidData);
        assert!(error.to_string().contains("offset 2"), "{error}");
        let error = read_text_file(&dir).unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::IsADirectory);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn a_device_is_not_a_regular_file() {
        let error = read_regular_text_file(Path::new("/dev/null")).unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::InvalidInput, "{error}");
        let missing = read_regular_text_file(Path::new("/no/such/file")).unwrap_err();
        assert_eq!(missing.kind(), std::io::ErrorKind::NotFound);
    }

    /// An endless source ends at the limit.
    #[cfg(unix)]
    #[test]
    fn an_endless_device_ends_at_the_limit() {
        let error = read_text_file_limited(Path::new("/dev/zero"), 1 << 16).unwrap_err();
        assert_eq!(error.kind(), std::io::ErrorKind::FileTooLarge, "{error}");
        assert!(MAX_TEXT_FILE_BYTES == 64 << 20 && byte_size(MAX_TEXT_FILE_BYTES) == "64 MiB");
    }
}
