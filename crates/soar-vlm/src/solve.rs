//! Forces, moments and their exact derivatives at a flight condition.

use nalgebra::{DVector, Vector3, Vector6};

use crate::lattice::Lattice;

type V3 = Vector3<f64>;

/// The flight condition of a solution: angles and body-axis nondimensional rates (AVL's
/// p̂ = pb/2V, q̂ = qc/2V, r̂ = rb/2V with b, c the reference span and chord). Controls are
/// undeflected; their derivatives are taken there.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlightCondition {
    /// Angle of attack α (rad).
    pub alpha_rad: f64,
    /// Sideslip β (rad), positive with the air coming from the right (v = V sin β).
    pub beta_rad: f64,
    /// p̂ = p b/2V, body axes.
    pub roll_rate: f64,
    /// q̂ = q c/2V, body axes.
    pub pitch_rate: f64,
    /// r̂ = r b/2V, body axes.
    pub yaw_rate: f64,
}

/// Force and moment coefficients in body axes (x forward, y right, z down) about the
/// reference point: forces over q S, moments over q S b (roll, yaw) and q S c (pitch).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyCoefficients {
    /// Axial force, forward.
    pub cx: f64,
    /// Side force, right.
    pub cy: f64,
    /// Normal force, down.
    pub cz: f64,
    /// Rolling moment, right wing down.
    pub cl: f64,
    /// Pitching moment, nose up.
    pub cm: f64,
    /// Yawing moment, nose right.
    pub cn: f64,
}

/// Coefficients in stability axes (body axes turned by α about y; AVL's standard stability
/// axes): lift and drag normal and along the freestream projected on the x–z plane, the side
/// force along body y, roll and yaw moments about the stability x and z axes (AVL's Cl', Cn').
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StabilityCoefficients {
    /// Lift CL.
    pub lift: f64,
    /// Drag CD (near field: the bound-leg forces).
    pub drag: f64,
    /// Side force CY.
    pub side: f64,
    /// Rolling moment Cl' about stability x.
    pub roll: f64,
    /// Pitching moment Cm.
    pub pitch: f64,
    /// Yawing moment Cn' about stability z.
    pub yaw: f64,
}

/// Derivatives of a coefficient set: per radian of α and β, per unit nondimensional rate, per
/// unit control variable (radian of control times its gain).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Derivatives<C> {
    /// ∂/∂α.
    pub alpha: C,
    /// ∂/∂β.
    pub beta: C,
    /// ∂/∂p̂ (body axes; stability-axis p̂' for the stability set).
    pub roll_rate: C,
    /// ∂/∂q̂.
    pub pitch_rate: C,
    /// ∂/∂r̂ (body axes; stability-axis r̂' for the stability set).
    pub yaw_rate: C,
    /// ∂/∂δ for each control, named as in the geometry.
    pub controls: Vec<(String, C)>,
}

/// Trefftz-plane (far-field) results: the wake of trailing legs seen in the plane x = const
/// far behind.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Trefftz {
    /// Lift coefficient from the wake circulation, ρV Σ Γ Δy.
    pub lift: f64,
    /// Side-force coefficient from the wake circulation.
    pub side: f64,
    /// Induced drag coefficient CDi.
    pub induced_drag: f64,
    /// Span efficiency e = (CL² + CY²)/(π A CDi), A = b²/S of the reference.
    pub span_efficiency: f64,
}

/// A solved flight condition.
#[derive(Debug, Clone, PartialEq)]
pub struct Solution {
    /// The condition solved.
    pub condition: FlightCondition,
    /// Body-axis totals.
    pub body: BodyCoefficients,
    /// Stability-axis totals.
    pub stability: StabilityCoefficients,
    /// Far-field results.
    pub trefftz: Trefftz,
    /// Body-axis derivatives, body rates held fixed.
    pub body_derivatives: Derivatives<BodyCoefficients>,
    /// Stability-axis derivatives with respect to stability-axis rates (AVL's `ST` table:
    /// the α column holds the stability-axis rates fixed and includes the turning of the axes).
    pub stability_derivatives: Derivatives<StabilityCoefficients>,
}

