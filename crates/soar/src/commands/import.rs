//! `soar import avl FILE.st …`: an AVL stability-derivative file into a soar airframe file;
//! `soar import geometry FILE.ron --out …`: a geometry file through soar's vortex-lattice
//! method (`soar_interchange::geometry`) into one.
//!
//! The parsing and the conversion live in `soar_interchange::avl` (its module docs hold every
//! equation); this module turns the command line and an optional template airframe into the
//! values AVL does not know, each tagged with where it came from, and writes the file.

use std::path::Path;
use std::process::ExitCode;

use crate::args::{AvlArgs, GeometryArgs, ImportCommand};

use soar_aero::{AeroModelSpec, AirframeFile, InertiaData, PropulsionData};
use soar_interchange::avl::{
    AvlAirframeInputs, AvlControlAssignment, AvlControlMapping, AvlControlSign,
    AvlStabilityDerivatives, Sourced, convert_to_airframe, default_stall,
};

/// Runs an import command; exit 3 for bad input (the message names the file, option or field),
/// 1 when the output cannot be written.
pub(crate) fn command(command: ImportCommand) -> ExitCode {
    let (name, result) = match command {
        ImportCommand::Avl(args) => ("avl", import_avl(&args)),
        ImportCommand::Geometry(args) => ("geometry", import_geometry(&args)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(message)) => {
            eprintln!("soar: import {name}: {message}");
            ExitCode::from(super::EXIT_CONFIG)
        }
        Err(Failure::Output(message)) => {
            eprintln!("soar: import {name}: {message}");
            ExitCode::from(super::EXIT_RUNTIME)
        }
    }
}

fn import_geometry(args: &GeometryArgs) -> Result<(), Failure> {
    use soar_interchange::geometry::{GeometryFile, convert_geometry};
    let geometry = GeometryFile::read(&args.file).map_err(input)?;
    let origin = args.file.display().to_string();
    // Near the panel limit the factorisation takes seconds: say so before it starts (the
    // largest span has the most panels).
    let spans: Vec<f64> = args
        .spans
        .iter()
        .filter_map(|s| parse_span_m(s).ok())
        .collect();
    if let Some(warning) = soar_interchange::geometry::panel_warning(&geometry, &spans) {
        eprintln!("soar: import geometry: warning: {origin}: {warning}");
    }
    if !args.spans.is_empty() {
        return import_geometry_spans(args, &geometry, &origin);
    }
    let out = convert_geometry(&geometry, &origin).map_err(input)?;
    write_output(&args.out, args.force, &out.text)?;
    for note in &out.notes {
        eprintln!("soar: import geometry: note: {note}");
    }
    let s = &out.solution;
    println!(
        "wrote {} (airframe `{}`: CL {:.4} at alpha {:.2}°, CL_alpha {:.3}/rad, Cm_alpha {:.3}/rad, span efficiency {:.3})",
        args.out.display(),
        out.airframe.name(),
        s.stability.lift,
        geometry.alpha_ref_rad.to_degrees(),
        s.stability_derivatives.alpha.lift,
        s.stability_derivatives.alpha.pitch,
        s.trefftz.span_efficiency
    );
    Ok(())
}

/// `--spans`: the hybrid-table form over the given wingspans.
fn import_geometry_spans(
    args: &GeometryArgs,
    geometry: &soar_interchange::geometry::GeometryFile,
    origin: &str,
) -> Result<(), Failure> {
    let spans: Vec<f64> = args
        .spans
        .iter()
        .map(|s| parse_span_m(s))
        .collect::<Result<_, _>>()?;
    let out = soar_interchange::geometry::convert_geometry_spans(geometry, origin, &spans)
        .map_err(input)?;
    write_output(&args.out, args.force, &out.text)?;
    for note in &out.notes {
        eprintln!("soar: import geometry: note: {note}");
    }
    println!(
        "wrote {} (airframe `{}`: hybrid tables over {} wingspans, reference {:.4} m)",
        args.out.display(),
        out.airframe.name(),
        out.spans.len(),
        out.reference_wingspan_m
    );
    for s in &out.spans {
        let r = &s.at_reference;
        println!(
            "  b {:.4} m: S {:.4} m², CL {:.4}, CL_alpha {:.3}/rad, Cm_alpha {:.3}/rad, Cl_p {:.4}, span efficiency {:.3}",
            s.span_m,
            s.area_m2,
            r.stability.lift,
            r.stability_derivatives.alpha.lift,
            r.stability_derivatives.alpha.pitch,
            r.stability_derivatives.roll_rate.roll,
            r.trefftz.span_efficiency
        );
    }
    Ok(())
}

