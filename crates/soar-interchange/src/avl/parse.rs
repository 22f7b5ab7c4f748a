//! Reading an AVL `.st` file: a tokenizer over `NAME = value` pairs and the quantities it must
//! hold (module docs of [`crate::avl`]).

use std::collections::HashMap;
use std::f64::consts::PI;

use super::error::AvlError;
/// The largest AVL span efficiency e taken as meaningful for the induced drag k = 1/(π·A·e)
/// (assumed, because a planar wing has e ≤ 1 — elliptic loading is the optimum — and non-planar
/// ones with winglets reach only somewhat above 1; a larger value, or e ≤ 0, means AVL's
/// e = (CL² + CY²)/(π·A·CDi) is meaningless, as at CL ≈ 0 where it is 0/0).
pub const MAX_USABLE_SPAN_EFFICIENCY: f64 = 1.5;

/// Whether AVL's span efficiency `e` can give the induced-drag factor (see
/// [`MAX_USABLE_SPAN_EFFICIENCY`]).
pub fn usable_span_efficiency(e: f64) -> bool {
    e > 0.0 && e <= MAX_USABLE_SPAN_EFFICIENCY
}

/// Degrees per radian, the factor that turns AVL's per-degree control derivatives into soar's
/// per-radian ones.
pub const DEGREES_PER_RADIAN: f64 = 180.0 / PI;

/// How AVL oriented the moments and rates it printed (avl_doc.txt, "Output").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AvlAxisOrientation {
    /// `Standard axis orientation, X fwd, Z down` (AVL's default): moments and rates about
    /// −x, y, −z of the geometry axes — soar's convention.
    Standard,
    /// `Geometric axis orientation, X aft, Z up`: about the geometry axes themselves.
    Geometric,
}

/// AVL's reference quantities, in AVL's length unit (Lunit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AvlReference {
    /// Sref, Lunit².
    pub area: f64,
    /// Cref, Lunit.
    pub chord: f64,
    /// Bref, Lunit.
    pub span: f64,
    /// Xref, Yref, Zref in AVL's geometry axes (X aft, Y right, Z up), Lunit.
    pub point: [f64; 3],
}

/// The run case's flow condition and total coefficients, as printed (the orientation of
/// [`AvlStabilityDerivatives::orientation`]).
#[derive(Debug, Clone, PartialEq)]
pub struct AvlRunCase {
    /// The run-case title (`Run case: …`), if printed.
    pub name: Option<String>,
    /// Alpha, degrees.
    pub alpha_deg: f64,
    /// Beta, degrees.
    pub beta_deg: f64,
    /// Mach.
    pub mach: f64,
    /// pb/2V (body axes).
    pub roll_rate_body: f64,
    /// qc/2V.
    pub pitch_rate: f64,
    /// rb/2V (body axes).
    pub yaw_rate_body: f64,
    /// p'b/2V (stability axes), if printed.
    pub roll_rate_stability: Option<f64>,
    /// r'b/2V (stability axes), if printed.
    pub yaw_rate_stability: Option<f64>,
    /// CXtot (body), if printed.
    pub cx_total: Option<f64>,
    /// CYtot.
    pub side_force_total: f64,
    /// CZtot (body), if printed.
    pub cz_total: Option<f64>,
    /// Cltot (body axes), if printed.
    pub roll_body_total: Option<f64>,
    /// Cmtot.
    pub pitch_total: f64,
    /// Cntot (body axes), if printed.
    pub yaw_body_total: Option<f64>,
    /// Cl'tot (stability axes).
    pub roll_stability_total: f64,
    /// Cn'tot (stability axes).
    pub yaw_stability_total: f64,
    /// CLtot.
    pub lift_total: f64,
    /// CDtot.
    pub drag_total: f64,
    /// CDvis (profile drag), if printed.
    pub drag_viscous: Option<f64>,
    /// CDind (near-field induced drag), if printed.
    pub drag_induced: Option<f64>,
    /// CLff (Trefftz plane), if printed.
    pub lift_trefftz: Option<f64>,
    /// CDff (Trefftz plane), if printed.
    pub drag_trefftz: Option<f64>,
    /// CYff (Trefftz plane), if printed.
    pub side_force_trefftz: Option<f64>,
    /// e, the Trefftz-plane span efficiency, if printed.
    pub span_efficiency: Option<f64>,
}

/// One column of derivatives: the five stability-axis rows CL, CY, Cl', Cm, Cn' with respect
/// to one variable.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AvlDerivativeColumn {
    /// ∂CL.
    pub lift: f64,
    /// ∂CY.
    pub side_force: f64,
    /// ∂Cl' (stability x).
    pub roll: f64,
    /// ∂Cm.
    pub pitch: f64,
    /// ∂Cn' (stability z).
    pub yaw: f64,
}

