//! Assembly of the pitch-plane models (Eqs 2.1-2.19) into M q'' + C q' + K q = K0 w + C0 w' + B f.
//!
//! The matrices are built from named parameters by summing elements: every spring-damper is a
//! kinematic row r (deflection = r.q - s.w), contributing k r r^T to K and k r s^T to K0; every
//! rigid body contributes its mass and inertia; a bolted part (axle with k_a = infinite, seat with
//! k_s = infinite) is a point mass on the row of its attachment point, i.e. a constraint that
//! removes the DOF. Nothing here is a typed matrix.
//!
//! Sign conventions (ours, SI): z up; phi nose-down positive (a point a distance X ahead of a c.g.
//! moves by z - X phi, as in Eqs 2.4, 2.6, 2.7); x forward, so a point at height Y above a c.g.
//! moves by x + Y phi. The thesis's Eqs 2.15-2.18 write x + h phi for a point h *below* the c.g.,
//! i.e. their x is positive rearward; the two are the same model under x -> -x (frequencies,
//! vertical and pitch responses and |x| responses are identical).

use crate::params::RideParams;
use nalgebra::{DMatrix, DVector};

/// Model variant (Section 2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Variant {
    /// Eqs 2.1-2.4: one lumped body in bounce and pitch.
    Dof2,
    /// Eqs 2.5-2.7: body, engine and cab in bounce and pitch (the occupant z_h is the seat's).
    Dof7,
    /// Eqs 2.10-2.18: body, engine and cab in fore-aft, bounce and pitch, rear wheels z_w
    /// (a DOF only with an axle suspension); seat mass z_s and occupant z_h are the seat's.
    Dof12,
}

impl Variant {
    pub fn from_dof(n: i32) -> Result<Self, String> {
        match n {
            2 => Ok(Variant::Dof2),
            7 => Ok(Variant::Dof7),
            12 => Ok(Variant::Dof12),
            _ => Err(format!("dof = {n} is not a model variant (allowed: 2, 7 or 12)")),
        }
    }
    pub fn dof(self) -> i32 {
        match self {
            Variant::Dof2 => 2,
            Variant::Dof7 => 7,
            Variant::Dof12 => 12,
        }
    }
}

/// Generalised coordinates (thesis symbols).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Coord {
    Xb,
    Zb,
    Pb,
    Xe,
    Ze,
    Pe,
    Xc,
    Zc,
    Pc,
    Zw,
    Zs,
    Zh,
}

impl Coord {
    pub fn name(self) -> &'static str {
        match self {
            Coord::Xb => "x_b",
            Coord::Zb => "z_b",
            Coord::Pb => "phi_b",
            Coord::Xe => "x_e",
            Coord::Ze => "z_e",
            Coord::Pe => "phi_e",
            Coord::Xc => "x_c",
            Coord::Zc => "z_c",
            Coord::Pc => "phi_c",
            Coord::Zw => "z_w",
            Coord::Zs => "z_s",
            Coord::Zh => "z_h",
        }
    }
}

/// The rigid bodies a point can sit on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Body {
    Body,
    Engine,
    Cab,
}

/// Direction of a point motion or spring.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dir {
    X,
    Z,
}

/// Terrain inputs w: drum-contact elevation z_0f, rear-tire elevation z_0r, and the longitudinal
/// inputs x_0f (x_d of Eq 2.15), x_0r of the 12-DOF model.
pub const TERRAIN: [&str; 4] = ["z_0f", "z_0r", "x_0f", "x_0r"];
/// Force inputs f: vertical force of the seat on the floor at the seat point, engine moment M_0.
pub const FORCES: [&str; 2] = ["F_seat", "M_0"];

/// One spring-damper: deflection = r.q - s.w (positive in extension).
#[derive(Debug, Clone)]
pub struct Spring {
    pub name: &'static str,
    pub k: f64,
    pub c: f64,
    pub r: DVector<f64>,
    pub s: DVector<f64>,
}

/// Where a body's own c.g. sits on the body that carries its DOFs (differs from zero only for the
/// lumped 2-DOF body).
#[derive(Debug, Clone, Copy)]
struct Frame {
    x: Option<usize>,
    z: usize,
    p: usize,
    x0: f64,
    y0: f64,
    /// 7-DOF sub-body (no fore-aft DOF): its mounts, stiff fore-aft, carry it with the body, so a
    /// point at height Y above its c.g. moves fore-aft by (mount plane height on the body) phi_b
    /// + (h_m + Y) phi_sub, the rigid limit of the 12-DOF shear mounts. (phi_b index, mount plane
    /// height above the body c.g., sub-body c.g. above its mounts h_m.)
    carried: Option<(usize, f64, f64)>,
}