impl Solution {
    /// Neutral point x (geometry axes, m): x_ref − c·Cm_α/CL_α.
    pub fn neutral_point_x_m(&self, reference_chord_m: f64, reference_x_m: f64) -> f64 {
        let d = &self.stability_derivatives.alpha;
        reference_x_m - reference_chord_m * d.pitch / d.lift
    }
}

fn to_body(v: &Vector6<f64>) -> BodyCoefficients {
    BodyCoefficients {
        cx: v[0],
        cy: v[1],
        cz: v[2],
        cl: v[3],
        cm: v[4],
        cn: v[5],
    }
}

/// Stability-axis components of body-axis coefficients at α (c = cos α, s = sin α):
/// CL = s·CX − c·CZ, CD = −(c·CX + s·CZ), Cl' = c·Cl + s·Cn, Cn' = −s·Cl + c·Cn.
fn rotate(b: &BodyCoefficients, s: f64, c: f64) -> StabilityCoefficients {
    StabilityCoefficients {
        lift: s * b.cx - c * b.cz,
        drag: -(c * b.cx + s * b.cz),
        side: b.cy,
        roll: c * b.cl + s * b.cn,
        pitch: b.cm,
        yaw: -s * b.cl + c * b.cn,
    }
}

impl StabilityCoefficients {
    fn combine(a: f64, x: &Self, b: f64, y: &Self) -> Self {
        StabilityCoefficients {
            lift: a * x.lift + b * y.lift,
            drag: a * x.drag + b * y.drag,
            side: a * x.side + b * y.side,
            roll: a * x.roll + b * y.roll,
            pitch: a * x.pitch + b * y.pitch,
            yaw: a * x.yaw + b * y.yaw,
        }
    }
}

/// One input direction: the change of the six unit inputs (freestream, rotation; geometry
/// axes) per unit of the variable.
type Direction = [f64; 6];

