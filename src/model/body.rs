//! The body: a uniform prolate spheroid resting on the ground, with its added mass
//! (paper section 2.2; Lamb's coefficients, see `docs/errata.md` "facts").
//!
//! [`BodyParams`] is what a user edits (and what a preset's `[body]` table holds);
//! the derived quantities (mass, inertia, added mass, sigma_1..sigma_4, xi_1, xi_2) are
//! computed from it by the model.

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;

/// How the added mass of the body is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum AddedMass {
    /// Lamb's prolate-spheroid coefficients (m11 < m22, m44 = 0): the paper's Fig. 4-9 case.
    #[default]
    Lamb,
    /// No added mass at all: the paper's Mathieu case (Fig. 3).
    None,
    /// Explicit values: m11, m22, m55 in kg... (m11, m22 in kg; m44, m55 in kg m^2).
    Explicit {
        /// Axial added mass, kg.
        m11: f64,
        /// Transverse added mass, kg.
        m22: f64,
        /// Added moment of inertia about the symmetry axis (roll), kg m^2.
        m44: f64,
        /// Added moment of inertia about a transverse axis, kg m^2.
        m55: f64,
    },
}

/// The user-editable body, damping and environment parameters (SI units).
/// This is the `[body]` table of a preset.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BodyParams {
    /// Body density, kg/m^3 (paper: 990).
    pub density: f64,
    /// Water density rho_w, kg/m^3 (1000).
    pub water_density: f64,
    /// Semi-major axis a of the spheroid (along X_B), m (default 0.125; not given in the paper).
    pub semi_major: f64,
    /// Semi-minor axis c of the spheroid, m (default 0.05; aspect ratio a/c = 2.5).
    pub semi_minor: f64,
    /// Distance b from B to the wheel P behind it, m (0.125).
    pub b: f64,
    /// Height h of the centre of mass above the ground, m (0.05).
    pub h: f64,
    /// Longitudinal viscous damping C_u, kg/s (0.5).
    pub c_u: f64,
    /// Yaw viscous damping C_theta, kg m^2/s (0.3).
    pub c_theta: f64,
    /// Roll viscous damping C_psi, kg m^2/s (default 0.01).
    pub c_psi: f64,
    /// Added-mass model: "lamb", "none" or { m11, m22, m44, m55 }.
    pub added_mass: AddedMass,
    /// Gravitational acceleration g, m/s^2 (9.81).
    pub gravity: f64,
}

impl Default for BodyParams {
    fn default() -> Self {
        Self {
            density: 990.0,
            water_density: 1000.0,
            semi_major: 0.125,
            semi_minor: 0.05,
            b: 0.125,
            h: 0.05,
            c_u: 0.5,
            c_theta: 0.3,
            c_psi: 0.01,
            added_mass: AddedMass::Lamb,
            gravity: 9.81,
        }
    }
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ExplicitAddedMass {
    m11: f64,
    m22: f64,
    m44: f64,
    m55: f64,
}

impl Serialize for AddedMass {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match *self {
            AddedMass::Lamb => s.serialize_str("lamb"),
            AddedMass::None => s.serialize_str("none"),
            AddedMass::Explicit { m11, m22, m44, m55 } => {
                ExplicitAddedMass { m11, m22, m44, m55 }.serialize(s)
            }
        }
    }
}

impl<'de> Deserialize<'de> for AddedMass {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = AddedMass;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(r#""lamb", "none" or a table { m11, m22, m44, m55 }"#)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<AddedMass, E> {
                match v {
                    "lamb" => Ok(AddedMass::Lamb),
                    "none" => Ok(AddedMass::None),
                    other => Err(E::invalid_value(de::Unexpected::Str(other), &self)),
                }
            }
            fn visit_map<M: MapAccess<'de>>(self, m: M) -> Result<AddedMass, M::Error> {
                let e = ExplicitAddedMass::deserialize(de::value::MapAccessDeserializer::new(m))?;
                Ok(AddedMass::Explicit {
                    m11: e.m11,
                    m22: e.m22,
                    m44: e.m44,
                    m55: e.m55,
                })
            }
        }
        d.deserialize_any(V)
    }
}

