//! Mechanism parameters: Table 1 of the paper in SI units, validated once at construction.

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

        /// Validated, immutable parameters. Read them with the accessor of the same name.
        #[allow(non_snake_case)]
        #[derive(Clone, Copy, Debug, PartialEq)]
        pub struct Params {
            raw: RawParams,
            /// mass sums of K1…K6, computed once here rather than per sample
            pub(crate) sums: crate::dynamics::MassSums,
            /// whether any friction coefficient is nonzero
            has_friction: bool,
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
    /// Total mass of the parallelogram bars (kg) (NOTES.md: eq. 4's 2·m5 is a misprint).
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
            I_AC: m1 * a1 * a1 / 12.0,
            I_CE: m2 * a2 * a2 / 12.0,
            I_par: m5 * a5 * a5 / 12.0,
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

impl Params {
    /// Validates `raw`: every field finite; all lengths (a4 and a6 included) and the masses
    /// m1…m6 > 0; `M`, the inertias
    /// and the friction coefficients ≥ 0; `g` any finite value; and a geometry that can be
    /// assembled (|L − l| − a1 < a2).
    pub fn new(raw: RawParams) -> Result<Self, Error> {
        for (name, value) in raw.fields() {
            if !value.is_finite() {
                return Err(Error::InvalidParameter { name, value, requirement: "finite" });
            }
            let may_be_zero = matches!(name, "M" | "I_AC" | "I_CE" | "I_par" | "v_eps") || name.starts_with('f');
            if name != "g" && !may_be_zero && value <= 0.0 {
                return Err(Error::InvalidParameter { name, value, requirement: "> 0" });
            }
            if may_be_zero && value < 0.0 {
                return Err(Error::InvalidParameter { name, value, requirement: ">= 0" });
            }
        }
        // Closest approach of the two circles that carry the platform is 2·(|L − l| − a1).
        let gap = (raw.L - raw.l).abs() - raw.a1;
        if gap >= raw.a2 {
            return Err(Error::CannotAssemble { gap, a2: raw.a2 });
        }
        Ok(Params::from_valid(raw))
    }

    fn from_valid(raw: RawParams) -> Self {
        let has_friction = [raw.fv1, raw.fv2, raw.fv3, raw.fc1, raw.fc2, raw.fc3].iter().any(|&f| f != 0.0);
        Params { raw, sums: crate::dynamics::MassSums::new(&raw), has_friction }
    }

    /// Table 1 of the paper in SI units, with uniform slender-rod inertias.
    pub fn paper() -> Self {
        Params::from_valid(RawParams::default())
    }

    /// The raw values, e.g. to change some and validate again.
    pub fn raw(&self) -> RawParams {
        self.raw
    }

    /// Whether any friction coefficient is nonzero.
    pub fn has_friction(&self) -> bool {
        self.has_friction
    }

    /// Actuator friction at rates q̇: fv∘q̇ + fc∘sign(q̇), or fc∘tanh(q̇/v_eps) when
    /// v_eps > 0 [N, N·m, N·m]. Not in the paper (its named refinement); zero by default.
    pub fn friction(&self, qd: &nalgebra::Vector3<f64>) -> nalgebra::Vector3<f64> {
        if !self.has_friction {
            return nalgebra::Vector3::zeros();
        }
        let r = &self.raw;
        let coulomb = |v: f64| if r.v_eps > 0.0 { (v / r.v_eps).tanh() } else if v == 0.0 { 0.0 } else { v.signum() };
        nalgebra::Vector3::new(
            r.fv1 * qd[0] + r.fc1 * coulomb(qd[0]),
            r.fv2 * qd[1] + r.fc2 * coulomb(qd[1]),
            r.fv3 * qd[2] + r.fc3 * coulomb(qd[2]),
        )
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
        assert_eq!(
            Params::new(raw),
            Err(Error::InvalidParameter { name: "a2", value: -0.3, requirement: "> 0" })
        );
        let raw = RawParams { I_CE: f64::NAN, ..RawParams::default() };
        assert!(matches!(Params::new(raw), Err(Error::InvalidParameter { name: "I_CE", .. })));
        let raw = RawParams { M: 0.0, I_AC: 0.0, ..RawParams::default() };
        assert!(Params::new(raw).is_ok());
        let mut raw = RawParams { L: 1.0, ..RawParams::default() };
        assert!(matches!(Params::new(raw), Err(Error::CannotAssemble { .. })));
        assert!(!raw.set("nope", 1.0));
    }
}