/// One `--spans` entry: metres, or a number with `m` or `ft`.
fn parse_span_m(text: &str) -> Result<f64, Failure> {
    let t = text.trim();
    let (number, scale) = if let Some(n) = t.strip_suffix("ft") {
        (n, 0.3048)
    } else if let Some(n) = t.strip_suffix('m') {
        (n, 1.0)
    } else {
        (t, 1.0)
    };
    number
        .trim()
        .parse::<f64>()
        .map(|v| v * scale)
        .map_err(|_| {
            input(format!(
                "--spans: expected wingspans in metres (or with a unit, e.g. 8ft,12ft), found `{text}`"
            ))
        })
}

/// Writes `text` to `out` (creating its folder), refusing to overwrite without `force`.
fn write_output(out: &Path, force: bool, text: &str) -> Result<(), Failure> {
    if out.exists() && !force {
        return Err(input(format!(
            "{} exists; pass --force to overwrite it",
            out.display()
        )));
    }
    if let Some(parent) = out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| Failure::Output(format!("{}: {e}", parent.display())))?;
    }
    std::fs::write(out, text)
        .map_err(|e| Failure::Output(format!("{}: cannot write: {e}", out.display())))
}

/// Why an import failed.
#[derive(Debug)]
enum Failure {
    /// Bad input: exit 3.
    Input(String),
    /// The output could not be written: exit 1.
    Output(String),
}

fn input(message: impl std::fmt::Display) -> Failure {
    Failure::Input(message.to_string())
}

fn import_avl(args: &AvlArgs) -> Result<(), Failure> {
    let avl = AvlStabilityDerivatives::read(&args.file).map_err(input)?;
    let template = args
        .template
        .as_deref()
        .map(|path| soar_aero::load_airframe(path).map(|t| (path, t)))
        .transpose()
        .map_err(|e| input(format!("--template: {e}")))?;
    let inputs = inputs(args, &avl, template.as_ref().map(|(p, t)| (*p, t)))?;
    let origin = args.file.file_name().map_or_else(
        || args.file.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    );
    let out = convert_to_airframe(&avl, &origin, &inputs).map_err(input)?;
    write_output(&args.out, args.force, &out.text)?;
    for warning in &out.warnings {
        eprintln!("soar: import avl: note: {warning}");
    }
    let geometry = out.airframe.reference_geometry();
    println!(
        "wrote {} (airframe `{}`: S = {:.4} m², b = {:.3} m, c = {:.4} m, CL_max {}, stall at {:.1}°, {} AVL control(s))",
        args.out.display(),
        out.airframe.name(),
        geometry.area_m2,
        geometry.span_m,
        geometry.chord_m,
        out.airframe.cl_max(),
        out.airframe.stall_alpha_rad().to_degrees(),
        avl.controls.len()
    );
    Ok(())
}

