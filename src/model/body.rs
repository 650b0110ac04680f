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
