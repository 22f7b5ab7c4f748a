//! A geometry means one thing: a wing listed tip first, drawn on the left of its mirror plane,
//! or a fin listed top to bottom gives the lattice of the same surface in the documented order
//! (docs/vlm.md, "Orientation"); a mirrored surface across or in its mirror plane, sections out
//! of span order, a panel count past the limit and a chord out of all proportion are refused,
//! naming the field.

use soar_vlm::{
    Camber, Configuration, ControlSurface, FlightCondition, Lattice, MAX_PANELS, Reference,
    Section, Solution, Spacing, Surface, VlmError, WARN_PANELS,
};

fn section(le: [f64; 3], chord: f64, twist: f64, control: Option<ControlSurface>) -> Section {
    Section {
        leading_edge_m: le,
        chord_m: chord,
        twist_rad: twist,
        camber: Camber::Naca4("2412".into()),
        control,
    }
}

fn control(name: &str, symmetric: bool) -> Option<ControlSurface> {
    Some(ControlSurface {
        name: name.into(),
        hinge_chord_fraction: 0.75,
        gain: 1.0,
        symmetric,
    })
}

fn surface(name: &str, sections: Vec<Section>, mirror: bool) -> Surface {
    Surface {
        name: name.into(),
        sections,
        spanwise_panels: 12,
        spanwise_spacing: Spacing::Cosine,
        chordwise_panels: 4,
        chordwise_spacing: Spacing::Cosine,
        mirror,
    }
}

/// A right wing, root to tip: twist 0.04 to 0.01 rad, dihedral, a flap inboard and an aileron
/// outboard (two controls on one surface keep their order).
fn right_wing() -> Vec<Section> {
    vec![
        section([0.0, 0.0, 0.0], 0.4, 0.04, control("flap", true)),
        section([0.02, 0.8, 0.04], 0.35, 0.03, control("aileron", false)),
        section([0.08, 1.6, 0.1], 0.2, 0.01, None),
    ]
}

/// The same wing listed tip first: each control on the section that begins its interval in
/// this order, its gain negated (the hinge line runs the other way).
fn tip_first() -> Vec<Section> {
    let mut s = right_wing();
    let controls: Vec<_> = s.iter().map(|x| x.control.clone()).collect();
    s.reverse();
    for (k, sec) in s.iter_mut().enumerate() {
        sec.control = if k == 0 {
            None
        } else {
            controls[2 - k].clone().map(|mut c| {
                c.gain = -c.gain;
                c
            })
        };
    }
    // Interval 0 (tip to middle) carries the aileron, interval 1 the flap.
    s[0].control = controls[1].clone().map(|mut c| {
        c.gain = -c.gain;
        c
    });
    s[1].control = controls[0].clone().map(|mut c| {
        c.gain = -c.gain;
        c
    });
    s[2].control = None;
    s
}

/// The right wing's mirror image (y → −y), root to tip: symmetric controls' gains negated so
/// that each deflects the panels as the right wing's do.
fn left_wing() -> Vec<Section> {
    let mut s = right_wing();
    for sec in &mut s {
        sec.leading_edge_m[1] = -sec.leading_edge_m[1];
        if let Some(c) = sec.control.as_mut().filter(|c| c.symmetric) {
            c.gain = -c.gain;
        }
    }
    s
}

fn fin(top_first: bool) -> Surface {
    let mut s = vec![
        section([1.0, 0.0, 0.0], 0.3, 0.02, control("rudder", true)),
        section([1.1, 0.0, 0.35], 0.2, 0.0, None),
    ];
    if top_first {
        s.reverse();
        s[0].control = control("rudder", true).map(|mut c| {
            c.gain = -1.0;
            c
        });
        s[1].control = None;
    }
    Surface {
        spanwise_panels: 6,
        ..surface("fin", s, false)
    }
}

fn reference() -> Reference {
    Reference {
        area_m2: 1.0,
        chord_m: 0.33,
        span_m: 3.2,
        point_m: [0.1, 0.0, 0.0],
    }
}

fn config(surfaces: Vec<Surface>) -> Configuration {
    Configuration {
        surfaces,
        reference: reference(),
    }
}

fn solve(surfaces: Vec<Surface>) -> Solution {
    Lattice::new(&config(surfaces))
        .expect("valid")
        .solve(&FlightCondition {
            alpha_rad: 0.05,
            beta_rad: 0.04,
            roll_rate: 0.01,
            ..Default::default()
        })
}

