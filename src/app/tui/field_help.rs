//! One-line descriptions of the Parameters pane's fields (shown for the selected field with
//! its unit), in the paper's vocabulary. The units come from [`super::fields::spec`].

use super::fields::FieldId::{self, *};
use crate::app::scenario::Scenario;

/// What field `id` is, in a few words (no unit: the caller adds it).
pub fn describe(id: FieldId) -> &'static str {
    match id {
        Mode => "sleigh: points through the physical model; hill: the Hill equation directly",
        Density => "density of the spheroidal body",
        WaterDensity => "density of the water rho_w (buoyancy and added mass)",
        SemiMajor => "semi-major axis a of the spheroid, along the sleigh",
        SemiMinor => "semi-minor axis c of the spheroid",
        B => "distance b from the body point B back to the wheel P",
        H => "height h of the centre of mass above the ground",
        CU => "longitudinal (surge) viscous damping C_u",
        CTheta => "yaw viscous damping C_theta",
        CPsi => "roll viscous damping C_psi",
        AddedMass => "added-mass model: lamb (Lamb's spheroid coefficients) or none",
        Gravity => "gravitational acceleration g",
        XiBarTarget => "hold the mean roll damping xi_bar (C_psi solved per point), or off",
        Gamma => "phase gamma of the parametric excitation cos(tau - gamma)",
        Xi0 => "mean of the damping xi(tau)",
        XiCos => "cos(tau) coefficient of the damping xi(tau)",
        XiSin => "sin(tau) coefficient of the damping xi(tau)",
        C1 => "forcing C(tau): coefficient of cos(tau/2)",
        S1 => "forcing C(tau): coefficient of sin(tau/2)",
        C3 => "forcing C(tau): coefficient of cos(3 tau/2)",
        S3 => "forcing C(tau): coefficient of sin(3 tau/2)",
        XAxis => "the chart's x axis: which parameter varies left to right (h l cycle)",
        YAxis => "the chart's y axis: which parameter varies bottom to top (h l cycle)",
        DeltaMin => "left end of the chart window",
        DeltaMax => "right end of the chart window",
        EpsMin => "bottom of the chart window",
        EpsMax => "top of the chart window",
        NDelta => "chart grid points across (x)",
        NEps => "chart grid points up (y)",
        Layer => "what the chart colours: stability classes or a heat map (c cycles)",
        OverlayCurves => "draw the transition curves (delta, epsilon) of the tongues",
        OverlayXiZero => "draw the locus where the mean damping xi_bar is 0",
        Periods => "trajectory length in periods of 2 pi in tau",
        Psi0 => "initial roll angle psi(0) of the trajectories",
        Psidot0 => "initial roll rate psi'(0), per unit tau",
    }
}

/// The hint for field `id`: its label, its unit first (so a cut line keeps it), then the
/// description: `"semi_major (m): semi-major axis a ..."`; a window row names its axis
/// (`"x.min: body.semi_major (m), left end of the chart window"`).
pub fn hint(s: &Scenario, id: FieldId) -> String {
    let label = super::fields::label(s, id);
    let (ax, ay) = s.axes();
    let axis = match id {
        DeltaMin | DeltaMax | NDelta => Some(ax),
        EpsMin | EpsMax | NEps => Some(ay),
        _ => None,
    };
    if let Some(a) = axis {
        let unit = super::view::chart::axis_unit(a);
        let name = a.name();
        return if unit.is_empty() || matches!(id, NDelta | NEps) {
            format!("{label}: {name}, {}", describe(id))
        } else {
            format!("{label}: {name} ({unit}), {}", describe(id))
        };
    }
    let unit = super::fields::spec(id).unit;
    if unit.is_empty() {
        format!("{label}: {}", describe(id))
    } else {
        format!("{label} ({unit}): {}", describe(id))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_has_a_description_with_its_unit() {
        let s = Scenario::default();
        for f in super::super::fields::ALL {
            let d = describe(f.id);
            assert!(d.len() > 10 && d.len() < 90, "{:?}: {d}", f.id);
            if !f.unit.is_empty() {
                assert!(hint(&s, f.id).contains(&format!(" ({}): ", f.unit)));
            }
        }
        assert_eq!(
            hint(&s, SemiMajor),
            "semi_major (m): semi-major axis a of the spheroid, along the sleigh"
        );
        assert_eq!(
            hint(&s, DeltaMin),
            "x.min: delta, left end of the chart window"
        );
        let mut g = s.clone();
        g.chart.x = Some("body.semi_major".parse().unwrap());
        assert!(hint(&g, DeltaMax).starts_with("x.max: body.semi_major (m), right end"));
    }
}