/// Gathers what AVL does not know: option, else template, else (where the conversion has one) AVL
/// itself or a documented default.
fn inputs(
    args: &AvlArgs,
    avl: &AvlStabilityDerivatives,
    template: Option<(&Path, &AirframeFile)>,
) -> Result<AvlAirframeInputs, Failure> {
    let from_template =
        |field: &str| template.map(|(path, _)| format!("template {} ({field})", path.display()));
    let option = |name: &str| format!("option --{name}");
    let missing = |name: &str| input(format!("--{name} is required when no --template gives it"));
    let finite = |name: &str, v: f64| {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(input(format!(
                "--{name}: expected a finite number, found {v}"
            )))
        }
    };

    let mass_kg = match (args.mass, template) {
        (Some(m), _) if m.is_finite() && m > 0.0 => Sourced::new(m, option("mass")),
        (Some(m), _) => {
            return Err(input(format!(
                "--mass: expected a mass in kg (> 0), found {m}"
            )));
        }
        (None, Some((_, t))) => Sourced::new(
            t.mass().mass_kg,
            from_template("mass.mass_kg").unwrap_or_default(),
        ),
        (None, None) => return Err(missing("mass")),
    };
    let inertia_kgm2 = match (&args.inertia, template) {
        (Some(text), _) => Sourced::new(parse_inertia(text)?, option("inertia")),
        (None, Some((_, t))) => Sourced::new(
            t.mass().inertia_kgm2,
            from_template("mass.inertia_kgm2").unwrap_or_default(),
        ),
        (None, None) => return Err(missing("inertia")),
    };
    let propulsion = match template {
        Some((_, t)) => Sourced::new(
            *t.propulsion(),
            from_template("propulsion").unwrap_or_default(),
        ),
        None => Sourced::new(
            PropulsionData::None,
            "assumed a glider (no --template with propulsion): AVL knows no engine",
        ),
    };
    let template_polar = template.and_then(|(_, t)| t.drag_polar());
    let polar_value =
        |name: &str, given: Option<f64>, field: &str, of: fn(&soar_aero::DragPolar) -> f64| match (
            given,
            template_polar,
        ) {
            (Some(v), _) => finite(name, v).map(|v| Some(Sourced::new(v, option(name)))),
            (None, Some(p)) => Ok(Some(Sourced::new(
                of(&p),
                from_template(field).unwrap_or_default(),
            ))),
            (None, None) => Ok(None),
        };
    let cl_max = polar_value("cl-max", args.cl_max, "polar cl_max", |p| p.cl_max())?
        .ok_or_else(|| missing("cl-max"))?;
    let cl_min = polar_value("cl-min", args.cl_min, "polar cl_min", |p| p.cl_min())?
        .ok_or_else(|| missing("cl-min"))?;
    let cd_min = polar_value("cd0", args.cd0, "polar cd_min", |p| p.cd_min())?;
    let cl_at_min_drag = polar_value(
        "cl-min-drag",
        args.cl_min_drag,
        "polar cl_at_min_drag",
        |p| p.cl_at_min_drag(),
    )?;
    // k: the option, else AVL's e (the conversion's default), else the template's when AVL's e
    // is unusable.
    let avl_e_usable = avl
        .run_case
        .span_efficiency
        .is_some_and(soar_interchange::avl::usable_span_efficiency);
    let induced_drag_factor = match (args.induced_k, avl_e_usable, template_polar) {
        (Some(k), _, _) => Some(Sourced::new(finite("induced-k", k)?, option("induced-k"))),
        (None, false, Some(p)) => Some(Sourced::new(
            p.k(),
            from_template("polar induced-drag factor; AVL's e is unusable").unwrap_or_default(),
        )),
        _ => None,
    };
    let stall = match template.map(|(_, t)| t.aero_spec()) {
        Some(AeroModelSpec::StabilityDerivatives(spec)) => {
            Sourced::new(spec.stall, from_template("aero.stall").unwrap_or_default())
        }
        _ => default_stall(),
    };
    let length_unit_m = match args.length_unit {
        None => Sourced::new(
            1.0,
            "no --length-unit: the .avl file is taken to be in metres",
        ),
        Some(l) if l.is_finite() && l > 0.0 => Sourced::new(l, option("length-unit")),
        Some(l) => {
            return Err(input(format!(
                "--length-unit: expected metres per AVL length unit (> 0), found {l}"
            )));
        }
    };
    let controls = match &args.controls {
        Some(text) => parse_controls(text, avl, &args.file)?,
        None => AvlControlMapping::from_names(avl),
    };
    let name = match &args.name {
        Some(n) => n.clone(),
        None => args
            .out
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .filter(|s| !s.is_empty())
            .ok_or_else(|| input("--name is required when --out has no file name"))?,
    };
    Ok(AvlAirframeInputs {
        name,
        length_unit_m,
        mass_kg,
        inertia_kgm2,
        propulsion,
        cd_min,
        cl_at_min_drag,
        induced_drag_factor,
        cl_min,
        cl_max,
        stall,
        controls,
    })
}

