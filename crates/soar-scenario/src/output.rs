//! Run outputs: the time history (`trajectory.csv`) and atomic file writing.
//!
//! Every output file is written to a temporary file in the same directory and then renamed over
//! the target, so an interrupted run never leaves a truncated file that looks complete.
//!
//! **Atomic, not synced**, as the sweep's case files are (soar-research `sweep`): a process that
//! is killed or fails leaves the previous file or none, never a part of one, but the file is not
//! `fsync`ed. Every output can be computed again by running the scenario again, and only a crash
//! of the operating system before the kernel writes the file back (seconds) can lose one. ext4,
//! with its default `auto_da_alloc`, writes a file renamed over an old one back before the rename
//! commits. The two `fsync` calls of a `soar run` (summary.json, trajectory.csv) took 1–4 ms each
//! on this project's machine (strace) and together 5.4 % of the thesis scenario's wall time
//! (median of 80 alternating pairs of whole-process runs, with and without them).

use std::io::Write;
use std::path::{Path, PathBuf};

/// An output file could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    /// The file that was being written.
    pub path: PathBuf,
    /// The operating system's reason.
    #[source]
    pub source: std::io::Error,
}

/// Writes `contents` to `path` atomically: a temporary sibling file, then renamed over `path`
/// (not `fsync`ed: see the module docs).
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), OutputError> {
    write_atomic_with(path, |file| file.write_all(contents))
}

/// One row of `trajectory.csv`. Units are in the field names; angles in the file are degrees.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct TrajectorySample {
    /// Simulation time, s.
    pub t_s: f64,
    /// Position north of the origin, m.
    pub north_m: f64,
    /// Position east of the origin, m.
    pub east_m: f64,
    /// Height above the ground, m.
    pub altitude_m: f64,
    /// Velocity relative to the Earth, north, m/s.
    pub vn_mps: f64,
    /// Velocity relative to the Earth, east, m/s.
    pub ve_mps: f64,
    /// Velocity relative to the Earth, down, m/s.
    pub vd_mps: f64,
    /// Speed relative to the air, m/s.
    pub airspeed_mps: f64,
    /// Speed relative to the Earth, m/s.
    pub groundspeed_mps: f64,
    /// Angle of attack, deg.
    pub alpha_deg: f64,
    /// Sideslip, deg.
    pub beta_deg: f64,
    /// Roll (bank) Euler angle, deg.
    pub roll_deg: f64,
    /// Pitch Euler angle, deg.
    pub pitch_deg: f64,
    /// Heading (yaw Euler angle), deg in [0, 360).
    pub heading_deg: f64,
    /// Body roll rate (inertial), deg/s.
    pub p_dps: f64,
    /// Body pitch rate (inertial), deg/s.
    pub q_dps: f64,
    /// Body yaw rate (inertial), deg/s.
    pub r_dps: f64,
    /// Wind north, m/s.
    pub wind_n_mps: f64,
    /// Wind east, m/s.
    pub wind_e_mps: f64,
    /// Wind down, m/s.
    pub wind_d_mps: f64,
    /// Air-relative energy m·g·h + ½·m·V_air², J.
    pub energy_air_j: f64,
    /// Inertial energy m·g·h + ½·m·V_ground², J.
    pub energy_inertial_j: f64,
    /// Load factor |F_aero + T|/(m·g), g.
    pub load_factor: f64,
    /// Lift coefficient in use (for the inverse mode: the one the schedule needs, unclamped).
    pub lift_coefficient: f64,
    /// Bank angle μ of the lift about the air-relative velocity, deg (the point mass's bank; for
    /// the 6-DoF model the wind-axis bank from the attitude, α and β).
    pub bank_deg: f64,
    /// Elevator, deg.
    pub elevator_deg: f64,
    /// Aileron, deg.
    pub aileron_deg: f64,
    /// Rudder, deg.
    pub rudder_deg: f64,
    /// Throttle, 0..1.
    pub throttle: f64,
    /// The controller's phase.
    pub phase: String,
}