/// A body parameter outside its valid range. The message names the field (as in a preset's
/// `[body]` table) and the limit.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BodyError {
    /// A value that must be strictly positive is not.
    #[error("body.{field} must be > 0 (got {value})")]
    NotPositive {
        /// Field name in `[body]`.
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A value that must be non-negative is negative.
    #[error("body.{field} must be >= 0 (got {value})")]
    Negative {
        /// Field name in `[body]` (or `added_mass.m11` ...).
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A value is NaN or infinite.
    #[error("body.{field} must be a finite number (got {value})")]
    NotFinite {
        /// Field name (or a derived quantity, e.g. `sigma1`, that overflows for extreme inputs).
        field: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Every field is in range, but together they are so extreme that a derived quantity
    /// (volume, mass, inertia, sigma_1 ...) over- or underflows f64.
    #[error("{0}")]
    Derived(Box<DerivedFailure>),
    /// The semi-major axis is shorter than the semi-minor axis (not a prolate spheroid).
    #[error(
        "body.semi_major must be >= body.semi_minor (a prolate spheroid; got semi_major = {semi_major}, semi_minor = {semi_minor})"
    )]
    NotProlate {
        /// a, m.
        semi_major: f64,
        /// c, m.
        semi_minor: f64,
    },
}

/// A derived quantity of the body that is not a (positive) finite number: [`BodyError::Derived`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "body.{field} = {field_value:e} is too extreme: the derived {quantity} = {value:e} is not {wanted} (it depends on {})",
    depends_on.iter().map(|f| format!("body.{f}")).collect::<Vec<_>>().join(", ")
)]
pub struct DerivedFailure {
    /// The `[body]` field most likely at fault: of those the quantity depends on, the one
    /// furthest (in orders of magnitude) from its default.
    pub field: &'static str,
    /// Its value.
    pub field_value: f64,
    /// The derived quantity, e.g. `volume`, `sigma1`.
    pub quantity: &'static str,
    /// Its value.
    pub value: f64,
    /// "a positive finite number" or "a finite number".
    pub wanted: &'static str,
    /// The `[body]` fields it is computed from.
    pub depends_on: &'static [&'static str],
}

impl BodyParams {
    /// Check every field: finite; densities, axes, b, h and g > 0; semi_major >= semi_minor;
    /// damping coefficients and explicit added masses >= 0.
    pub fn validate(&self) -> Result<(), BodyError> {
        let mut fields: Vec<(&'static str, f64)> = vec![
            ("density", self.density),
            ("water_density", self.water_density),
            ("semi_major", self.semi_major),
            ("semi_minor", self.semi_minor),
            ("b", self.b),
            ("h", self.h),
            ("c_u", self.c_u),
            ("c_theta", self.c_theta),
            ("c_psi", self.c_psi),
            ("gravity", self.gravity),
        ];
        if let AddedMass::Explicit { m11, m22, m44, m55 } = self.added_mass {
            fields.extend([
                ("added_mass.m11", m11),
                ("added_mass.m22", m22),
                ("added_mass.m44", m44),
                ("added_mass.m55", m55),
            ]);
        }
        for &(field, value) in &fields {
            if !value.is_finite() {
                return Err(BodyError::NotFinite { field, value });
            }
        }
        for &(field, value) in &fields[..6] {
            if value <= 0.0 {
                return Err(BodyError::NotPositive { field, value });
            }
        }
        if self.gravity <= 0.0 {
            return Err(BodyError::NotPositive {
                field: "gravity",
                value: self.gravity,
            });
        }
        for &(field, value) in fields.iter().filter(|(f, _)| {
            matches!(*f, "c_u" | "c_theta" | "c_psi") || f.starts_with("added_mass.")
        }) {
            if value < 0.0 {
                return Err(BodyError::Negative { field, value });
            }
        }
        if self.semi_major < self.semi_minor {
            return Err(BodyError::NotProlate {
                semi_major: self.semi_major,
                semi_minor: self.semi_minor,
            });
        }
        Ok(())
    }
}