/// `IXX,IYY,IZZ[,IXZ]`, kg·m².
fn parse_inertia(text: &str) -> Result<InertiaData, Failure> {
    let bad = || {
        input(format!(
            "--inertia: expected IXX,IYY,IZZ[,IXZ] in kg·m² (finite numbers), found `{text}`"
        ))
    };
    let values = text
        .split(',')
        .map(|v| v.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
        .collect::<Option<Vec<f64>>>()
        .ok_or_else(bad)?;
    if values.iter().take(3).any(|&moment| moment <= 0.0) {
        return Err(input(format!(
            "--inertia: expected positive moments IXX, IYY, IZZ in kg·m², found `{text}`"
        )));
    }
    match values[..] {
        [ixx, iyy, izz] | [ixx, iyy, izz, _] => Ok(InertiaData {
            ixx,
            iyy,
            izz,
            ixz: values.get(3).copied().unwrap_or(0.0),
            ixy: 0.0,
            iyz: 0.0,
        }),
        _ => Err(bad()),
    }
}

/// `elevator=d1,aileron=-aileron,rudder=none`: soar control = [sign] (dK | AVL name) | none.
fn parse_controls(
    text: &str,
    avl: &AvlStabilityDerivatives,
    file: &Path,
) -> Result<AvlControlMapping, Failure> {
    let available = || {
        avl.controls
            .iter()
            .enumerate()
            .map(|(i, c)| format!("d{} `{}`", i + 1, c.name))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut mapping = AvlControlMapping::default();
    for item in text.split(',').map(str::trim).filter(|s| !s.is_empty()) {
        let Some((soar_name, target)) = item.split_once('=') else {
            return Err(input(format!(
                "--controls: expected SOAR=AVL pairs such as `elevator=d1`, found `{item}`"
            )));
        };
        let slot = match soar_name.trim() {
            "elevator" => &mut mapping.elevator,
            "aileron" => &mut mapping.aileron,
            "rudder" => &mut mapping.rudder,
            other => {
                return Err(input(format!(
                    "--controls: expected elevator, aileron or rudder before `=`, found `{other}`"
                )));
            }
        };
        let target = target.trim();
        if target.eq_ignore_ascii_case("none") {
            *slot = None;
            continue;
        }
        let (sign, reference) = if let Some(rest) = target.strip_prefix('-') {
            (AvlControlSign::Negative, rest)
        } else if let Some(rest) = target.strip_prefix('+') {
            (AvlControlSign::Positive, rest)
        } else {
            (AvlControlSign::Auto, target)
        };
        let by_index = reference
            .strip_prefix('d')
            .and_then(|k| k.parse::<usize>().ok())
            .filter(|&k| k >= 1 && k <= avl.controls.len())
            .map(|k| k - 1);
        let index = by_index
            .or_else(|| avl.control_index(reference))
            .ok_or_else(|| {
                input(format!(
                    "--controls: {soar_name}={target}: {} has no control `{reference}` (it has {})",
                    file.display(),
                    if avl.controls.is_empty() {
                        "none".to_owned()
                    } else {
                        available()
                    }
                ))
            })?;
        *slot = Some(AvlControlAssignment { index, sign });
    }
    Ok(mapping)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inertia_takes_three_or_four_numbers() {
        let i = parse_inertia("8.06, 0.77,8.81").unwrap();
        assert_eq!((i.ixx, i.iyy, i.izz, i.ixz), (8.06, 0.77, 8.81, 0.0));
        assert_eq!(parse_inertia("1,2,3,0.1").unwrap().ixz, 0.1);
        assert!(
            matches!(parse_inertia("1,0,3"), Err(Failure::Input(m)) if m.contains("positive moments"))
        );
        for bad in ["1,2", "1,2,3,4,5", "a,b,c", "1,2,inf"] {
            let Err(Failure::Input(m)) = parse_inertia(bad) else {
                panic!("{bad} accepted");
            };
            assert!(
                m.starts_with("--inertia: expected IXX,IYY,IZZ[,IXZ]"),
                "{m}"
            );
        }
    }
}