/// The header of `trajectory.csv`; each column name carries its unit.
pub const TRAJECTORY_HEADER: &str = "t_s,north_m,east_m,altitude_m,vn_mps,ve_mps,vd_mps,airspeed_mps,groundspeed_mps,alpha_deg,beta_deg,roll_deg,pitch_deg,heading_deg,p_dps,q_dps,r_dps,wind_n_mps,wind_e_mps,wind_d_mps,energy_air_j,energy_inertial_j,load_factor,lift_coefficient,bank_deg,elevator_deg,aileron_deg,rudder_deg,throttle,phase";

/// Formats samples as CSV text with [`TRAJECTORY_HEADER`] (the text [`write_trajectory_csv`]
/// writes).
pub fn trajectory_csv(samples: &[TrajectorySample]) -> String {
    let mut out = Vec::with_capacity(TRAJECTORY_HEADER.len() + 1 + samples.len() * 300);
    write_trajectory_csv(&mut out, samples).expect("writing to a Vec<u8> cannot fail");
    String::from_utf8(out).expect("the CSV is ASCII numbers and a UTF-8 phase")
}

/// Writes samples as CSV with [`TRAJECTORY_HEADER`] straight into `out`, one number at a time
/// through [`CsvNumber`]: no allocation per row or value. Give it a buffered writer.
pub fn write_trajectory_csv<W: Write>(
    out: &mut W,
    samples: &[TrajectorySample],
) -> std::io::Result<()> {
    out.write_all(TRAJECTORY_HEADER.as_bytes())?;
    out.write_all(b"\n")?;
    for s in samples {
        let numbers = [
            s.t_s,
            s.north_m,
            s.east_m,
            s.altitude_m,
            s.vn_mps,
            s.ve_mps,
            s.vd_mps,
            s.airspeed_mps,
            s.groundspeed_mps,
            s.alpha_deg,
            s.beta_deg,
            s.roll_deg,
            s.pitch_deg,
            s.heading_deg,
            s.p_dps,
            s.q_dps,
            s.r_dps,
            s.wind_n_mps,
            s.wind_e_mps,
            s.wind_d_mps,
            s.energy_air_j,
            s.energy_inertial_j,
            s.load_factor,
            s.lift_coefficient,
            s.bank_deg,
            s.elevator_deg,
            s.aileron_deg,
            s.rudder_deg,
            s.throttle,
        ];
        for value in numbers {
            CsvNumber(value).write_to(out)?;
            out.write_all(b",")?;
        }
        // The phase is the last column: a comma or line break in it would split the row.
        for chunk in s
            .phase
            .as_bytes()
            .split_inclusive(|b| matches!(b, b',' | b'\n'))
        {
            match chunk.split_last() {
                Some((b',' | b'\n', head)) => {
                    out.write_all(head)?;
                    out.write_all(b" ")?;
                }
                _ => out.write_all(chunk)?,
            }
        }
        out.write_all(b"\n")?;
    }
    Ok(())
}

/// Writes a file atomically like [`write_atomic`], its contents produced by `write` into a
/// buffered writer over the temporary file (nothing is held in memory but the buffer).
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> Result<(), OutputError> {
    let error = |source| OutputError {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(error)?;
    }
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "output".to_owned());
    let temporary = path.with_file_name(format!(".{file_name}.{}.tmp", std::process::id()));
    let result = (|| {
        // 64 KiB: a few dozen rows of trajectory.csv per system call.
        let mut file =
            std::io::BufWriter::with_capacity(1 << 16, std::fs::File::create(&temporary)?);
        write(&mut file)?;
        // Flushes the buffer, reporting a failed write; the file is closed before the rename.
        file.into_inner()
            .map_err(std::io::IntoInnerError::into_error)?;
        std::fs::rename(&temporary, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&temporary);
    }
    result.map_err(error)
}

/// Decimals kept in soar's CSV outputs, in each column's own unit (assumed: 1 µm, 1 µm/s, 1 µJ,
/// 1e-6° lie far below what any of the models or their published data resolve, and far above the
/// round-off noise of a computed zero, such as the −6e-16 m/s north wind of a wind from 90°).
pub const CSV_DECIMALS: i32 = 6;

