//! The geometry → airframe conversion (module docs of [`crate::geometry`]).

use soar_aero::AirframeFile;
use soar_atmosphere::{Atmosphere, Isa1976};
use soar_vlm::{Camber, Configuration, FlightCondition, Lattice, Solution, Surface};

use super::write::{Noted, Row, airframe_text};
use super::{GeometryError, GeometryFile, ProfileDrag};

/// A converted geometry: the airframe, its commented RON text and the lattice solution at
/// α_ref.
#[derive(Debug, Clone)]
pub struct GeometryAirframe {
    /// The airframe, parsed back from `text` (so it is exactly what the file says).
    pub airframe: AirframeFile,
    /// The airframe file's text.
    pub text: String,
    /// The lattice solution at α_ref.
    pub solution: Solution,
    /// Things the user should know (unmapped or negated controls).
    pub notes: Vec<String>,
}

/// Half-width of the α stencil of the induced-drag quadratic, rad (assumed: any width gives
/// the same exact quadratic; 0.05 rad keeps it inside the small-angle range).
const POLAR_STENCIL_RAD: f64 = 0.05;

/// Below this a coefficient is rounding noise of a symmetric term (assumed, because the
/// lattice's symmetric terms come out below 1e-14 and real ones above 1e-6).
pub(super) const SYMMETRY_ZERO: f64 = 1e-12;

/// soar's control names and the primary moment row (3 = Cl, 4 = Cm, 5 = Cn) whose sign they
/// must have (negative).
const SOAR_CONTROLS: [(&str, usize); 3] = [("elevator", 4), ("aileron", 3), ("rudder", 5)];

/// soar's index (0 elevator, 1 aileron, 2 rudder) and primary moment row of a control named
/// `name` (any case), if it is one of soar's.
pub(super) fn soar_control(name: &str) -> Option<(usize, usize)> {
    SOAR_CONTROLS
        .iter()
        .enumerate()
        .find(|(_, (n, _))| n.eq_ignore_ascii_case(name))
        .map(|(k, (_, primary))| (k, *primary))
}

pub(super) fn field_error(file: &str, field: &str, expected: String) -> GeometryError {
    GeometryError::Field {
        file: file.to_owned(),
        field: field.to_owned(),
        expected,
    }
}

pub(super) fn check_scalars(g: &GeometryFile, file: &str) -> Result<(), GeometryError> {
    if !(g.alpha_ref_rad.is_finite() && g.alpha_ref_rad.abs() <= 0.3) {
        return Err(field_error(
            file,
            "alpha_ref_rad",
            format!(
                "|alpha| <= 0.3 rad (the lattice assumes small angles; is it in degrees?), found {}",
                g.alpha_ref_rad
            ),
        ));
    }
    if !(g.mass.mass_kg.is_finite() && g.mass.mass_kg > 0.0) {
        return Err(field_error(
            file,
            "mass.mass_kg",
            format!("a mass > 0 kg, found {}", g.mass.mass_kg),
        ));
    }
    for (k, v) in g.mass.cg_m.iter().enumerate() {
        if !v.is_finite() {
            return Err(field_error(
                file,
                &format!("mass.cg_m[{k}]"),
                format!("a finite number, found {v}"),
            ));
        }
    }
    match g.profile_drag {
        ProfileDrag::Given {
            cd_min,
            k,
            cl_at_min_drag,
        } => {
            if !(cd_min.is_finite() && cd_min >= 0.0 && k.is_finite() && k >= 0.0) {
                return Err(field_error(
                    file,
                    "profile_drag",
                    format!("cd_min >= 0 and k >= 0, found cd_min {cd_min}, k {k}"),
                ));
            }
            if !cl_at_min_drag.is_finite() {
                return Err(field_error(
                    file,
                    "profile_drag.cl_at_min_drag",
                    format!("a finite number, found {cl_at_min_drag}"),
                ));
            }
        }
        ProfileDrag::SkinFriction { airspeed_mps } => {
            if !(airspeed_mps.is_finite() && airspeed_mps > 0.0) {
                return Err(field_error(
                    file,
                    "profile_drag.airspeed_mps",
                    format!("an airspeed > 0 m/s, found {airspeed_mps}"),
                ));
            }
        }
    }
    Ok(())
}