impl AvlDerivativeColumn {
    pub(super) fn rows(&self) -> [f64; 5] {
        [self.lift, self.side_force, self.roll, self.pitch, self.yaw]
    }

    pub(super) fn from_rows(r: [f64; 5]) -> Self {
        AvlDerivativeColumn {
            lift: r[0],
            side_force: r[1],
            roll: r[2],
            pitch: r[3],
            yaw: r[4],
        }
    }
}

/// A control variable `dK` of the file.
#[derive(Debug, Clone, PartialEq)]
pub struct AvlControl {
    /// The control's name as AVL printed it (e.g. `elevator`).
    pub name: String,
    /// Its deflection in the run case, control units (degrees with gain 1).
    pub deflection: f64,
    /// CLdK, CYdK, CldK, CmdK, CndK, per unit control variable.
    pub derivatives: AvlDerivativeColumn,
    /// CDffdK, if printed.
    pub trefftz_drag: Option<f64>,
    /// edK, if printed.
    pub span_efficiency: Option<f64>,
}

/// The contents of an AVL `.st` file, every number as printed.
#[derive(Debug, Clone, PartialEq)]
pub struct AvlStabilityDerivatives {
    /// The configuration name (`Configuration: …`), if printed.
    pub configuration: Option<String>,
    /// The axis orientation of the printed moments and rates.
    pub orientation: AvlAxisOrientation,
    /// Sref, Cref, Bref, Xref, Yref, Zref.
    pub reference: AvlReference,
    /// The run case.
    pub run_case: AvlRunCase,
    /// CLa … Cna, per radian.
    pub alpha: AvlDerivativeColumn,
    /// CLb … Cnb, per radian.
    pub beta: AvlDerivativeColumn,
    /// CLp … Cnp, per unit p'b/2V.
    pub roll_rate: AvlDerivativeColumn,
    /// CLq … Cnq, per unit qc/2V.
    pub pitch_rate: AvlDerivativeColumn,
    /// CLr … Cnr, per unit r'b/2V.
    pub yaw_rate: AvlDerivativeColumn,
    /// The control variables d1, d2, … in order.
    pub controls: Vec<AvlControl>,
    /// Xnp, the neutral point (geometry x, Lunit), if printed (AVL omits it when CLa = 0).
    pub neutral_point_x: Option<f64>,
    /// Clb·Cnr/(Clr·Cnb), > 1 if spirally stable, if printed (AVL omits it when Clr·Cnb ≈ 0).
    pub spiral_stability_ratio: Option<f64>,
}

/// Names of the header's `# Surfaces = …` lines and symmetry planes: pairs that are neither
/// coefficients nor control deflections.
const IGNORED_HEADER_NAMES: [&str; 5] = ["Surfaces", "Strips", "Vortices", "Ysym", "Zsym"];

/// Header quantities that the parser knows by name.
const HEADER_NAMES: [&str; 30] = [
    "Sref", "Cref", "Bref", "Xref", "Yref", "Zref", "Alpha", "Beta", "Mach", "pb/2V", "qc/2V",
    "rb/2V", "p'b/2V", "r'b/2V", "CXtot", "CYtot", "CZtot", "Cltot", "Cmtot", "Cntot", "Cl'tot",
    "Cn'tot", "CLtot", "CDtot", "CDvis", "CDind", "CLff", "CDff", "CYff", "e",
];

/// The five rows' name prefixes in AVL's order (CL, CY, Cl', Cm, Cn').
const ROW_PREFIXES: [&str; 5] = ["CL", "CY", "Cl", "Cm", "Cn"];

/// One `NAME = value` pair and where it was.
#[derive(Debug, Clone)]
pub(super) struct Pair {
    pub(super) name: String,
    pub(super) value: f64,
    pub(super) line: usize,
}

/// Splits a line into its `NAME = value` pairs: the name is the run of non-blank characters
/// before each `=`, the value the run after it.
pub(super) fn pairs_of_line(text: &str, line: usize, origin: &str) -> Result<Vec<Pair>, AvlError> {
    let mut pairs = Vec::new();
    let mut rest = text;
    while let Some(eq) = rest.find('=') {
        let before = rest[..eq].trim_end();
        let name = before
            .rsplit(char::is_whitespace)
            .next()
            .unwrap_or_default()
            .to_owned();
        let after = rest[eq + 1..].trim_start();
        let token_len = after.find(char::is_whitespace).unwrap_or(after.len());
        let token = &after[..token_len];
        if name.is_empty() {
            return Err(syntax(origin, line, "a name before `=`"));
        }
        let value = parse_number(token).ok_or_else(|| {
            syntax(
                origin,
                line,
                format!("a number after `{name} =`, found `{token}`"),
            )
        })?;
        pairs.push(Pair { name, value, line });
        rest = &after[token_len..];
    }
    Ok(pairs)
}

