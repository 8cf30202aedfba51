//! Mechanism parameters: Table 1 of the paper in SI units, validated once at construction,
//! and the standard inertial parameter vector π that identification estimates.

use crate::error::Error;

macro_rules! params {
    ($( $(#[$doc:meta])* $name:ident ),* $(,)?) => {
        /// Raw, unvalidated parameters (SI units: m, kg, kg·m², m/s²). Turn them into
        /// [`Params`] with [`Params::new`]. `Default` is Table 1 with slender-rod inertias.
        #[allow(non_snake_case)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct RawParams {
            $( $(#[$doc])* pub $name: f64, )*
        }

        /// Validated, immutable physical parameters. Read them with the accessor of the same
        /// name. What the algorithms precompute from them lives with the algorithms (see
        /// [`crate::dynamics::Coefficients`]), but for the few products of lengths that the
        /// kinematics reads at every sample ([`Params::a2_sq`], [`Params::dl`],
        /// [`Params::a5_sq`], [`Params::inv_a2_sq`]), computed once here.
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            raw: RawParams,
            derived: Derived,
        }

        #[allow(non_snake_case)]
        impl Params {
            $(
                $(#[$doc])*
                #[inline(always)]
                pub fn $name(&self) -> f64 { self.raw.$name }
            )*
        }

        impl RawParams {
            /// Every field with its name, in declaration order.
            pub fn fields(&self) -> [(&'static str, f64); [$(stringify!($name)),*].len()] {
                [$((stringify!($name), self.$name)),*]
            }

            /// Sets the field called `name`; `false` if there is no such field.
            pub fn set(&mut self, name: &str, value: f64) -> bool {
                match name {
                    $(stringify!($name) => { self.$name = value; true })*
                    _ => false,
                }
            }

            /// The field called `name`, if there is one.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $(stringify!($name) => Some(self.$name),)*
                    _ => None,
                }
            }
        }

        /// Names of all parameter fields, in declaration order.
        pub const FIELD_NAMES: &[&str] = &[$(stringify!($name)),*];
    };
}

params! {
    /// Half distance between the base revolute joints A and B (m).
    L,
    /// Half distance between the platform spherical joints E and F (m).
    l,
    /// Length of the proximal bars AC and BD (m).
    a1,
    /// Length of the distal bars CE and DF (m).
    a2,
    /// Table 1 length a4 (m); enters no equation.
    a4,
    /// Length of the parallelogram bars (m).
    a5,
    /// Table 1 length a6 (m); enters no equation.
    a6,
    /// Mass of each proximal bar (kg).
    m1,
    /// Mass of each distal bar (kg).
    m2,
    /// Mass of the platform (kg).
    m3,
    /// Mass of the first slider H of the central limb (kg).
    m4,
    /// Total mass of the parallelogram bars (kg) (docs/conventions.md; eq. 4's 2·m5 is a misprint, docs/errata.md 1b).
    m5,
    /// Mass of the body I of the central limb (kg).
    m6,
    /// Load mass carried by the platform (kg); may be zero.
    M,
    /// Gravity along +x3 (x3 points down) (m/s²).
    g,
    /// Moment of inertia of each proximal bar about its centre, axis ∥ x1 (kg·m²) (distributed model).
    I_AC,
    /// Transverse moment of each distal bar about its centre (kg·m²) (distributed model).
    I_CE,
    /// Sum over the parallelogram bars of their moments about their centres, axis ∥ x1 (kg·m²).
    I_par,
    /// Viscous friction of actuator 1 (N·s/m) (zero by default, as in the paper).
    fv1,
    /// Viscous friction of actuator 2 (N·m·s/rad).
    fv2,
    /// Viscous friction of actuator 3 (N·m·s/rad).
    fv3,
    /// Coulomb friction of actuator 1 (N).
    fc1,
    /// Coulomb friction of actuator 2 (N·m).
    fc2,
    /// Coulomb friction of actuator 3 (N·m).
    fc3,
    /// Velocity scale of the smooth Coulomb law fc·tanh(q̇/v_eps) [m/s or rad/s];
    /// 0 means the exact law fc·sign(q̇) (sign(0) = 0).
    v_eps,
}

impl Default for RawParams {
    fn default() -> Self {
        let (a1, a2, a5, m1, m2, m5) = (0.2, 0.3, 0.25, 0.2, 0.3, 0.5);
        RawParams {
            L: 0.2,
            l: 0.1,
            a1,
            a2,
            a4: 0.1,
            a5,
            a6: 0.1,
            m1,
            m2,
            m3: 0.45,
            m4: 0.1,
            m5,
            m6: 0.1,
            M: 0.0,
            g: 9.81,
            I_AC: rod_inertia(m1, a1),
            I_CE: rod_inertia(m2, a2),
            I_par: rod_inertia(m5, a5),
            fv1: 0.0,
            fv2: 0.0,
            fv3: 0.0,
            fc1: 0.0,
            fc2: 0.0,
            fc3: 0.0,
            v_eps: 0.0,
        }
    }
}

/// Moment of inertia of a uniform slender rod of mass `m` and length `a` about its centre,
/// m·a²/12 (the default of I_AC, I_CE and I_par).
pub fn rod_inertia(m: f64, a: f64) -> f64 {
    m * a * a / 12.0
}

/// The inertias that default to slender rods, with the mass and the length they follow.
pub const ROD_INERTIAS: [(&str, &str, &str); 3] = [("I_AC", "m1", "a1"), ("I_CE", "m2", "a2"), ("I_par", "m5", "a5")];

/// Number of standard inertial parameters, the length of π.
pub const P: usize = 16;

/// Names of the standard inertial parameters in the order of π: masses, the load, the
/// distributed model's inertias, viscous and Coulomb friction of the three actuators.
/// Gravity and the geometry are known, not part of π.
pub const PI_NAMES: [&str; P] =
    ["m1", "m2", "m3", "m4", "m5", "m6", "M", "I_AC", "I_CE", "I_par", "fv1", "fv2", "fv3", "fc1", "fc2", "fc3"];

/// Positions in π ([`PI_NAMES`]) of the parameters the dynamics' bases are written in.
pub mod pi {
    /// each proximal bar's mass m1
    pub const M1: usize = 0;
    /// each distal bar's mass m2
    pub const M2: usize = 1;
    /// the platform's mass m3
    pub const M3: usize = 2;
    /// the slider's mass m4
    pub const M4: usize = 3;
    /// the parallelogram's total mass m5
    pub const M5: usize = 4;
    /// body I's mass m6
    pub const M6: usize = 5;
    /// the load M
    pub const LOAD: usize = 6;
    /// each proximal bar's inertia I_AC
    pub const I_AC: usize = 7;
    /// each distal bar's transverse inertia I_CE
    pub const I_CE: usize = 8;
    /// the parallelogram's inertia I_par
    pub const I_PAR: usize = 9;
    /// fv1 (fv2, fv3 follow)
    pub const FV: usize = 10;
    /// fc1 (fc2, fc3 follow)
    pub const FC: usize = 13;
}

/// Parameter fields as a caller edits them: the values, and which slender-rod inertias
/// ([`ROD_INERTIAS`]) follow their bars (m·a²/12 of the bar's current mass and length)
/// rather than hold a value given. The one home of the completion rules of every front end
/// (Python's `Params`, its `replace` and parameter files; the C API's parameters): a field
/// not given keeps its Table 1 value ([`Fields::default`]), and an inertia not given
/// follows its bar through every later change of the bar's mass or length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fields {
    raw: RawParams,
    /// whether each inertia of [`ROD_INERTIAS`] follows its bar
    follows: [bool; 3],
}

impl Default for Fields {
    /// Table 1, every inertia following its bar.
    fn default() -> Self {
        Fields { raw: RawParams::default(), follows: [true; 3] }
    }
}

impl Fields {
    /// Sets the field called `name` (an inertia so set holds its value from then on) and the
    /// inertias that follow their bars to the bars' current rods; `false` if there is no such
    /// field.
    pub fn set(&mut self, name: &str, value: f64) -> bool {
        if !self.raw.set(name, value) {
            return false;
        }
        if let Some(i) = ROD_INERTIAS.iter().position(|(inertia, _, _)| *inertia == name) {
            self.follows[i] = false;
        }
        self.follow_rods();
        true
    }

    /// Makes the inertia called `name` follow its bar again; `false` if `name` is none of
    /// [`ROD_INERTIAS`].
    pub fn follow(&mut self, name: &str) -> bool {
        let Some(i) = ROD_INERTIAS.iter().position(|(inertia, _, _)| *inertia == name) else { return false };
        self.follows[i] = true;
        self.follow_rods();
        true
    }

    /// Whether the field called `name` is an inertia that follows its bar.
    pub fn follows(&self, name: &str) -> bool {
        ROD_INERTIAS.iter().zip(self.follows).any(|((inertia, _, _), f)| f && *inertia == name)
    }

    /// The field called `name`, if there is one.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.raw.get(name)
    }

    /// The values, unvalidated.
    pub fn raw(&self) -> RawParams {
        self.raw
    }

    /// The values, validated ([`Params::new`]).
    pub fn params(&self) -> Result<Params, Error> {
        Params::new(self.raw)
    }

    /// Each inertia that follows its bar set to m·a²/12 of the bar's current mass and length.
    fn follow_rods(&mut self) {
        for ((inertia, m, a), follows) in ROD_INERTIAS.into_iter().zip(self.follows) {
            if follows {
                let v = rod_inertia(self.raw.get(m).unwrap_or(0.0), self.raw.get(a).unwrap_or(0.0));
                self.raw.set(inertia, v);
            }
        }
    }
}