impl BodyParams {
    /// The value of a positive `[body]` field by name (density, water_density, semi_major,
    /// semi_minor, b, h).
    fn positive_field(&self, name: &str) -> f64 {
        match name {
            "density" => self.density,
            "water_density" => self.water_density,
            "semi_major" => self.semi_major,
            "semi_minor" => self.semi_minor,
            "b" => self.b,
            _ => self.h,
        }
    }

    /// Of the positive fields `names`, the one furthest from its default in orders of magnitude.
    fn most_extreme(&self, names: &'static [&'static str]) -> (&'static str, f64) {
        let defaults = BodyParams::default();
        let distance = |n: &str| {
            (self.positive_field(n) / defaults.positive_field(n))
                .log10()
                .abs()
        };
        let field = names
            .iter()
            .copied()
            .max_by(|a, b| distance(a).total_cmp(&distance(b)))
            .unwrap_or("density");
        (field, self.positive_field(field))
    }
}

/// Lamb's added-mass coefficients of a prolate spheroid (Lamb, Hydrodynamics, section 373).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LambCoefficients {
    /// Axial translation k1 (m11 = k1 rho_w V).
    pub k1: f64,
    /// Transverse translation k2 (m22 = k2 rho_w V).
    pub k2: f64,
    /// Rotation about a transverse axis k' (m55 = k' rho_w V (a^2 + c^2) / 5).
    pub k_rot: f64,
}

/// Lamb's coefficients for semi-axes a >= c > 0 (a along the symmetry axis), from the
/// eccentricity e = sqrt(1 - c^2/a^2):
/// alpha0 = 2 (1-e^2)/e^3 (artanh e - e), beta0 = 1/e^2 - (1-e^2)/(2 e^3) ln((1+e)/(1-e)),
/// k1 = alpha0/(2-alpha0), k2 = beta0/(2-beta0),
/// k' = e^4 (beta0-alpha0) / ((2-e^2)(2e^2-(2-e^2)(beta0-alpha0))).
///
/// With T(e) = (artanh e - e)/e^3 these are alpha0 = 2(1-e^2) T and beta0 = 1 - (1-e^2) T
/// (so alpha0 + 2 beta0 = 2); T is summed as a series for small e, which keeps the sphere
/// limit (k1 = k2 = 1/2, k' = 0) free of cancellation.
pub fn lamb_coefficients(a: f64, c: f64) -> LambCoefficients {
    let e2 = (1.0 - (c / a).powi(2)).max(0.0);
    let e = e2.sqrt();
    let t = if e < 0.05 {
        // sum_{k>=1} e^(2k-2) / (2k+1)
        let mut term = 1.0;
        let mut sum = 0.0;
        for k in 1..=12 {
            sum += term / (2 * k + 1) as f64;
            term *= e2;
        }
        sum
    } else {
        (e.atanh() - e) / (e2 * e)
    };
    let alpha0 = 2.0 * (1.0 - e2) * t;
    let beta0 = 1.0 - (1.0 - e2) * t;
    let k1 = alpha0 / (2.0 - alpha0);
    let k2 = beta0 / (2.0 - beta0);
    let d = beta0 - alpha0;
    let k_rot = if e < 1e-4 {
        e2 * e2 / 6.0
    } else {
        e2 * e2 * d / ((2.0 - e2) * (2.0 * e2 - (2.0 - e2) * d))
    };
    LambCoefficients { k1, k2, k_rot }
}