impl Lattice {
    /// Forces, moments, far-field drag and every derivative at `condition` (V = 1, ρ = 1:
    /// coefficients do not depend on them).
    pub fn solve(&self, condition: &FlightCondition) -> Solution {
        let r = &self.reference;
        let (sa, ca) = condition.alpha_rad.sin_cos();
        let (sb, cb) = condition.beta_rad.sin_cos();
        // Freestream (air relative to the aircraft) in geometry axes (x aft, y right, z up)
        // and the body rotation rates turned into geometry axes (−p, q, −r).
        let u: Direction = [
            ca * cb,
            -sb,
            sa * cb,
            -2.0 * condition.roll_rate / r.span_m,
            2.0 * condition.pitch_rate / r.chord_m,
            -2.0 * condition.yaw_rate / r.span_m,
        ];
        let (gamma, w) = self.state(&u);
        let total = self.loads(&gamma, &w);
        let directions: [Direction; 5] = [
            [-sa * cb, 0.0, ca * cb, 0.0, 0.0, 0.0],
            [-ca * sb, -cb, -sa * sb, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, -2.0 / r.span_m, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 2.0 / r.chord_m, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, -2.0 / r.span_m],
        ];
        let d: Vec<Vector6<f64>> = directions
            .iter()
            .map(|du| {
                // Γ and W are linear in the inputs, so the state of du is ∂Γ/∂x, ∂W/∂x.
                let (dg, dw) = self.state(du);
                self.dloads(&gamma, &w, &dg, &dw)
            })
            .collect();
        let controls: Vec<(String, Vector6<f64>)> = self
            .controls
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let (dg, dw) = self.control_state(k, &u);
                (name.clone(), self.dloads(&gamma, &w, &dg, &dw))
            })
            .collect();
        let body = to_body(&total);
        let body_derivatives = Derivatives {
            alpha: to_body(&d[0]),
            beta: to_body(&d[1]),
            roll_rate: to_body(&d[2]),
            pitch_rate: to_body(&d[3]),
            yaw_rate: to_body(&d[4]),
            controls: controls
                .iter()
                .map(|(n, v)| (n.clone(), to_body(v)))
                .collect(),
        };
        let stability = rotate(&body, sa, ca);
        let stability_derivatives =
            stability_derivatives(&body_derivatives, &stability, condition, sa, ca);
        let trefftz = self.trefftz(&gamma);
        Solution {
            condition: *condition,
            body,
            stability,
            trefftz,
            body_derivatives,
            stability_derivatives,
        }
    }

    /// Circulations Γ = Σ G_a u_a and the velocities at the force segments' midpoints
    /// W_i = V∞ − Ω × (m_i − r_ref) + Σ_j B_ij Γ_j for the input `u`.
    fn state(&self, u: &Direction) -> (DVector<f64>, Vec<V3>) {
        let uv = Vector6::from_column_slice(u);
        let gamma = &self.unit_gamma * uv;
        let ind = [
            &self.unit_induced[0] * uv,
            &self.unit_induced[1] * uv,
            &self.unit_induced[2] * uv,
        ];
        let v = V3::new(u[0], u[1], u[2]);
        let om = V3::new(u[3], u[4], u[5]);
        let r = V3::from(self.reference.point_m);
        let w = self
            .points
            .iter()
            .enumerate()
            .map(|(i, mid)| v - om.cross(&(mid - r)) + V3::new(ind[0][i], ind[1][i], ind[2][i]))
            .collect();
        (gamma, w)
    }

    /// ∂Γ/∂δ_k and ∂W/∂δ_k at the input `u`: the normals behind the hinge turn by ∂n/∂δ, so
    /// the right-hand side is −(V∞ − Ω × (cp − r))·∂n/∂δ (AVL's linearised deflection).
    fn control_state(&self, k: usize, u: &Direction) -> (DVector<f64>, Vec<V3>) {
        let v = V3::new(u[0], u[1], u[2]);
        let om = V3::new(u[3], u[4], u[5]);
        let r = V3::from(self.reference.point_m);
        let rhs = DVector::from_iterator(
            self.panels.len(),
            self.panels.iter().map(|p| match p.control {
                Some((j, dn)) if j == k => -(v - om.cross(&(p.cp - r))).dot(&dn),
                _ => 0.0,
            }),
        );
        let dg = self.lu.solve(&rhs).unwrap_or(rhs);
        let ind = [
            &self.bound_influence[0] * &dg,
            &self.bound_influence[1] * &dg,
            &self.bound_influence[2] * &dg,
        ];
        let dw = (0..self.points.len())
            .map(|i| V3::new(ind[0][i], ind[1][i], ind[2][i]))
            .collect();
        (dg, dw)
    }

    /// Body-axis coefficients (CX, CY, CZ, Cl, Cm, Cn) of the Kutta–Joukowski forces
    /// F = ρ Γ_k W × l on each panel's bound leg and trailing legs over the surface, moments
    /// about the reference point.
    fn loads(&self, gamma: &DVector<f64>, w: &[V3]) -> Vector6<f64> {
        let mut f = V3::zeros();
        let mut m = V3::zeros();
        let r = V3::from(self.reference.point_m);
        for (k, p) in self.panels.iter().enumerate() {
            for ((mid, l), i) in p.segments.iter().zip(self.segment_point[k]) {
                let fk = gamma[k] * w[i].cross(l);
                f += fk;
                m += (mid - r).cross(&fk);
            }
        }
        self.coefficients(&f, &m)
    }

    /// The exact derivative of [`Self::loads`]: ∂F_k = ∂Γ_k W_k × l_k + Γ_k ∂W_k × l_k.
    fn dloads(&self, gamma: &DVector<f64>, w: &[V3], dg: &DVector<f64>, dw: &[V3]) -> Vector6<f64> {
        let mut f = V3::zeros();
        let mut m = V3::zeros();
        let r = V3::from(self.reference.point_m);
        for (k, p) in self.panels.iter().enumerate() {
            for ((mid, l), i) in p.segments.iter().zip(self.segment_point[k]) {
                let fk = dg[k] * w[i].cross(l) + gamma[k] * dw[i].cross(l);
                f += fk;
                m += (mid - r).cross(&fk);
            }
        }
        self.coefficients(&f, &m)
    }

    /// Geometry-axis force and moment (ρ = V = 1) to body-axis coefficients: x and z change
    /// sign, forces over S/2, moments over S b/2 or S c/2.
    fn coefficients(&self, f: &V3, m: &V3) -> Vector6<f64> {
        let r = &self.reference;
        let q = 0.5 * r.area_m2;
        Vector6::new(
            -f.x / q,
            f.y / q,
            -f.z / q,
            -m.x / (q * r.span_m),
            m.y / (q * r.chord_m),
            -m.z / (q * r.span_m),
        )
    }

    /// Far field: strip circulations Γ_s shed as 2D vortex pairs at the strip edges; the
    /// Trefftz-plane velocity v_T at each strip centre; D = ρ/2 Σ Γ_s (v_T × l_s)·x̂ (half the
    /// far-wake velocity acts at the lifting line), L = ρ V Σ Γ_s l_y, Y = −ρ V Σ Γ_s l_z.
    fn trefftz(&self, gamma: &DVector<f64>) -> Trefftz {
        let r = &self.reference;
        let gs = DVector::from_iterator(
            self.strips.len(),
            self.strips
                .iter()
                .map(|s| gamma.rows_range(s.panels.clone()).sum()),
        );
        let vy = &self.trefftz[0] * &gs;
        let vz = &self.trefftz[1] * &gs;
        let (mut d, mut l, mut y) = (0.0, 0.0, 0.0);
        for (i, s) in self.strips.iter().enumerate() {
            let ly = s.b.y - s.a.y;
            let lz = s.b.z - s.a.z;
            d += 0.5 * gs[i] * (vy[i] * lz - vz[i] * ly);
            l += gs[i] * ly;
            y -= gs[i] * lz;
        }
        let q = 0.5 * r.area_m2;
        let (cd, cl, cy) = (d / q, l / q, y / q);
        let aspect = r.span_m * r.span_m / r.area_m2;
        Trefftz {
            lift: cl,
            side: cy,
            induced_drag: cd,
            span_efficiency: (cl * cl + cy * cy) / (std::f64::consts::PI * aspect * cd),
        }
    }
}