/// A linear second-order model with named coordinates.
#[derive(Debug, Clone)]
pub struct LinearModel {
    pub variant: Variant,
    pub coords: Vec<Coord>,
    pub m: DMatrix<f64>,
    pub c: DMatrix<f64>,
    pub k: DMatrix<f64>,
    /// n x 4, terrain displacement forcing (K0 of Eq 4.10).
    pub k0: DMatrix<f64>,
    /// n x 4, terrain rate forcing (C0 of Eq 4.10).
    pub c0: DMatrix<f64>,
    /// n x 2, generalised forces of F_seat and M_0.
    pub bf: DMatrix<f64>,
    pub springs: Vec<Spring>,
    frames: [Frame; 3],
    /// Gravity generalised force per unit g (for the static loads).
    pub gravity: DVector<f64>,
    /// Seat attachment point on the cab (X, Y relative to the cab c.g.).
    pub floor_point: (f64, f64),
}

impl LinearModel {
    pub fn n(&self) -> usize {
        self.coords.len()
    }

    pub fn index(&self, c: Coord) -> Option<usize> {
        self.coords.iter().position(|&k| k == c)
    }

    /// Row giving the displacement of a point (X, Y relative to the c.g. of `body`) in direction `dir`.
    pub fn point_row(&self, body: Body, x: f64, y: f64, dir: Dir) -> DVector<f64> {
        let f = self.frames[body as usize];
        let mut r = DVector::zeros(self.n());
        match dir {
            Dir::Z => {
                r[f.z] += 1.0;
                r[f.p] -= x + f.x0;
            }
            Dir::X => {
                if let Some(ix) = f.x {
                    r[ix] += 1.0;
                }
                match f.carried {
                    Some((pb, plane, hm)) => {
                        r[pb] += plane;
                        r[f.p] += y + hm;
                    }
                    None => r[f.p] += y + f.y0,
                }
            }
        }
        r
    }

    /// Vertical row of the operator-station floor at the seat point (the seat port).
    pub fn floor_row(&self) -> DVector<f64> {
        self.point_row(Body::Cab, self.floor_point.0, self.floor_point.1, Dir::Z)
    }

    /// Adds a coordinate with its own mass (used by the analysis library for the seat DOFs).
    pub fn add_coord(&mut self, c: Coord, mass: f64) -> usize {
        let n = self.n() + 1;
        let grow = |a: &DMatrix<f64>, cols: usize| {
            let mut b = DMatrix::zeros(n, cols);
            b.view_mut((0, 0), (n - 1, a.ncols().min(cols))).copy_from(&a.view((0, 0), (n - 1, a.ncols().min(cols))));
            b
        };
        self.m = grow(&self.m, n);
        self.c = grow(&self.c, n);
        self.k = grow(&self.k, n);
        self.k0 = grow(&self.k0, TERRAIN.len());
        self.c0 = grow(&self.c0, TERRAIN.len());
        self.bf = grow(&self.bf, FORCES.len());
        self.gravity = self.gravity.clone().insert_row(n - 1, -mass);
        for s in &mut self.springs {
            s.r = s.r.clone().insert_row(n - 1, 0.0);
        }
        self.coords.push(c);
        self.m[(n - 1, n - 1)] = mass;
        n - 1
    }

    /// Adds a point mass that moves with `row` (a bolted part: the constraint of an infinite stiffness).
    pub fn add_point_mass(&mut self, row: &DVector<f64>, mass: f64) {
        self.m += row * row.transpose() * mass;
        self.gravity -= row * mass;
    }

    /// Adds a spring-damper with deflection r.q - s.w.
    pub fn add_spring(&mut self, name: &'static str, k: f64, c: f64, r: DVector<f64>, s: DVector<f64>) {
        self.k += &r * r.transpose() * k;
        self.c += &r * r.transpose() * c;
        self.k0 += &r * s.transpose() * k;
        self.c0 += &r * s.transpose() * c;
        self.springs.push(Spring { name, k, c, r, s });
    }