/// The products of lengths of [`Params::a2_sq`] and its neighbours (a function of the raw
/// values: equal raw values, equal derived ones).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Derived {
    a2_sq: f64,
    dl: f64,
    a5_sq: f64,
    inv_a2_sq: f64,
}

impl Derived {
    fn new(raw: &RawParams) -> Self {
        let a2_sq = raw.a2 * raw.a2;
        Derived { a2_sq, dl: raw.L - raw.l, a5_sq: raw.a5 * raw.a5, inv_a2_sq: 1.0 / a2_sq }
    }
}

impl Params {
    /// a2² (m²): the squared length of the distal bars (eq. 1).
    #[inline(always)]
    pub fn a2_sq(&self) -> f64 {
        self.derived.a2_sq
    }

    /// L − l (m): how far a base joint lies beyond its platform joint along x2 (eq. 1).
    #[inline(always)]
    pub fn dl(&self) -> f64 {
        self.derived.dl
    }

    /// a5² (m²): the squared length of the parallelogram bars (eq. 5f).
    #[inline(always)]
    pub fn a5_sq(&self) -> f64 {
        self.derived.a5_sq
    }

    /// 1/a2² (1/m²).
    #[inline(always)]
    pub fn inv_a2_sq(&self) -> f64 {
        self.derived.inv_a2_sq
    }