/// Stability-axis derivatives from the body-axis ones (crate docs): the α column adds the
/// turning of the axes and holds the stability-axis rates fixed; the rate columns are per
/// stability-axis rate p̂' = c·p̂ + s·r̂, r̂' = −s·p̂ + c·r̂.
fn stability_derivatives(
    body: &Derivatives<BodyCoefficients>,
    total: &StabilityCoefficients,
    condition: &FlightCondition,
    s: f64,
    c: f64,
) -> Derivatives<StabilityCoefficients> {
    let rot = |b: &BodyCoefficients| rotate(b, s, c);
    let (p, r) = (rot(&body.roll_rate), rot(&body.yaw_rate));
    // ∂/∂p̂' = c ∂/∂p̂ + s ∂/∂r̂,  ∂/∂r̂' = −s ∂/∂p̂ + c ∂/∂r̂.
    let roll_rate = StabilityCoefficients::combine(c, &p, s, &r);
    let yaw_rate = StabilityCoefficients::combine(-s, &p, c, &r);
    // α with body rates fixed, plus the turning of the stability axes:
    // ∂CL/∂α += −CD, ∂CD/∂α += CL, ∂Cl'/∂α += Cn', ∂Cn'/∂α += −Cl'.
    let mut alpha = rot(&body.alpha);
    alpha.lift -= total.drag;
    alpha.drag += total.lift;
    alpha.roll += total.yaw;
    alpha.yaw -= total.roll;
    // Holding p̂', r̂' fixed while α turns the axes moves the body rates:
    // ∂p̂/∂α = −r̂, ∂r̂/∂α = p̂.
    let alpha = StabilityCoefficients::combine(
        1.0,
        &StabilityCoefficients::combine(1.0, &alpha, -condition.yaw_rate, &p),
        condition.roll_rate,
        &r,
    );
    Derivatives {
        alpha,
        beta: rot(&body.beta),
        roll_rate,
        pitch_rate: rot(&body.pitch_rate),
        yaw_rate,
        controls: body
            .controls
            .iter()
            .map(|(n, b)| (n.clone(), rot(b)))
            .collect(),
    }
}