/// Planform area of a surface (both sides when mirrored), m²: Σ ½(c₀ + c₁)·|Δ(y, z)|.
fn planform_area_m2(s: &Surface) -> f64 {
    let one: f64 = s
        .sections
        .windows(2)
        .map(|w| {
            let d = (w[1].leading_edge_m[1] - w[0].leading_edge_m[1])
                .hypot(w[1].leading_edge_m[2] - w[0].leading_edge_m[2]);
            0.5 * (w[0].chord_m + w[1].chord_m) * d
        })
        .sum();
    if s.mirror { 2.0 * one } else { one }
}

/// Mean thickness ratio of a surface's sections from their NACA codes (last two digits), and
/// whether every section had one.
fn thickness_ratio(s: &Surface) -> (f64, bool) {
    let mut all = true;
    let t: Vec<f64> = s
        .sections
        .iter()
        .map(|sec| match &sec.camber {
            Camber::Naca4(code) => code
                .trim()
                .get(2..4)
                .and_then(|d| d.parse::<f64>().ok())
                .map_or(DEFAULT_THICKNESS_RATIO, |d| d / 100.0),
            _ => {
                all = false;
                DEFAULT_THICKNESS_RATIO
            }
        })
        .collect();
    (t.iter().sum::<f64>() / t.len() as f64, all)
}

/// Thickness ratio of a section without a NACA code (assumed, because 12 % is the usual
/// sailplane and model-aircraft section thickness and the form factor changes by 2 % per 1 %).
const DEFAULT_THICKNESS_RATIO: f64 = 0.12;

/// The flat-plate estimate of the profile drag coefficient and its description.
fn skin_friction(g: &GeometryFile, airspeed_mps: f64) -> (f64, String) {
    let air = Isa1976::standard().state(0.0);
    let nu = air.dynamic_viscosity_pa_s / air.density_kg_m3;
    let mut total = 0.0;
    let mut parts = Vec::new();
    for s in &g.surfaces {
        let area = planform_area_m2(s);
        let span: f64 = s
            .sections
            .windows(2)
            .map(|w| {
                (w[1].leading_edge_m[1] - w[0].leading_edge_m[1])
                    .hypot(w[1].leading_edge_m[2] - w[0].leading_edge_m[2])
            })
            .sum::<f64>()
            * if s.mirror { 2.0 } else { 1.0 };
        let chord = area / span;
        let re = airspeed_mps * chord / nu;
        let cf = 0.455 / re.log10().powf(2.58);
        let (tc, naca) = thickness_ratio(s);
        let ff = 1.0 + 0.6 / 0.3 * tc + 100.0 * tc.powi(4);
        let wet = (1.977 + 0.52 * tc) * area;
        let cd = cf * ff * wet / g.reference.area_m2;
        total += cd;
        parts.push(format!(
            "{} Re {:.3e} Cf {:.5} t/c {:.3}{} FF {:.3} Swet {:.4} m^2 -> {:.5}",
            s.name,
            re,
            cf,
            tc,
            if naca { "" } else { " (assumed)" },
            ff,
            wet,
            cd
        ));
    }
    (
        total,
        format!(
            "flat-plate estimate at {airspeed_mps} m/s, ISA sea level (Schlichting turbulent Cf = 0.455/(log10 Re)^2.58, Raymer form factor and wetted area; no fuselage): {}",
            parts.join("; ")
        ),
    )
}