/// A finite number as Fortran prints it (`-0.00000`, `0.50000E-01`, `.5`); `None` for anything
/// else, including the `*****` of an overflowed field.
pub(super) fn parse_number(token: &str) -> Option<f64> {
    let value: f64 = token.parse().ok()?;
    value.is_finite().then_some(value)
}

fn syntax(origin: &str, line: usize, expected: impl Into<String>) -> AvlError {
    AvlError::Syntax {
        file: origin.to_owned(),
        line,
        expected: expected.into(),
    }
}

pub(super) fn content(origin: &str, expected: impl Into<String>) -> AvlError {
    AvlError::Content {
        file: origin.to_owned(),
        expected: expected.into(),
    }
}

/// A control-derivative name `CLd3`, `Cnd12`, `CDffd1`, `ed2`: (row, control index ≥ 1).
/// Rows 0–4 are CL, CY, Cl', Cm, Cn'; 5 is CDff, 6 is e; 7 is CD (printed by some versions).
pub(super) fn control_derivative_name(name: &str) -> Option<(usize, usize)> {
    let digits_start = name.trim_end_matches(|c: char| c.is_ascii_digit()).len();
    if digits_start == name.len() {
        return None;
    }
    let index: usize = name[digits_start..].parse().ok()?;
    let base = name[..digits_start].strip_suffix('d')?;
    let row = match base {
        "CL" => 0,
        "CY" => 1,
        "Cl" => 2,
        "Cm" => 3,
        "Cn" => 4,
        "CDff" => 5,
        "e" => 6,
        "CD" => 7,
        _ => return None,
    };
    (index >= 1).then_some((row, index))
}

/// Everything the scan collected, before the required values are checked.
#[derive(Debug, Default)]
struct Scan {
    known: HashMap<String, Pair>,
    /// Single-pair header lines after `CLtot` with a name the parser does not know: the control
    /// deflections (then the design-parameter values).
    deflections: Vec<Pair>,
    /// (row, index) → pair.
    control_derivatives: HashMap<(usize, usize), Pair>,
    /// The highest `dK` of the control-column headings (`elevator     d1     rudder       d2`).
    declared_controls: usize,
    configuration: Option<String>,
    run_case: Option<String>,
    orientation: Option<AvlAxisOrientation>,
    spiral: Option<Pair>,
}

impl AvlStabilityDerivatives {
    /// Parses the text of an AVL `.st` file; `origin` (the file name) prefixes errors.
    ///
    /// # Errors
    /// [`AvlError::Syntax`] naming the line of a malformed pair, a duplicated quantity (two
    /// run cases in one file) or a body-axis (`SB`) file; [`AvlError::Content`] naming a
    /// required quantity that is missing or out of range.
    pub fn parse(text: &str, origin: &str) -> Result<Self, AvlError> {
        let scan = scan(text, origin)?;
        build(scan, origin)
    }

    /// Reads and parses an AVL `.st` file.
    ///
    /// # Errors
    /// [`AvlError::Read`] if the file cannot be read, else as [`AvlStabilityDerivatives::parse`].
    pub fn read(path: &std::path::Path) -> Result<Self, AvlError> {
        let name = path.display().to_string();
        let text = soar_aero::read_text_file(path).map_err(|source| AvlError::Read {
            file: name.clone(),
            source,
        })?;
        Self::parse(&text, &name)
    }

    /// The control called `name` (case-insensitive), as its 0-based position.
    pub fn control_index(&self, name: &str) -> Option<usize> {
        self.controls
            .iter()
            .position(|c| c.name.eq_ignore_ascii_case(name))
    }
}