/// A validated body with its derived quantities (paper section 2.2; SI units).
///
/// Frames: X_B points forward along the symmetry (major) axis of the spheroid, through B and
/// the wheel P; the roll angle psi turns about X_B. Hence I_x (roll) is the moment about the
/// symmetry axis, I_x = 2/5 m c^2, and I_y = I_z = m (a^2 + c^2)/5 (yaw is about Z_B).
/// The added mass is M_a = diag(m11, m22, m22), I_a = diag(m44, m55, m55).
/// Serialisable for reports; build it only with [`Body::new`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Body {
    /// The parameters it was built from.
    pub params: BodyParams,
    /// Volume V = 4/3 pi a c^2, m^3.
    pub volume: f64,
    /// Mass m = density V, kg.
    pub mass: f64,
    /// Moment of inertia about X_B (roll, symmetry axis), kg m^2.
    pub i_x: f64,
    /// Moment of inertia about Y_B, kg m^2.
    pub i_y: f64,
    /// Moment of inertia about Z_B (yaw), kg m^2.
    pub i_z: f64,
    /// Axial added mass, kg.
    pub m11: f64,
    /// Transverse added mass, kg.
    pub m22: f64,
    /// Added moment of inertia about X_B, kg m^2.
    pub m44: f64,
    /// Added moment of inertia about Y_B and Z_B, kg m^2.
    pub m55: f64,
    /// sigma_1 = (I_z+m55)((m+m22)h^2 + I_x+m44) + (I_x+m44)(m+m22)b^2, kg^2 m^4 (`eq:epsilon`).
    pub sigma1: f64,
    /// sigma_2 = (I_z+m55)(m+m11) + (m+m22)(m11-m22)b^2, kg^2 m^2 (`eq:epsilon`).
    pub sigma2: f64,
    /// sigma_3 = (I_y-I_z)((m+m22)b^2 + I_z+m55) + sigma_2 h^2, kg^2 m^4 (`eq:epsilon`).
    pub sigma3: f64,
    /// sigma_4 = I_z + m55 + b^2 (m+m22), kg m^2 (`eq:parameter_eqn`).
    pub sigma4: f64,
    /// xi_1 = ((m+m22)b^2 + I_z + m55)/(2 sigma_1) = sigma_4/(2 sigma_1), 1/(kg m^2) (`eq:compact_damping`).
    pub xi1: f64,
    /// xi_2 = (m+m22)(m11-m22) b h^2/(2 sigma_1), 1/m (`eq:compact_damping`).
    pub xi2: f64,
}