    /// Validates `raw`: every field finite; all lengths (a4 and a6 included) > 0; the masses,
    /// the load `M`, the inertias, the friction coefficients and `v_eps` ≥ 0 (a massless bar
    /// is physical, a zero-length one is not); `g` any finite value; and a geometry that can
    /// be assembled (|L − l| − a1 < a2).
    pub fn new(raw: RawParams) -> Result<Self, Error> {
        for (name, value) in raw.fields() {
            if !value.is_finite() {
                return Err(Error::InvalidParameter { name, value, requirement: "finite" });
            }
            let is_length = matches!(name, "L" | "l" | "a1" | "a2" | "a4" | "a5" | "a6");
            if is_length && value <= 0.0 {
                return Err(Error::InvalidParameter { name, value, requirement: "> 0" });
            }
            if name != "g" && !is_length && value < 0.0 {
                return Err(Error::InvalidParameter { name, value, requirement: ">= 0" });
            }
        }
        // Closest approach of the two circles that carry the platform is 2·(|L − l| − a1).
        let gap = (raw.L - raw.l).abs() - raw.a1;
        if gap >= raw.a2 {
            return Err(Error::CannotAssemble { gap, a2: raw.a2 });
        }
        Ok(Params { raw, derived: Derived::new(&raw) })
    }

    /// Table 1 of the paper in SI units, with uniform slender-rod inertias.
    pub fn paper() -> Self {
        let raw = RawParams::default();
        Params { raw, derived: Derived::new(&raw) }
    }

    /// The raw values, e.g. to change some and validate again.
    pub fn raw(&self) -> RawParams {
        self.raw
    }