fn scan(text: &str, origin: &str) -> Result<Scan, AvlError> {
    let mut scan = Scan::default();
    let mut in_derivatives = false;
    let mut after_totals = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let trimmed = raw.trim();
        if let Some(name) = trimmed.strip_prefix("Configuration:") {
            scan.configuration = Some(name.trim().to_owned());
            continue;
        }
        if let Some(name) = trimmed.strip_prefix("Run case:") {
            scan.run_case = Some(name.trim().to_owned());
            continue;
        }
        if trimmed.starts_with("Standard axis orientation") {
            scan.orientation = Some(AvlAxisOrientation::Standard);
            continue;
        }
        if trimmed.starts_with("Geometric axis orientation") {
            scan.orientation = Some(AvlAxisOrientation::Geometric);
            continue;
        }
        if trimmed.starts_with("Geometry-axis derivatives") || trimmed.starts_with("Body-axis") {
            return Err(syntax(
                origin,
                line,
                "stability-axis derivatives (this is a body-axis `SB` file; write the file with \
                 AVL's `ST` command)",
            ));
        }
        if trimmed.starts_with("Stability-axis derivatives") {
            in_derivatives = true;
            continue;
        }
        if trimmed.starts_with("Clb Cnr / Clr Cnb") {
            let mut pairs = pairs_of_line(raw, line, origin)?;
            let pair = pairs
                .pop()
                .ok_or_else(|| syntax(origin, line, "a number after `Clb Cnr / Clr Cnb  =`"))?;
            if let Some(first) = &scan.spiral {
                return Err(duplicate(origin, line, "Clb Cnr / Clr Cnb", first.line));
            }
            scan.spiral = Some(pair);
            continue;
        }
        if in_derivatives && !raw.contains('=') {
            let declared = raw
                .split_whitespace()
                .filter_map(|t| t.strip_prefix('d')?.parse::<usize>().ok())
                .max()
                .unwrap_or(0);
            scan.declared_controls = scan.declared_controls.max(declared);
            continue;
        }
        let pairs = pairs_of_line(raw, line, origin)?;
        let single = pairs.len() == 1;
        for pair in pairs {
            if IGNORED_HEADER_NAMES.contains(&pair.name.as_str()) {
                continue;
            }
            if let Some(key) = control_derivative_name(&pair.name) {
                if let Some(first) = scan.control_derivatives.get(&key) {
                    return Err(duplicate(origin, line, &pair.name, first.line));
                }
                scan.control_derivatives.insert(key, pair);
                continue;
            }
            let known = HEADER_NAMES.contains(&pair.name.as_str())
                || is_stability_derivative_name(&pair.name)
                || pair.name == "Xnp";
            if known {
                if let Some(first) = scan.known.get(&pair.name) {
                    return Err(duplicate(origin, line, &pair.name, first.line));
                }
                if pair.name == "CLtot" {
                    after_totals = true;
                }
                scan.known.insert(pair.name.clone(), pair);
            } else if single && after_totals && !in_derivatives {
                scan.deflections.push(pair);
            }
            // Anything else (design-parameter derivatives `CLg1`, quantities of newer AVL
            // versions) is not needed and skipped.
        }
    }
    Ok(scan)
}

fn duplicate(origin: &str, line: usize, name: &str, first_line: usize) -> AvlError {
    syntax(
        origin,
        line,
        format!(
            "one value of `{name}`, found a second (the first is on line {first_line}): the file \
             holds more than one run case; write one ST file per run case"
        ),
    )
}

fn is_stability_derivative_name(name: &str) -> bool {
    ROW_PREFIXES.iter().any(|row| {
        name.strip_prefix(row)
            .is_some_and(|v| matches!(v, "a" | "b" | "p" | "q" | "r"))
    })
}