/// Every coefficient and derivative of a solution, controls by name.
fn numbers(s: &Solution) -> Vec<(String, f64)> {
    let b = |c: &soar_vlm::BodyCoefficients| [c.cx, c.cy, c.cz, c.cl, c.cm, c.cn];
    let d = &s.body_derivatives;
    let mut out: Vec<(String, f64)> = Vec::new();
    let mut push = |name: &str, c: &soar_vlm::BodyCoefficients| {
        for (k, v) in b(c).iter().enumerate() {
            out.push((format!("{name}[{k}]"), *v));
        }
    };
    push("body", &s.body);
    push("alpha", &d.alpha);
    push("beta", &d.beta);
    push("roll_rate", &d.roll_rate);
    push("pitch_rate", &d.pitch_rate);
    push("yaw_rate", &d.yaw_rate);
    let mut controls = d.controls.clone();
    controls.sort_by(|a, b| a.0.cmp(&b.0));
    for (name, c) in &controls {
        push(name, c);
    }
    out.push(("e".into(), s.trefftz.span_efficiency));
    out
}

fn assert_same(a: &Solution, b: &Solution) {
    let (x, y) = (numbers(a), numbers(b));
    assert_eq!(x.len(), y.len());
    for ((n, u), (_, v)) in x.iter().zip(&y) {
        assert!(
            (u - v).abs() < 1e-9 * (1.0 + u.abs()),
            "{n}: {u} against {v}"
        );
    }
}

#[test]
fn a_wing_listed_tip_first_is_the_same_wing() {
    let root_first = solve(vec![surface("wing", right_wing(), true)]);
    let tip = solve(vec![surface("wing", tip_first(), true)]);
    // Positive twist and 2412 camber lift: CL at α 0.05 well above zero, in both orders.
    assert!(
        root_first.stability.lift > 0.3,
        "{}",
        root_first.stability.lift
    );
    assert_same(&root_first, &tip);
    // The controls keep the file's order of first appearance.
    let names: Vec<&str> = tip
        .body_derivatives
        .controls
        .iter()
        .map(|c| c.0.as_str())
        .collect();
    assert_eq!(names, ["aileron", "flap"]);
}

#[test]
fn a_wing_drawn_on_the_left_and_mirrored_is_the_same_wing() {
    let right = solve(vec![surface("wing", right_wing(), true)]);
    let left = solve(vec![surface("wing", left_wing(), true)]);
    assert_same(&right, &left);
    // And drawn on the left tip first.
    let mut s = left_wing();
    s.reverse();
    let mut c: Vec<_> = left_wing().into_iter().map(|x| x.control).collect();
    c.reverse();
    // Tip first: interval 0 (tip to middle) has the aileron, interval 1 the flap, negated.
    for (k, sec) in s.iter_mut().enumerate() {
        sec.control = c.get(k + 1).cloned().flatten().map(|mut x| {
            x.gain = -x.gain;
            x
        });
    }
    assert_same(&right, &solve(vec![surface("wing", s, true)]));
}

#[test]
fn a_full_wing_listed_right_to_left_is_the_same_wing() {
    let full = |reverse: bool| {
        let mut s = vec![
            section([0.1, -1.6, 0.0], 0.2, 0.02, None),
            section([0.0, 0.0, 0.0], 0.4, 0.04, None),
            section([0.1, 1.6, 0.0], 0.2, 0.02, None),
        ];
        if reverse {
            s.reverse();
        }
        Surface {
            spanwise_panels: 24,
            ..surface("wing", s, false)
        }
    };
    let a = solve(vec![full(false)]);
    assert!(a.stability.lift > 0.3);
    assert_same(&a, &solve(vec![full(true)]));
}

#[test]
fn a_fin_listed_top_to_bottom_is_the_same_fin() {
    let wing = || surface("wing", right_wing(), true);
    let up = solve(vec![wing(), fin(false)]);
    let down = solve(vec![wing(), fin(true)]);
    assert_same(&up, &down);
    // The fin's twist and camber make side force at β: it is not zero in either order.
    assert!(up.body.cy.abs() > 1e-3);
}

#[test]
fn oriented_reports_what_it_changed() {
    let (s, changes) = surface("wing", tip_first(), true).oriented();
    assert_eq!(changes.len(), 1, "{changes:?}");
    assert!(changes[0].contains("reverse order"));
    assert_eq!(s.sections[0].leading_edge_m, [0.0, 0.0, 0.0]);
    assert!(s.sections[2].control.is_none());
    let (_, changes) = surface("wing", left_wing(), true).oriented();
    assert!(changes[0].contains("mirror image"), "{changes:?}");
    assert!(surface("wing", right_wing(), true).oriented().1.is_empty());
}