/// Ten to the [`CSV_DECIMALS`].
const CSV_SCALE: f64 = 1.0e6;

/// Magnitude above which a value is written unrounded: from 2^53·10^-6 ≈ 9e9 on, ten to the
/// sixth times the value is no longer an exact integer, and an f64 there has no sixth decimal.
const CSV_ROUNDING_LIMIT: f64 = 9.0e9;

/// Magnitude below which the rounded value is written from its integer count of millionths:
/// below 2^33 the spacing of f64s (at most 2^-20 ≈ 9.5e-7) is finer than 10^-6, so the decimal
/// n·10^-6 (trailing zeros dropped) is the only shortest text that reads back as the f64 nearest
/// to it, the text `Display` writes. Above, `Display` itself writes it.
const CSV_INTEGER_PATH_LIMIT: f64 = 8_589_934_592.0;

/// The number as soar's CSV outputs write it: rounded to [`CSV_DECIMALS`] decimals, then the
/// shortest text that reads back as exactly that rounded value (`"0.333333"`, `"76.2"`, `"0"`;
/// never `"-0"` nor round-off noise such as `"-0.0000000000000002328…"`). A reader parsing the
/// cell gets the number the file states, bit for bit. Non-finite values are written `NaN`, `inf`
/// and `-inf`. Allocates the returned String; [`CsvNumber`] writes the same text without.
pub fn csv_number(value: f64) -> String {
    CsvNumber(value).to_string()
}

/// A number formatted as [`csv_number`] does, without allocating: `write!(out, "{}",
/// CsvNumber(x))`, or [`CsvNumber::write_to`] for a byte writer.
///
/// Below 2^33 in magnitude the text is built from the integer number of millionths in a stack
/// buffer (a division per two digits); larger and non-finite values go through `f64`'s `Display`
/// (Rust's shortest round-trip formatter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CsvNumber(pub f64);

/// The text of a [`CsvNumber`]: `buffer[start..end]`, or a value for `Display` to write.
enum CsvText {
    Digits {
        buffer: [u8; 24],
        start: usize,
        end: usize,
    },
    Display(f64),
}

/// "00" to "99": two digits per division.
const DIGIT_PAIRS: [u8; 200] = {
    let mut pairs = [0u8; 200];
    let mut i = 0;
    while i < 100 {
        pairs[2 * i] = b'0' + (i / 10) as u8;
        pairs[2 * i + 1] = b'0' + (i % 10) as u8;
        i += 1;
    }
    pairs
};

/// Index of the decimal point in a [`CsvText`] buffer: the integer part ends there, the six
/// decimals follow it.
const POINT: usize = 14;

impl CsvNumber {
    fn text(self) -> CsvText {
        let value = self.0;
        let (rounded, millionths) = if value.abs() < CSV_ROUNDING_LIMIT {
            let scaled = (value * CSV_SCALE).round();
            (scaled / CSV_SCALE, scaled)
        } else {
            (value, f64::NAN)
        };
        let mut buffer = [b'0'; 24];
        if rounded == 0.0 {
            // Also −0.0: the sign of a rounded-away value says nothing.
            return CsvText::Digits {
                buffer,
                start: POINT - 1,
                end: POINT,
            };
        }
        if rounded.is_nan() || rounded.abs() >= CSV_INTEGER_PATH_LIMIT {
            return CsvText::Display(rounded);
        }
        // |millionths| < 2^33·10^6 < 2^53: an exact integer, exactly representable in u64.
        let n = millionths.abs() as u64;
        let pair = |k: u64| {
            let k = 2 * k as usize;
            [DIGIT_PAIRS[k], DIGIT_PAIRS[k + 1]]
        };
        let fraction = n % 1_000_000;
        let mut end = POINT;
        if fraction != 0 {
            buffer[POINT] = b'.';
            buffer[POINT + 1..POINT + 3].copy_from_slice(&pair(fraction / 10_000));
            buffer[POINT + 3..POINT + 5].copy_from_slice(&pair(fraction / 100 % 100));
            buffer[POINT + 5..POINT + 7].copy_from_slice(&pair(fraction % 100));
            end = POINT + 7;
            while buffer[end - 1] == b'0' {
                end -= 1;
            }
        }
        // At most ten digits (below 2^33); the buffer starts as '0's, so a zero integer part
        // is the digit already there.
        let mut integer = n / 1_000_000;
        let mut start = POINT;
        while integer >= 100 {
            start -= 2;
            buffer[start..start + 2].copy_from_slice(&pair(integer % 100));
            integer /= 100;
        }
        if integer >= 10 {
            start -= 2;
            buffer[start..start + 2].copy_from_slice(&pair(integer));
        } else {
            start -= 1;
            buffer[start] = b'0' + integer as u8;
        }
        if rounded < 0.0 {
            start -= 1;
            buffer[start] = b'-';
        }
        CsvText::Digits { buffer, start, end }
    }