    /// The standard inertial parameter vector π in the order of [`PI_NAMES`]: τ is linear in
    /// it (see the regressor).
    pub fn pi(&self) -> [f64; P] {
        PI_NAMES.map(|name| self.raw.get(name).unwrap_or(0.0))
    }

    /// The same geometry, gravity and v_eps with the inertial parameters `pi` (order of
    /// [`PI_NAMES`]), validated.
    pub fn with_pi(&self, pi: &[f64; P]) -> Result<Self, Error> {
        let mut raw = self.raw;
        for (name, v) in PI_NAMES.iter().zip(pi) {
            raw.set(name, *v);
        }
        Params::new(raw)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_is_valid_and_defaults_are_rods() {
        let p = Params::new(RawParams::default()).unwrap();
        assert_eq!(p, Params::paper());
        assert!((p.I_CE() - 0.3 * 0.09 / 12.0).abs() < 1e-18);
    }

    #[test]
    fn rejects_bad_values_with_the_numbers() {
        let raw = RawParams { a2: -0.3, ..RawParams::default() };
        assert_eq!(Params::new(raw), Err(Error::InvalidParameter { name: "a2", value: -0.3, requirement: "> 0" }));
        let raw = RawParams { I_CE: f64::NAN, ..RawParams::default() };
        assert!(matches!(Params::new(raw), Err(Error::InvalidParameter { name: "I_CE", .. })));
        let raw = RawParams { M: 0.0, I_AC: 0.0, m2: 0.0, ..RawParams::default() };
        assert!(Params::new(raw).is_ok());
        let raw = RawParams { m4: -1e-3, ..RawParams::default() };
        assert!(matches!(Params::new(raw), Err(Error::InvalidParameter { name: "m4", requirement: ">= 0", .. })));
        let mut raw = RawParams { L: 1.0, ..RawParams::default() };
        assert!(matches!(Params::new(raw), Err(Error::CannotAssemble { .. })));
        assert!(!raw.set("nope", 1.0));
    }

    #[test]
    fn pi_round_trips_and_follows_the_names() {
        let p = Params::paper();
        let pi = p.pi();
        assert_eq!(pi[0], 0.2);
        assert_eq!(pi[4], 0.5);
        assert_eq!(pi[8], p.I_CE());
        assert_eq!(p.with_pi(&pi).unwrap(), p);
        let mut unit = [0.0; P];
        unit[3] = 1.0;
        let q = p.with_pi(&unit).unwrap();
        assert_eq!((q.m4(), q.m1(), q.L()), (1.0, 0.0, p.L()));
        unit[0] = -1.0;
        assert!(p.with_pi(&unit).is_err());
    }

    #[test]
    fn pi_indices_name_their_parameters() {
        let named = [
            (pi::M1, "m1"),
            (pi::M2, "m2"),
            (pi::M3, "m3"),
            (pi::M4, "m4"),
            (pi::M5, "m5"),
            (pi::M6, "m6"),
            (pi::LOAD, "M"),
            (pi::I_AC, "I_AC"),
            (pi::I_CE, "I_CE"),
            (pi::I_PAR, "I_par"),
            (pi::FV, "fv1"),
            (pi::FV + 2, "fv3"),
            (pi::FC, "fc1"),
            (pi::FC + 2, "fc3"),
        ];
        for (i, name) in named {
            assert_eq!(PI_NAMES[i], name);
        }
    }

    #[test]
    fn rod_inertias_follow_their_bars_unless_set() {
        let mut f = Fields::default();
        assert!(f.set("m2", 0.6) && f.set("I_AC", 1.0));
        assert_eq!(f.raw().I_CE, rod_inertia(0.6, 0.3));
        assert_eq!(f.raw().I_AC, 1.0);
        // a length changed later moves the rods that follow, not the inertia set
        assert!(f.set("a1", 0.25) && f.set("a2", 0.35));
        assert_eq!((f.raw().I_AC, f.raw().I_CE), (1.0, rod_inertia(0.6, 0.35)));
        assert!(f.follows("I_CE") && !f.follows("I_AC") && !f.follows("m1"));
        assert!(f.follow("I_AC") && f.raw().I_AC == rod_inertia(0.2, 0.25));
        assert!(!f.set("nope", 1.0) && !f.follow("m1"));
        assert_eq!(Fields::default().params(), Ok(Params::paper()));
    }
}
