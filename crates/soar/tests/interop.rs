//! Live and interop paths of `soar run`: real-time pacing, Tacview recordings, FlightGear
//! streaming (loopback only).

use std::path::PathBuf;
use std::process::Output;

mod common;

use common::soar;

const BASE: &str = "scenarios/thesis-albatross-uav-log-shear.ron";

fn scratch_dir(name: &str) -> PathBuf {
    common::scratch_dir("interop", name)
}

fn stdout(output: &Output) -> String {
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// The value after `name ` in the CLI's `realtime:` line.
fn realtime_field(printed: &str, name: &str) -> f64 {
    let line = printed
        .lines()
        .find(|l| l.starts_with("realtime:"))
        .unwrap_or_else(|| panic!("no realtime line in: {printed}"));
    let after = line
        .split_once(&format!("{name} "))
        .unwrap_or_else(|| panic!("no `{name}` in `{line}`"))
        .1;
    after
        .split(',')
        .next()
        .unwrap()
        .trim()
        .parse()
        .unwrap_or_else(|e| panic!("`{name}` in `{line}`: {e}"))
}

// A 2-s run paced at 20× real time completes and reports its pacing: on stderr in words, on
// stdout as the `realtime:` record. The controller of the base scenario runs at 50 Hz (0.02 s),
// so 2 s are 100 paced frames (the final instant ends the run before it is paced). Whether frames
// were late depends on the machine, so only the report's presence and consistency are checked.
#[test]
fn realtime_run_completes_and_reports() {
    let dir = scratch_dir("realtime");
    let output = soar(&[
        "run",
        BASE,
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "duration_s=2.0",
        "--realtime",
        "--speed",
        "20",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let printed = stdout(&output);
    assert!(printed.contains("completed the full duration"), "{printed}");
    assert_eq!(realtime_field(&printed, "speed"), 20.0);
    assert_eq!(realtime_field(&printed, "frames"), 100.0);
    let late = realtime_field(&printed, "late_frames");
    assert!((0.0..=100.0).contains(&late));
    assert!(realtime_field(&printed, "worst_lag_s") >= 0.0);
    let report = stderr(&output);
    assert!(
        report.contains("kept up with 20x real time")
            || report.contains("could not keep up with 20x real time"),
        "{report}"
    );
    let summary = std::fs::read_to_string(dir.join("summary.json")).unwrap();
    assert!(
        !summary.contains("late_frames"),
        "pacing is not physics: {summary}"
    );
}

#[test]
fn speed_without_realtime_is_an_input_error() {
    let output = soar(&["run", BASE, "--speed", "2"]);
    assert_eq!(output.status.code(), Some(3), "{}", stderr(&output));
    assert!(stderr(&output).contains("--realtime"));
}

#[test]
fn non_positive_speed_is_an_input_error() {
    let output = soar(&["run", BASE, "--realtime", "--speed", "0"]);
    assert_eq!(output.status.code(), Some(3), "{}", stderr(&output));
    assert!(stderr(&output).contains("--speed"));
}

// `--acmi` writes the Tacview recording beside the CSV: header lines first, one `#t` frame per
// CSV row.
#[test]
fn acmi_flag_writes_a_tacview_recording() {
    let dir = scratch_dir("acmi");
    let output = soar(&[
        "run",
        BASE,
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "duration_s=1.0",
        "--acmi",
        "--quiet",
    ]);
    assert!(output.status.success(), "{}", stderr(&output));
    let acmi = std::fs::read_to_string(dir.join("trajectory.acmi")).unwrap();
    assert!(acmi.starts_with("FileType=text/acmi/tacview\nFileVersion=2.2\n"));
    let csv_rows = std::fs::read_to_string(dir.join("trajectory.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    let frames = acmi.lines().filter(|l| l.starts_with('#')).count();
    assert_eq!(frames, csv_rows);
}

/// Reads a big-endian f64 / f32 / u32 at a byte offset of net_fdm.hxx v24 (offsets as listed in
/// the FGNetFDM struct; decoded here independently of soar's encoder).
fn be_f64(packet: &[u8], offset: usize) -> f64 {
    f64::from_be_bytes(packet[offset..offset + 8].try_into().unwrap())
}
fn be_f32(packet: &[u8], offset: usize) -> f64 {
    f64::from(f32::from_be_bytes(
        packet[offset..offset + 4].try_into().unwrap(),
    ))
}
fn be_u32(packet: &[u8], offset: usize) -> u32 {
    u32::from_be_bytes(packet[offset..offset + 4].try_into().unwrap())
}

/// trajectory.csv as rows of named numbers.
fn trajectory(dir: &std::path::Path) -> Vec<std::collections::HashMap<String, f64>> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_owned)
        .collect();
    lines
        .map(|line| {
            header
                .iter()
                .zip(line.split(','))
                .filter_map(|(name, value)| Some((name.clone(), value.parse().ok()?)))
                .collect()
        })
        .collect()
}

// A 2-s run streamed to a loopback receiver at 10 Hz of simulation time, paced at 20× real time
// (0.1 s of wall time). The controller runs at 50 Hz and the trajectory is sampled at 10 Hz, so
// packet k carries the state of trajectory row k (t = 0.1·k); the final instant ends the run
// before it is observed, so 20 packets arrive for 21 rows. Each packet: 408 bytes, version 24
// big-endian (00 00 00 18), and its fields equal the trajectory's within the stated tolerances:
// - latitude/longitude: the row's north/east through the scenario's origin map (soar-scenario's
//   geodetic module, unit-tested against WGS-84 hand values), 1e-10 rad (0.6 mm; the CSV keeps
//   1 µm);
// - altitude: origin altitude (300 m here) + height, 1e-5 m; agl: the height, 1e-4 m (f32);
// - phi, theta, psi (psi wrapped to [0, 2π)), alpha: the row's degrees in radians, 2e-6 rad
//   (f32 rounding of ~6 rad is 2.4e-7; the CSV keeps 1e-6 deg);
// - vcas: TAS·√(ρ/ρ₀) in knots with ρ from the ISA at the row's height (at Mach 0.06 CAS and
//   EAS differ by ~1e-5 relative), 0.01 kt;
// - v_north: the row's vn_mps / 0.3048, 1e-4 ft/s.
#[test]
fn flightgear_stream_reaches_a_loopback_receiver() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Arc, Mutex};

    let receiver = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
    receiver
        .set_read_timeout(Some(std::time::Duration::from_millis(50)))
        .unwrap();
    let port = receiver.local_addr().unwrap().port();
    let done = Arc::new(AtomicBool::new(false));
    let packets = Arc::new(Mutex::new(Vec::<Vec<u8>>::new()));
    let listener = {
        let (done, packets) = (done.clone(), packets.clone());
        std::thread::spawn(move || {
            let mut buffer = [0u8; 2048];
            loop {
                match receiver.recv_from(&mut buffer) {
                    Ok((n, _)) => packets.lock().unwrap().push(buffer[..n].to_vec()),
                    Err(_) if done.load(Ordering::SeqCst) => break,
                    Err(_) => {}
                }
            }
        })
    };

    let dir = scratch_dir("flightgear");
    let target = format!("127.0.0.1:{port}");
    let output = soar(&[
        "run",
        BASE,
        "--out",
        dir.to_str().unwrap(),
        "--set",
        "duration_s=2.0",
        "--set",
        "origin=(latitude_deg: -58.0, longitude_deg: -64.0, altitude_m: 300.0)",
        "--flightgear",
        &target,
        "--fg-rate",
        "10",
        "--speed",
        "20",
    ]);
    // Packets sent before the process exited are in the socket buffer; give the thread one
    // timeout to drain them.
    std::thread::sleep(std::time::Duration::from_millis(100));
    done.store(true, Ordering::SeqCst);
    listener.join().unwrap();
    assert!(output.status.success(), "{}", stderr(&output));
    let report = stderr(&output);
    assert!(report.contains("sent 20 native-FDM packets"), "{report}");
    assert!(
        report.contains("real time"),
        "streaming paces the run: {report}"
    );

    let packets = packets.lock().unwrap();
    let rows = trajectory(&dir);
    assert_eq!(rows.len(), 21);
    assert_eq!(packets.len(), 20, "one packet per 0.1 s of simulation time");
    let loaded = soar_scenario::load_scenario(
        &common::workspace_root().join(BASE),
        &[
            "origin=(latitude_deg: -58.0, longitude_deg: -64.0, altitude_m: 300.0)"
                .parse()
                .unwrap(),
        ],
    )
    .unwrap();
    let map = loaded.scenario.origin.map();
    // ISA troposphere density ratio ρ/ρ₀ = (1 − L·h/T₀)^(g₀/(R·L) − 1), L = 0.0065 K/m,
    // T₀ = 288.15 K, exponent 4.2559 (U.S. Standard Atmosphere 1976; geometric ≈ geopotential
    // height below 100 m).
    let density_ratio = |h: f64| (1.0 - 0.0065 * h / 288.15).powf(4.255_9);
    for (k, (packet, row)) in packets.iter().zip(&rows).enumerate() {
        assert_eq!(packet.len(), 408, "packet {k}");
        assert_eq!(&packet[0..4], &[0, 0, 0, 24], "version 24 big-endian");
        assert_eq!(be_u32(packet, 120), 0, "num_engines");
        assert_eq!(be_u32(packet, 284), 0, "num_tanks");
        let expected = map.to_geodetic(row["north_m"], row["east_m"], row["altitude_m"]);
        let close = |name: &str, got: f64, want: f64, tolerance: f64| {
            assert!(
                (got - want).abs() <= tolerance,
                "packet {k} (t = {}): {name} {got} vs {want}",
                row["t_s"]
            );
        };
        close(
            "longitude",
            be_f64(packet, 8),
            expected.longitude_rad,
            1e-10,
        );
        close("latitude", be_f64(packet, 16), expected.latitude_rad, 1e-10);
        close(
            "altitude",
            be_f64(packet, 24),
            300.0 + row["altitude_m"],
            1e-5,
        );
        close("agl", be_f32(packet, 32), row["altitude_m"], 1e-4);
        let angle = 2e-6;
        close(
            "phi",
            be_f32(packet, 36),
            row["roll_deg"].to_radians(),
            angle,
        );
        close(
            "theta",
            be_f32(packet, 40),
            row["pitch_deg"].to_radians(),
            angle,
        );
        close(
            "psi",
            be_f32(packet, 44),
            row["heading_deg"].to_radians(),
            angle,
        );
        close(
            "alpha",
            be_f32(packet, 48),
            row["alpha_deg"].to_radians(),
            angle,
        );
        let eas_kt =
            row["airspeed_mps"] * density_ratio(row["altitude_m"]).sqrt() / (1852.0 / 3600.0);
        close("vcas", be_f32(packet, 68), eas_kt, 0.01);
        close("v_north", be_f32(packet, 76), row["vn_mps"] / 0.3048, 1e-4);
    }
}

#[test]
fn malformed_flightgear_address_is_an_input_error() {
    let output = soar(&["run", BASE, "--flightgear", "no-port-here"]);
    assert_eq!(output.status.code(), Some(3), "{}", stderr(&output));
    assert!(stderr(&output).contains("HOST:PORT"), "{}", stderr(&output));
    let output = soar(&[
        "run",
        BASE,
        "--flightgear",
        "127.0.0.1:5500",
        "--fg-rate",
        "0",
    ]);
    assert_eq!(output.status.code(), Some(3), "{}", stderr(&output));
    assert!(stderr(&output).contains("--fg-rate"), "{}", stderr(&output));
}