    /// Writes the text into a byte writer.
    pub fn write_to<W: Write + ?Sized>(self, out: &mut W) -> std::io::Result<()> {
        match self.text() {
            CsvText::Digits { buffer, start, end } => out.write_all(&buffer[start..end]),
            CsvText::Display(value) => write!(out, "{value}"),
        }
    }
}

impl std::fmt::Display for CsvNumber {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.text() {
            CsvText::Digits { buffer, start, end } => {
                // ASCII digits, '.' and '-' only.
                f.write_str(std::str::from_utf8(&buffer[start..end]).map_err(|_| std::fmt::Error)?)
            }
            CsvText::Display(value) => write!(f, "{value}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_the_file_and_leaves_no_temporary() {
        let dir = std::env::temp_dir().join(format!("soar-output-test-{}", std::process::id()));
        let path = dir.join("nested").join("summary.json");
        write_atomic(&path, b"first").unwrap();
        write_atomic(&path, b"second").unwrap();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "second");
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().unwrap())
            .unwrap()
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
            .collect();
        assert!(leftovers.is_empty());
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn csv_has_one_column_per_header_name() {
        let text = trajectory_csv(&[sample()]);
        let mut lines = text.lines();
        let header_columns = lines.next().unwrap().split(',').count();
        let row: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(row.len(), header_columns);
        assert_eq!(row[4], "0.333333");
        assert_eq!(row.last(), Some(&"climb"));
    }

    fn sample() -> TrajectorySample {
        TrajectorySample {
            t_s: 0.5,
            north_m: 1.0,
            east_m: -2.0,
            altitude_m: 76.2,
            vn_mps: 1.0 / 3.0,
            ve_mps: 0.0,
            vd_mps: 0.0,
            airspeed_mps: 20.0,
            groundspeed_mps: 20.0,
            alpha_deg: 2.0,
            beta_deg: 0.0,
            roll_deg: 0.0,
            pitch_deg: 2.0,
            heading_deg: 90.0,
            p_dps: 0.0,
            q_dps: 0.0,
            r_dps: 0.0,
            wind_n_mps: 0.0,
            wind_e_mps: 9.0,
            wind_d_mps: 0.0,
            energy_air_j: 1.0e4,
            energy_inertial_j: 1.2e4,
            load_factor: 1.0,
            lift_coefficient: 0.5,
            bank_deg: 0.0,
            elevator_deg: -1.0,
            aileron_deg: 0.0,
            rudder_deg: 0.0,
            throttle: 0.5,
            phase: "climb".to_owned(),
        }
    }

    #[test]
    fn csv_numbers_carry_no_round_off_noise() {
        // A computed zero (the north wind of a 9.5 m/s wind from 90°: −9.5·cos 90°).
        assert_eq!(csv_number(-2.328532454684197e-16), "0");
        assert_eq!(csv_number(-0.0), "0");
        assert_eq!(csv_number(-1e-7), "0");
        assert_eq!(csv_number(7.046754860186777), "7.046755");
        assert_eq!(csv_number(76.2), "76.2");
        assert_eq!(csv_number(-12.5), "-12.5");
        assert_eq!(csv_number(1.0e12 + 0.25), "1000000000000.25");
        assert_eq!(csv_number(f64::NAN), "NaN");
        assert_eq!(csv_number(f64::NEG_INFINITY), "-inf");
    }