// tidy: one statement per quantity of the `.st` format, read into its field: a list, not logic.
fn build(scan: Scan, origin: &str) -> Result<AvlStabilityDerivatives, AvlError> {
    if scan.known.is_empty() {
        return Err(content(
            origin,
            "AVL stability-derivative output (`Sref = …`, `CLa = …`; AVL: OPER, X, ST file), \
             found no AVL quantity",
        ));
    }
    let req = |name: &str, what: &str| -> Result<f64, AvlError> {
        scan.known.get(name).map(|p| p.value).ok_or_else(|| {
            content(
                origin,
                format!(
                    "`{name}` ({what}), not found: the file is incomplete or not AVL ST output"
                ),
            )
        })
    };
    let opt = |name: &str| scan.known.get(name).map(|p| p.value);
    let positive = |name: &str, what: &str| -> Result<f64, AvlError> {
        let v = req(name, what)?;
        if v > 0.0 {
            Ok(v)
        } else {
            let line = scan.known[name].line;
            Err(syntax(
                origin,
                line,
                format!("a positive `{name}` ({what}), found {v}"),
            ))
        }
    };
    let reference = AvlReference {
        area: positive("Sref", "reference area")?,
        chord: positive("Cref", "reference chord")?,
        span: positive("Bref", "reference span")?,
        point: [
            req("Xref", "moment reference x")?,
            req("Yref", "moment reference y")?,
            req("Zref", "moment reference z")?,
        ],
    };
    let run_case = AvlRunCase {
        name: scan.run_case.clone(),
        alpha_deg: req("Alpha", "run-case angle of attack, deg")?,
        beta_deg: req("Beta", "run-case sideslip, deg")?,
        mach: req("Mach", "run-case Mach number")?,
        roll_rate_body: req("pb/2V", "run-case roll rate")?,
        pitch_rate: req("qc/2V", "run-case pitch rate")?,
        yaw_rate_body: req("rb/2V", "run-case yaw rate")?,
        roll_rate_stability: opt("p'b/2V"),
        yaw_rate_stability: opt("r'b/2V"),
        cx_total: opt("CXtot"),
        side_force_total: req("CYtot", "total side force")?,
        cz_total: opt("CZtot"),
        roll_body_total: opt("Cltot"),
        pitch_total: req("Cmtot", "total pitching moment")?,
        yaw_body_total: opt("Cntot"),
        roll_stability_total: req("Cl'tot", "total stability-axis rolling moment")?,
        yaw_stability_total: req("Cn'tot", "total stability-axis yawing moment")?,
        lift_total: req("CLtot", "total lift")?,
        drag_total: req("CDtot", "total drag")?,
        drag_viscous: opt("CDvis"),
        drag_induced: opt("CDind"),
        lift_trefftz: opt("CLff"),
        drag_trefftz: opt("CDff"),
        side_force_trefftz: opt("CYff"),
        span_efficiency: opt("e"),
    };
    let column = |suffix: &str, what: &str| -> Result<AvlDerivativeColumn, AvlError> {
        let mut rows = [0.0; 5];
        for (row, prefix) in rows.iter_mut().zip(ROW_PREFIXES) {
            *row = req(&format!("{prefix}{suffix}"), what)?;
        }
        Ok(AvlDerivativeColumn::from_rows(rows))
    };
    let alpha = column("a", "an alpha derivative, per radian")?;
    let beta = column("b", "a beta derivative, per radian")?;
    let roll_rate = column("p", "a roll-rate derivative, per p'b/2V")?;
    let pitch_rate = column("q", "a pitch-rate derivative, per qc/2V")?;
    let yaw_rate = column("r", "a yaw-rate derivative, per r'b/2V")?;

    let count = scan
        .control_derivatives
        .keys()
        .map(|&(_, index)| index)
        .max()
        .unwrap_or(0)
        .max(scan.declared_controls);
    let mut controls = Vec::with_capacity(count);
    for index in 1..=count {
        let deflection = scan.deflections.get(index - 1).ok_or_else(|| {
            content(
                origin,
                format!(
                    "the run-case deflection of control d{index} (a `name = value` line after \
                     `CLtot`), found {} control lines",
                    scan.deflections.len()
                ),
            )
        })?;
        let mut rows = [0.0; 5];
        for (row, (value, prefix)) in rows.iter_mut().zip(ROW_PREFIXES).enumerate() {
            *value = scan
                .control_derivatives
                .get(&(row, index))
                .map(|p| p.value)
                .ok_or_else(|| {
                    content(
                        origin,
                        format!(
                            "`{prefix}d{index}` (derivative of {prefix} with respect to control \
                             d{index}, `{}`), not found",
                            deflection.name
                        ),
                    )
                })?;
        }
        controls.push(AvlControl {
            name: deflection.name.clone(),
            deflection: deflection.value,
            derivatives: AvlDerivativeColumn::from_rows(rows),
            trefftz_drag: scan.control_derivatives.get(&(5, index)).map(|p| p.value),
            span_efficiency: scan.control_derivatives.get(&(6, index)).map(|p| p.value),
        });
    }
    let neutral_point_x = opt("Xnp");
    if neutral_point_x.is_none() && alpha.lift != 0.0 {
        // AVL's DERMATS prints the neutral point after every derivative whenever CLa ≠ 0, so
        // its absence means the file was cut short.
        return Err(content(
            origin,
            "`Xnp` (AVL prints the neutral point after the control derivatives whenever CLa is \
             not 0), not found: the file looks truncated",
        ));
    }
    Ok(AvlStabilityDerivatives {
        configuration: scan.configuration,
        orientation: scan.orientation.unwrap_or(AvlAxisOrientation::Standard),
        reference,
        run_case,
        alpha,
        beta,
        roll_rate,
        pitch_rate,
        yaw_rate,
        controls,
        neutral_point_x,
        spiral_stability_ratio: scan.spiral.map(|p| p.value),
    })
}

// ---------------------------------------------------------------------------------------------
// Conversion