    /// Static deflection under gravity (q below the unloaded configuration, for g = 9.81 m/s^2)
    /// and the static compressive force in each spring (N, positive in compression).
    pub fn static_state(&self, g: f64) -> Result<(DVector<f64>, Vec<(&'static str, f64)>), String> {
        let q = self.k.clone().lu().solve(&(&self.gravity * g)).ok_or("stiffness matrix is singular: the model has an unrestrained motion")?;
        let forces = self.springs.iter().map(|s| (s.name, -s.k * s.r.dot(&q))).collect();
        Ok((q, forces))
    }

    /// Empty model with the given coordinates (masses filled by the caller).
    fn empty(variant: Variant, coords: Vec<Coord>, frames: [Frame; 3], floor_point: (f64, f64)) -> Self {
        let n = coords.len();
        LinearModel {
            variant,
            coords,
            m: DMatrix::zeros(n, n),
            c: DMatrix::zeros(n, n),
            k: DMatrix::zeros(n, n),
            k0: DMatrix::zeros(n, TERRAIN.len()),
            c0: DMatrix::zeros(n, TERRAIN.len()),
            bf: DMatrix::zeros(n, FORCES.len()),
            springs: Vec::new(),
            frames,
            gravity: DVector::zeros(n),
            floor_point,
        }
    }

    /// Assembles the chassis (without the seat) of a variant from the parameters.
    pub fn chassis(p: &RideParams, variant: Variant) -> Result<Self, String> {
        p.validate()?;
        let floor_point = (p.l_s, -p.h_cm);
        let unit = |n: usize, i: usize| {
            let mut v = DVector::zeros(n);
            v[i] = 1.0;
            v
        };
        let terrain = |i: usize| unit(TERRAIN.len(), i);
        let none = DVector::zeros(TERRAIN.len());
        // Sub-body c.g. positions on the body frame (X forward, Y up from the body c.g.).
        let (xe, ye) = (-p.l_e, p.h_e);
        let (xc, yc) = (p.l_c, p.h_c);

        let mut m = match variant {
            Variant::Dof2 => {
                // Eqs 2.1-2.2: equivalent body m_b*, I_b*, c.g. at (X*, Y*) from the body c.g.
                // (l_t* = l_t + X*, h_b* = h_b + Y*).
                let ms = p.m_b + p.m_c + p.m_e;
                let x_star = (p.m_c * xc + p.m_e * xe) / ms;
                let y_star = (p.m_c * yc + p.m_e * ye) / ms;
                let sq = |x: f64, y: f64| (x - x_star).powi(2) + (y - y_star).powi(2);
                let i_star = p.i_b + p.m_b * sq(0.0, 0.0) + p.i_c + p.m_c * sq(xc, yc) + p.i_e + p.m_e * sq(xe, ye);
                let fr = |x0: f64, y0: f64| Frame { x: None, z: 0, p: 1, x0: x0 - x_star, y0: y0 - y_star, carried: None };
                let frames = [fr(0.0, 0.0), fr(xe, ye), fr(xc, yc)];
                let mut m = Self::empty(variant, vec![Coord::Zb, Coord::Pb], frames, floor_point);
                m.m[(0, 0)] = ms;
                m.m[(1, 1)] = i_star;
                m.gravity[0] = -ms;
                m
            }
            Variant::Dof7 | Variant::Dof12 => {
                let x12 = variant == Variant::Dof12;
                let mut coords = Vec::new();
                let mut frames = [Frame { x: None, z: 0, p: 0, x0: 0.0, y0: 0.0, carried: None }; 3];
                for (b, (cx, cz, cp)) in [(Coord::Xb, Coord::Zb, Coord::Pb), (Coord::Xe, Coord::Ze, Coord::Pe), (Coord::Xc, Coord::Zc, Coord::Pc)].into_iter().enumerate() {
                    let ix = x12.then(|| {
                        coords.push(cx);
                        coords.len() - 1
                    });
                    coords.push(cz);
                    coords.push(cp);
                    // The body pitch is coordinate 1 (z_b, phi_b first) in the 7-DOF model.
                    let carried = match b {
                        1 if !x12 => Some((1, ye - p.h_em, p.h_em)),
                        2 if !x12 => Some((1, yc - p.h_cm, p.h_cm)),
                        _ => None,
                    };
                    frames[b] = Frame { x: ix, z: coords.len() - 2, p: coords.len() - 1, x0: 0.0, y0: 0.0, carried };
                }
                let mut m = Self::empty(variant, coords, frames, floor_point);
                for (b, (mass, inertia)) in [(p.m_b, p.i_b), (p.m_e, p.i_e), (p.m_c, p.i_c)].into_iter().enumerate() {
                    let f = frames[b];
                    if let Some(ix) = f.x {
                        m.m[(ix, ix)] = mass;
                    }
                    m.m[(f.z, f.z)] = mass;
                    m.m[(f.p, f.p)] = inertia;
                    m.gravity[f.z] = -mass;
                }
                m
            }
        };
        let n = m.n();

        // Primary suspension: drum mounts (Eq 2.4 / 2.16, 2.15) and rear tires.
        let drum_z = m.point_row(Body::Body, p.l_d, -p.h_d, Dir::Z);
        m.add_spring("drum mounts z", p.k_d_z, p.c_d_z, drum_z, terrain(0));
        let axle_z = m.point_row(Body::Body, -p.l_t, -p.h_t, Dir::Z);
        match variant {
            Variant::Dof2 => m.add_spring("rear tires z", p.k_t_z, p.c_t_z, axle_z, terrain(1)),
            Variant::Dof7 => {
                // Eq 2.5 leaves the rear wheels out; they are bolted to the rear frame (Section 3.2.2),
                // so their mass m_w moves with the frame over the axle (a point mass, not a DOF).
                m.add_point_mass(&axle_z, p.m_w);
                m.add_spring("rear tires z", p.k_t_z, p.c_t_z, axle_z, terrain(1));
            }
            Variant::Dof12 => {
                // Rear wheels: x_w = x_b (Section 2.2.3); z_w is a DOF only with an axle suspension (Eq 2.14).
                let xb = m.frames[0].x.expect("12-DOF has x_b");
                m.m[(xb, xb)] += p.m_w;
                if p.axle_suspended() {
                    let iw = m.add_coord(Coord::Zw, p.m_w);
                    let n = m.n();
                    let axle_z = m.point_row(Body::Body, -p.l_t, -p.h_t, Dir::Z);
                    m.add_spring("axle suspension z", p.k_a_z, p.c_a_z, axle_z - unit(n, iw), none.clone());
                    m.add_spring("rear tires z", p.k_t_z, p.c_t_z, unit(n, iw), terrain(1));
                } else {
                    m.add_point_mass(&axle_z, p.m_w);
                    m.add_spring("rear tires z", p.k_t_z, p.c_t_z, axle_z, terrain(1));
                }
                let drum_x = m.point_row(Body::Body, p.l_d, -p.h_d, Dir::X);
                m.add_spring("drum mounts x", p.k_d_x, p.c_d_x, drum_x, terrain(2));
                let tire_x = m.point_row(Body::Body, -p.l_t, -p.h_t, Dir::X);
                m.add_spring("rear tires x", p.k_t_x, p.c_t_x, tire_x, terrain(3));
            }
        }
        let _ = n;

        // Engine and cab mounts (Eqs 2.6, 2.7, 2.17, 2.18): mount at (X, -h_m) on the sub-body,
        // the same material point on the body frame at (X_sub + X, Y_sub - h_m).
        if variant != Variant::Dof2 {
            let mounts: [(Body, f64, f64, f64, [(&'static str, &'static str); 2], [(f64, f64); 2], [(f64, f64); 2]); 2] = [
                (Body::Engine, xe, ye, p.h_em, [("engine front z", "engine front x"), ("engine rear z", "engine rear x")], [(p.l_ef, p.k_ef_z), (-p.l_er, p.k_er_z)], [(p.c_ef_z, p.k_ef_x), (p.c_er_z, p.k_er_x)]),
                (Body::Cab, xc, yc, p.h_cm, [("cab front z", "cab front x"), ("cab rear z", "cab rear x")], [(p.l_cf, p.k_cf_z), (-p.l_cr, p.k_cr_z)], [(p.c_cf_z, p.k_cf_x), (p.c_cr_z, p.k_cr_x)]),
            ];
            let cx = [[p.c_ef_x, p.c_er_x], [p.c_cf_x, p.c_cr_x]];
            for (bi, (sub, x0, y0, hm, names, zk, ck)) in mounts.into_iter().enumerate() {
                for j in 0..2 {
                    let (xm, kz) = zk[j];
                    let (cz, kx) = ck[j];
                    let rz = m.point_row(sub, xm, -hm, Dir::Z) - m.point_row(Body::Body, x0 + xm, y0 - hm, Dir::Z);
                    m.add_spring(names[j].0, kz, cz, rz, none.clone());
                    if variant == Variant::Dof12 {
                        let rx = m.point_row(sub, xm, -hm, Dir::X) - m.point_row(Body::Body, x0 + xm, y0 - hm, Dir::X);
                        m.add_spring(names[j].1, kx, cx[bi][j], rx, none.clone());
                    }
                }
            }
        }

        // Force inputs: the seat force acts up on the floor at the seat point; M_0 on the engine
        // pitch (Eq 2.12; on the lumped body in the 2-DOF model).
        let floor = m.floor_row();
        m.bf.set_column(0, &floor);
        let pe = m.frames[Body::Engine as usize].p;
        m.bf[(pe, 1)] = 1.0;
        Ok(m)
    }
}