/// The polar: (cd_min, k, cl_at_min_drag) with their sources.
pub(super) fn polar(
    g: &GeometryFile,
    lattice: &Lattice,
) -> Result<(Noted, Noted, Noted), GeometryError> {
    let at = |alpha_rad: f64| {
        let s = lattice.solve(&FlightCondition {
            alpha_rad,
            ..Default::default()
        });
        (s.stability.lift, s.trefftz.induced_drag)
    };
    let pts = [
        at(g.alpha_ref_rad - POLAR_STENCIL_RAD),
        at(g.alpha_ref_rad),
        at(g.alpha_ref_rad + POLAR_STENCIL_RAD),
    ];
    // The quadratic a + b CL + c CL² through the three points (Newton's divided differences).
    let (x0, y0) = pts[0];
    let (x1, y1) = pts[1];
    let (x2, y2) = pts[2];
    let d01 = (y1 - y0) / (x1 - x0);
    let d12 = (y2 - y1) / (x2 - x1);
    let c = (d12 - d01) / (x2 - x0);
    let b = d01 - c * (x0 + x1);
    let a = y0 - b * x0 - c * x0 * x0;
    let (cdp, kp, clp, profile_note) = match g.profile_drag {
        ProfileDrag::Given {
            cd_min,
            k,
            cl_at_min_drag,
        } => (
            cd_min,
            k,
            cl_at_min_drag,
            format!(
                "profile drag given in the geometry file (CDp {cd_min} + {k} (CL - {cl_at_min_drag})^2)"
            ),
        ),
        ProfileDrag::SkinFriction { airspeed_mps } => {
            let (cd, note) = skin_friction(g, airspeed_mps);
            (cd, 0.0, 0.0, note)
        }
    };
    let big_k = kp + c;
    if !(big_k.is_finite() && big_k > 0.0) {
        return Err(field_error(
            &g.name,
            "surfaces",
            format!("a configuration whose induced drag grows with lift (found k = {big_k})"),
        ));
    }
    let big_b = -2.0 * kp * clp + b;
    let big_a = cdp + kp * clp * clp + a;
    let cl_star = -big_b / (2.0 * big_k);
    let cd_min = big_a - big_b * big_b / (4.0 * big_k);
    let induced = format!(
        "lattice Trefftz-plane CDi = {a:.6} + {b:.6} CL + {c:.6} CL^2 (from alpha_ref and +-{POLAR_STENCIL_RAD} rad)"
    );
    Ok((
        Noted::new(
            cd_min,
            format!("{profile_note}; plus the minimum of the {induced}"),
        ),
        Noted::new(big_k, format!("{kp} (profile) + {c:.6} ({induced})")),
        Noted::new(
            cl_star,
            "the minimum of the profile + induced quadratic".to_owned(),
        ),
    ))
}

/// The geometry with every surface oriented by soar-vlm's rule (`Surface::oriented`,
/// docs/vlm.md: a wing listed tip first or drawn on the left of its mirror plane is the same
/// wing listed root to tip on the right), and a note for each surface changed. The lattice
/// configuration is validated first, in the file's own order, so that an error names the
/// sections as the file lists them.
///
/// # Errors
/// [`GeometryError::Lattice`] naming the field.
pub(super) fn oriented(
    g: &GeometryFile,
    origin: &str,
) -> Result<(GeometryFile, Vec<String>), GeometryError> {
    Configuration {
        surfaces: g.surfaces.clone(),
        reference: g.reference,
    }
    .validate()
    .map_err(|source| GeometryError::Lattice {
        file: origin.to_owned(),
        source,
    })?;
    let mut out = g.clone();
    let mut notes = Vec::new();
    for (i, s) in out.surfaces.iter_mut().enumerate() {
        let (o, changes) = s.oriented();
        notes.extend(
            changes
                .into_iter()
                .map(|c| format!("surfaces[{i}] ('{}'): {c}", s.name)),
        );
        *s = o;
    }
    Ok((out, notes))
}

/// A warning when the geometry's lattice (at the largest of `spans_m`, if any) has nearly as
/// many panels as soar-vlm accepts: its factorisation takes seconds. `None` when it is far
/// from the limit, or when the geometry is invalid (the conversion reports that).
pub fn panel_warning(g: &GeometryFile, spans_m: &[f64]) -> Option<String> {
    let (g, _) = oriented(g, "").ok()?;
    let g = match spans_m
        .iter()
        .copied()
        .filter(|b| b.is_finite())
        .reduce(f64::max)
    {
        Some(b) => super::spans::telescoped(&g, b, "").ok()?,
        None => g,
    };
    Configuration {
        surfaces: g.surfaces,
        reference: g.reference,
    }
    .panel_warning()
}

/// Geometry → airframe at the geometry's own span (`origin` names the file in the comments
/// and errors).
///
/// # Errors
/// [`GeometryError`] naming the file and field.
pub fn convert_geometry(g: &GeometryFile, origin: &str) -> Result<GeometryAirframe, GeometryError> {
    convert_with_lattice(g, origin).map(|(out, _)| out)
}