fn refused(surfaces: Vec<Surface>) -> String {
    match Lattice::new(&config(surfaces)) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_mirrored_surface_across_its_mirror_plane_is_refused() {
    let mut s = right_wing();
    s[0].leading_edge_m[1] = -0.5;
    let message = refused(vec![surface("wing", s, true)]);
    assert!(
        message.contains("surfaces[0].mirror") && message.contains("'wing'"),
        "{message}"
    );
    // The same surface, not mirrored, is a wing.
    let mut s = right_wing();
    s[0].leading_edge_m[1] = -0.5;
    assert!(Lattice::new(&config(vec![surface("wing", s, false)])).is_ok());
}

#[test]
fn a_mirrored_surface_in_its_mirror_plane_is_refused() {
    let mut f = fin(false);
    f.mirror = true;
    let message = refused(vec![surface("wing", right_wing(), true), f]);
    assert!(
        message.contains("surfaces[1].mirror") && message.contains("'fin'"),
        "{message}"
    );
}

#[test]
fn sections_out_of_span_order_are_refused() {
    let mut s = right_wing();
    s.swap(1, 2);
    s[2].control = None;
    s[1].control = control("aileron", false);
    let message = refused(vec![surface("wing", s, true)]);
    assert!(
        message.contains("surfaces[0].sections[2].leading_edge_m")
            && message.contains("span order"),
        "{message}"
    );
    // A first and last section at one (y, z).
    let s = vec![
        section([0.0, 0.0, 0.0], 0.4, 0.0, None),
        section([0.0, 1.0, 0.0], 0.4, 0.0, None),
        section([0.5, 0.0, 0.0], 0.4, 0.0, None),
    ];
    let message = refused(vec![surface("wing", s, false)]);
    assert!(message.contains("surfaces[0].sections"), "{message}");
}

#[test]
fn panel_counts_past_the_limit_are_refused_without_overflow() {
    let mut s = surface("wing", right_wing(), true);
    s.spanwise_panels = MAX_PANELS / 8 + 1;
    let message = refused(vec![s.clone()]);
    assert!(
        message.contains("surfaces:") && message.contains(&format!("at most {MAX_PANELS}")),
        "{message}"
    );
    // A count whose product overflows a usize is refused, not wrapped.
    s.spanwise_panels = usize::MAX / 2;
    s.chordwise_panels = 4;
    let message = refused(vec![s.clone(), s]);
    assert!(
        message.contains(&format!("at most {MAX_PANELS}")),
        "{message}"
    );
}

#[test]
fn a_panel_count_near_the_limit_warns() {
    let with = |spanwise: usize| {
        let mut s = surface("wing", right_wing(), true);
        s.spanwise_panels = spanwise;
        s.chordwise_panels = 1;
        config(vec![s])
    };
    const { assert!(WARN_PANELS < MAX_PANELS) };
    assert_eq!(with(WARN_PANELS / 2 - 1).panel_warning(), None);
    let warning = with(WARN_PANELS / 2).panel_warning().expect("a warning");
    assert!(warning.contains(&WARN_PANELS.to_string()), "{warning}");
    assert_eq!(with(WARN_PANELS / 2).panel_count(), WARN_PANELS);
}

#[test]
fn a_singular_lattice_from_a_huge_chord_names_the_chord() {
    let mut s = right_wing();
    s[0].chord_m = 1e9;
    match Lattice::new(&config(vec![surface("wing", s, true)])) {
        Err(VlmError::Field { field, .. }) => {
            assert_eq!(field, "surfaces[0].sections[0].chord_m");
        }
        Err(e) => panic!("{e}"),
        // A lattice that factorises must still give finite numbers.
        Ok(l) => {
            let sol = l.solve(&FlightCondition::default());
            assert!(sol.stability.lift.is_finite());
        }
    }
}

/// Coordinates whose products overflow (a spanwise share of 8 × 1e308) once hung the panel
/// sharing in a loop of 2^64 decrements: they are refused, naming the field.
#[test]
fn huge_coordinates_are_refused_naming_the_field() {
    let mut s = right_wing();
    s[2].leading_edge_m[1] = 1e308;
    let message = refused(vec![surface("wing", s, true)]);
    assert!(
        message.contains("surfaces[0].sections[2].leading_edge_m[1]"),
        "{message}"
    );
    let mut s = right_wing();
    s[1].chord_m = 1e300;
    let message = refused(vec![surface("wing", s, true)]);
    assert!(
        message.contains("surfaces[0].sections[1].chord_m"),
        "{message}"
    );
    // The largest accepted coordinates still build (or refuse) a lattice, in finite time.
    let mut s = right_wing();
    s[2].leading_edge_m[1] = soar_vlm::MAX_LENGTH_M;
    let _ = Lattice::new(&config(vec![surface("wing", s, true)]));
}