impl Body {
    /// Validate `params` and derive everything. Inputs that pass [`BodyParams::validate`] but
    /// are so extreme that a derived quantity over- or underflows (e.g. density 1e308, or
    /// semi_minor 1e-300) are rejected with [`BodyError::Derived`], naming the `[body]` field at
    /// fault and the derived quantity.
    pub fn new(params: BodyParams) -> Result<Body, BodyError> {
        params.validate()?;
        let (a, c) = (params.semi_major, params.semi_minor);
        let volume = 4.0 / 3.0 * std::f64::consts::PI * a * c * c;
        let mass = params.density * volume;
        let i_x = 0.4 * mass * c * c;
        let i_y = mass * (a * a + c * c) / 5.0;
        let i_z = i_y;
        let (m11, m22, m44, m55) = match params.added_mass {
            AddedMass::None => (0.0, 0.0, 0.0, 0.0),
            AddedMass::Lamb => {
                let k = lamb_coefficients(a, c);
                let fluid = params.water_density * volume;
                (
                    k.k1 * fluid,
                    k.k2 * fluid,
                    0.0,
                    k.k_rot * fluid * (a * a + c * c) / 5.0,
                )
            }
            AddedMass::Explicit { m11, m22, m44, m55 } => (m11, m22, m44, m55),
        };
        let (b, h) = (params.b, params.h);
        let (mm1, mm2) = (mass + m11, mass + m22);
        let jx = i_x + m44;
        let jz = i_z + m55;
        let sigma1 = jz * (mm2 * h * h + jx) + jx * mm2 * b * b;
        let sigma2 = jz * mm1 + mm2 * (m11 - m22) * b * b;
        let sigma4 = jz + b * b * mm2;
        let sigma3 = (i_y - i_z) * sigma4 + sigma2 * h * h;
        let xi1 = sigma4 / (2.0 * sigma1);
        let xi2 = mm2 * (m11 - m22) * b * h * h / (2.0 * sigma1);
        // Extreme (but finite, positive) inputs can over- or underflow the derived quantities:
        // report the first one that is not a positive (or, for the signed ones, finite) number,
        // naming the `[body]` field most likely at fault.
        const AXES: &[&str] = &["semi_major", "semi_minor"];
        const MASS: &[&str] = &["density", "semi_major", "semi_minor"];
        const FLUID: &[&str] = &["water_density", "semi_major", "semi_minor"];
        const ALL: &[&str] = &[
            "density",
            "water_density",
            "semi_major",
            "semi_minor",
            "b",
            "h",
        ];
        for (quantity, value, positive, depends_on) in [
            ("volume", volume, true, AXES),
            ("mass", mass, true, MASS),
            ("i_x", i_x, true, MASS),
            ("i_z", i_z, true, MASS),
            ("sigma1", sigma1, true, ALL),
            ("sigma4", sigma4, true, ALL),
            ("xi1", xi1, true, ALL),
            ("m11", m11, false, FLUID),
            ("m22", m22, false, FLUID),
            ("m55", m55, false, FLUID),
            ("sigma2", sigma2, false, ALL),
            ("sigma3", sigma3, false, ALL),
            ("xi2", xi2, false, ALL),
        ] {
            if !value.is_finite() || (positive && value <= 0.0) {
                let (field, field_value) = params.most_extreme(depends_on);
                return Err(BodyError::Derived(Box::new(DerivedFailure {
                    field,
                    field_value,
                    quantity,
                    value,
                    wanted: if positive {
                        "a positive finite number"
                    } else {
                        "a finite number"
                    },
                    depends_on,
                })));
            }
        }
        Ok(Body {
            params,
            volume,
            mass,
            i_x,
            i_y,
            i_z,
            m11,
            m22,
            m44,
            m55,
            sigma1,
            sigma2,
            sigma3,
            sigma4,
            xi1,
            xi2,
        })
    }

    /// The same body with another roll damping C_psi (kg m^2/s). C_psi enters only the
    /// damping, so nothing else changes (a negative value, as solved by
    /// `inverse_with_xi_bar`, is kept as is).
    pub fn with_c_psi(&self, c_psi: f64) -> Body {
        let mut b = *self;
        b.params.c_psi = c_psi;
        b
    }

    /// m + m11, kg.
    pub fn m_axial(&self) -> f64 {
        self.mass + self.m11
    }

    /// m + m22, kg.
    pub fn m_transverse(&self) -> f64 {
        self.mass + self.m22
    }

    /// Net weight minus buoyancy as a mass, m - rho_w V, kg (negative: lighter than water).
    pub fn net_mass(&self) -> f64 {
        self.mass - self.params.water_density * self.volume
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn validation_names_the_field() {
        let p = BodyParams {
            density: -3.0,
            ..BodyParams::default()
        };
        assert_eq!(
            p.validate().unwrap_err().to_string(),
            "body.density must be > 0 (got -3)"
        );
        let p = BodyParams {
            semi_major: 0.04,
            ..BodyParams::default()
        };
        assert!(matches!(p.validate(), Err(BodyError::NotProlate { .. })));
        let p = BodyParams {
            c_theta: -0.1,
            ..BodyParams::default()
        };
        assert!(p.validate().unwrap_err().to_string().contains("c_theta"));
        let p = BodyParams {
            h: f64::NAN,
            ..BodyParams::default()
        };
        assert!(matches!(
            p.validate(),
            Err(BodyError::NotFinite { field: "h", .. })
        ));
        let p = BodyParams {
            added_mass: AddedMass::Explicit {
                m11: 0.1,
                m22: -1.0,
                m44: 0.0,
                m55: 0.0,
            },
            ..BodyParams::default()
        };
        assert!(
            p.validate()
                .unwrap_err()
                .to_string()
                .contains("added_mass.m22")
        );
        assert!(BodyParams::default().validate().is_ok());
    }
}