    /// The formatter before it wrote into a stack buffer: `Display` of the rounded value.
    fn reference_csv_number(value: f64) -> String {
        let rounded = if value.abs() < CSV_ROUNDING_LIMIT {
            (value * 1e6).round() / 1e6
        } else {
            value
        };
        if rounded == 0.0 {
            "0".to_owned()
        } else {
            format!("{rounded}")
        }
    }

    /// Every number is written as `Display` of the rounded value wrote it, and reads back as the
    /// rounded value bit for bit: over random bit patterns (all magnitudes, signs, subnormals,
    /// non-finite values), random values of trajectory magnitudes, and the edges of the two
    /// limits and of the rounding.
    #[test]
    fn csv_numbers_match_display_and_round_trip_bit_for_bit() {
        // xorshift64*: a fixed, reproducible sequence.
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        let mut next = move || {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            state.wrapping_mul(0x2545_F491_4F6C_DD1D)
        };
        let mut values = vec![
            CSV_INTEGER_PATH_LIMIT,
            -CSV_INTEGER_PATH_LIMIT,
            CSV_INTEGER_PATH_LIMIT - 1e-6,
            CSV_ROUNDING_LIMIT,
            CSV_ROUNDING_LIMIT.next_down(),
            5e-7,
            -5e-7,
            4.999_999_999e-7,
            0.999_999_5,
            9.999_999_5,
            f64::MAX,
            f64::MIN_POSITIVE,
            f64::INFINITY,
        ];
        for _ in 0..200_000 {
            let bits = next();
            values.push(f64::from_bits(bits));
            // Uniform mantissa, exponent spread over 1e-8 .. 1e11 as trajectories see them.
            let unit = (bits >> 11) as f64 / (1u64 << 53) as f64;
            let exponent = (next() % 20) as i32 - 8;
            let sign = if bits & 1 == 0 { 1.0 } else { -1.0 };
            values.push(sign * unit * 10f64.powi(exponent));
        }
        let mut bytes = Vec::new();
        for value in values {
            let text = CsvNumber(value).to_string();
            assert_eq!(text, reference_csv_number(value), "{value:e}");
            bytes.clear();
            CsvNumber(value).write_to(&mut bytes).unwrap();
            assert_eq!(bytes, text.as_bytes(), "{value:e}");
            let read: f64 = text.parse().unwrap();
            let expected: f64 = reference_csv_number(value).parse().unwrap();
            if value.is_nan() {
                assert!(read.is_nan());
            } else {
                assert_eq!(read.to_bits(), expected.to_bits(), "{value:e} -> {text}");
            }
        }
    }

    /// A phase with a comma or a line break stays one cell.
    #[test]
    fn csv_phase_cannot_split_the_row() {
        let mut sample = sample();
        sample.phase = "turn,left\nnow".to_owned();
        let text = trajectory_csv(&[sample]);
        assert!(text.lines().nth(1).unwrap().ends_with(",turn left now"));
        assert_eq!(text.lines().count(), 2);
    }

    /// A reader gets back exactly the number the cell states: the value rounded to six decimals
    /// (checked over a logarithmic spread of magnitudes and both signs).
    #[test]
    fn csv_numbers_round_trip() {
        let mut x: f64 = 0.123_456_789_123;
        for k in 0..4000 {
            let value = if k % 2 == 0 { x } else { -x };
            let text = csv_number(value);
            let read: f64 = text.parse().unwrap();
            let expected = if value.abs() < CSV_ROUNDING_LIMIT {
                (value * 1e6).round() / 1e6
            } else {
                value
            };
            assert_eq!(read, expected, "{value} -> {text}");
            let decimals = text.split('.').nth(1).map_or(0, str::len);
            assert!(decimals <= 6, "{value} -> {text}");
            assert!(!text.contains('e'), "{value} -> {text}");
            x *= 1.013_7;
            if x > 1e14 {
                x = 1.7e-9 + k as f64 * 1e-9;
            }
        }
    }
}