/// [`convert_geometry`], and the lattice it factorised (`--spans` solves it at more conditions
/// instead of factorising it a second time).
pub(super) fn convert_with_lattice(
    g: &GeometryFile,
    origin: &str,
) -> Result<(GeometryAirframe, Lattice), GeometryError> {
    check_scalars(g, origin)?;
    let (oriented, mut notes) = oriented(g, origin)?;
    let g = &oriented;
    let config = Configuration {
        surfaces: g.surfaces.clone(),
        reference: g.reference,
    };
    let lattice = Lattice::new(&config).map_err(|source| GeometryError::Lattice {
        file: origin.to_owned(),
        source,
    })?;
    let solution = lattice.solve(&FlightCondition {
        alpha_rad: g.alpha_ref_rad,
        ..Default::default()
    });
    let (cd_min, k, cl_star) = polar(g, &lattice).map_err(|e| match e {
        GeometryError::Field {
            field, expected, ..
        } => GeometryError::Field {
            file: origin.to_owned(),
            field,
            expected,
        },
        e => e,
    })?;
    let rows = rows(&solution, &mut notes);
    let text = airframe_text(&super::write::Document {
        geometry: g,
        origin,
        solution: &solution,
        panels: lattice.panel_count(),
        rows: &rows,
        polar: [&cd_min, &k, &cl_star],
        notes: &notes,
    });
    let airframe =
        AirframeFile::from_ron_str(&text, origin).map_err(|source| GeometryError::Airframe {
            file: origin.to_owned(),
            source,
        })?;
    Ok((
        GeometryAirframe {
            airframe,
            text,
            solution,
            notes,
        },
        lattice,
    ))
}

/// soar's five rows (CL, CY, Cl, Cm, Cn) from the solution, controls mapped and signed.
fn rows(s: &Solution, notes: &mut Vec<String>) -> [Row; 5] {
    let (sa, ca) = s.condition.alpha_rad.sin_cos();
    let b = &s.body_derivatives;
    let body = |c: &soar_vlm::BodyCoefficients| [c.cx, c.cy, c.cz, c.cl, c.cm, c.cn];
    // Row values of a body-axis column: CL = s·CX − c·CZ, then CY, Cl, Cm, Cn.
    let col = |c: &soar_vlm::BodyCoefficients| {
        let v = body(c);
        [sa * v[0] - ca * v[2], v[1], v[3], v[4], v[5]]
    };
    let mut rows: [Row; 5] = Default::default();
    // Terms that vanish by the left-right symmetry come out at rounding level (~1e-16); they
    // are written as 0 with the lattice's value in the note.
    let noted = |v: f64, note: String| {
        if v.abs() < SYMMETRY_ZERO {
            Noted::new(0.0, format!("{note} = {v:.1e}, zero by symmetry"))
        } else {
            Noted::new(v, note)
        }
    };
    let reference = col(&s.body);
    let columns = [
        ("beta", col(&b.beta), "lattice d/dbeta, body axes"),
        (
            "p",
            col(&b.roll_rate),
            "lattice d/d(pb/2V), body rate and axes",
        ),
        ("q", col(&b.pitch_rate), "lattice d/d(qc/2V)"),
        (
            "r",
            col(&b.yaw_rate),
            "lattice d/d(rb/2V), body rate and axes",
        ),
    ];
    let alpha = col(&b.alpha);
    for (i, row) in rows.iter_mut().enumerate() {
        row.at_reference = noted(reference[i], "lattice at alpha_ref".into());
        // CL's α derivative includes the turning of the stability axes (−CD).
        row.alpha = if i == 0 {
            Noted::new(
                s.stability_derivatives.alpha.lift,
                "lattice dCL/dalpha, stability axes".into(),
            )
        } else {
            noted(alpha[i], "lattice d/dalpha, body axes".into())
        };
        for (name, values, note) in &columns {
            let n = noted(values[i], (*note).into());
            match *name {
                "beta" => row.beta = n,
                "p" => row.p = n,
                "q" => row.q = n,
                _ => row.r = n,
            }
        }
    }
    for (name, derivative) in &b.controls {
        let Some((k, primary)) = soar_control(name) else {
            notes.push(format!(
                "control '{name}' is not soar's elevator, aileron or rudder: left undeflected"
            ));
            continue;
        };
        let v = col(derivative);
        let primary_value = body(derivative)[primary];
        let sign = if primary_value > 0.0 { -1.0 } else { 1.0 };
        if sign < 0.0 {
            notes.push(format!(
                "control '{name}' negated so that its primary moment has soar's sign (negative)"
            ));
        }
        for (i, row) in rows.iter_mut().enumerate() {
            let note = format!(
                "lattice d/d({name}) per rad{}",
                if sign < 0.0 {
                    ", negated (soar's sign)"
                } else {
                    ""
                }
            );
            let n = noted(sign * v[i], note);
            match k {
                0 => row.elevator = n,
                1 => row.aileron = n,
                _ => row.rudder = n,
            }
        }
    }
    rows
}
