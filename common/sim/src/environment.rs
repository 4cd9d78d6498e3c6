//! The world around the actuator in the `physical` profile (docs/design/physics.md, "The
//! environment"): a viscous fluid at rest, a wall plane with Coulomb friction, and gravity.
//!
//! [`Environment::none`] is today's world (nothing around the body; the old `gravity`, `floor`
//! and `fluid_drag_n_s_m` settings keep working beside it). The named presets are
//! [`Environment::NAMES`]. In a spec or over serde an environment is either a preset's name
//! (`"blood_vessel"`) or a table of its fields; a fluid likewise (`"blood"` or a table). The
//! `paper` profile refuses every environment but none ([`Environment::validate`]): the reference
//! engine has none, and the paper's numbers must stay bit-exact.

use std::fmt;
use std::marker::PhantomData;
use std::str::FromStr;

use serde::de::{self, MapAccess, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::error::SimError;
use crate::settings::Profile;

/// Hydrodynamic (Stokes) radius of a cube over its edge, R_h / L. A cube's Stokes drag is
/// 6π μ R_h v; R_h is close to the cube's electrostatic capacitance radius, 0.6607 L (Hubbard &
/// Douglas, Phys. Rev. E 47, R2983, 1993; value of Mansfield, Douglas & Garboczi, Phys. Rev. E
/// 64, 061401, 2001).
pub const CUBE_STOKES_RADIUS: f64 = 0.6607;

/// Linear (viscous) drag per exposed face over μ·L: the isolated cube's 6π R_h/L shared by its
/// six faces, π · 0.6607 ≈ 2.076.
pub const STOKES_PER_FACE: f64 = std::f64::consts::PI * CUBE_STOKES_RADIUS;

/// Pressure drag coefficient C_d of a cube moving face-on at high Reynolds number (Hoerner,
/// Fluid-Dynamic Drag, 1965, ch. 3: 1.05), applied to the projected area of the exposed faces.
pub const CUBE_DRAG_COEFFICIENT: f64 = 1.05;

/// A Newtonian fluid at rest around the body.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fluid {
    /// Density ρ, in kg/m³ (≥ 0; 0 switches the pressure drag and buoyancy off).
    pub density_kg_m3: f64,
    /// Dynamic viscosity μ, in Pa·s (≥ 0; 0 switches the viscous drag off).
    pub viscosity_pa_s: f64,
}

impl Fluid {
    /// The fluid presets' names.
    pub const NAMES: [&'static str; 2] = ["blood", "water"];

    /// Whole blood at 37 °C, as a Newtonian fluid: 1060 kg/m³ and its high-shear viscosity
    /// 3.5 mPa·s (blood thins with shear; 3–4 mPa·s above ~100 s⁻¹).
    pub const fn blood() -> Fluid {
        Fluid {
            density_kg_m3: 1060.0,
            viscosity_pa_s: 3.5e-3,
        }
    }

    /// Water at 20 °C: 998 kg/m³, 1.0 mPa·s.
    pub const fn water() -> Fluid {
        Fluid {
            density_kg_m3: 998.0,
            viscosity_pa_s: 1.0e-3,
        }
    }

    /// The name of the preset this fluid is, if it is one.
    pub fn name(&self) -> Option<&'static str> {
        Fluid::NAMES
            .into_iter()
            .find(|n| n.parse::<Fluid>().ok() == Some(*self))
    }
}

impl FromStr for Fluid {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "blood" => Ok(Fluid::blood()),
            "water" => Ok(Fluid::water()),
            other => Err(unknown_name("environment.fluid", other, &Fluid::NAMES)),
        }
    }
}

/// A rigid plane the voxels press on (a vessel wall, a floor), with Coulomb friction.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wall {
    /// A point on the plane, in m.
    pub point_m: [f64; 3],
    /// The plane's normal, towards the side the body is on (any non-zero length; normalised).
    pub normal: [f64; 3],
    /// Static friction coefficient μs (≥ 0).
    pub mu_static: f64,
    /// Kinetic friction coefficient μk (0 ≤ μk ≤ μs).
    pub mu_kinetic: f64,
}

impl Wall {
    /// The vessel wall of the `blood_vessel` preset: the plane z = 0 (the lower face of the
    /// lattice's first layer, so a voxel of layer 0 touches it at rest without pressing on it),
    /// facing up, with wet soft-tissue friction μs = 0.1, μk = 0.05 (docs/design/physics.md).
    pub const fn vessel_wall() -> Wall {
        Wall {
            point_m: [0.0; 3],
            normal: [0.0, 0.0, 1.0],
            mu_static: 0.1,
            mu_kinetic: 0.05,
        }
    }

    /// The normal scaled to length 1.
    pub fn unit_normal(&self) -> [f64; 3] {
        let n = self.normal;
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        n.map(|x| x / len)
    }
}

/// Everything around the body besides the old per-setting switches.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Environment {
    /// The fluid the body is immersed in, if any.
    pub fluid: Option<Fluid>,
    /// The wall plane, if any.
    pub wall: Option<Wall>,
    /// Gravity on (along z at `SimSettings::grav_acc_m_s2`), also when `SimSettings::gravity`
    /// is off.
    pub gravity: bool,
}

impl Environment {
    /// The presets' names, in the order [`Environment::named`] knows them.
    pub const NAMES: [&'static str; 3] = ["vacuum", "blood_vessel", "water_tank"];

    /// Nothing around the body: today's world.
    pub const fn none() -> Environment {
        Environment {
            fluid: None,
            wall: None,
            gravity: false,
        }
    }

    /// A preset by name: `vacuum` (none), `blood_vessel` (blood, the vessel wall under the
    /// actuator, gravity), `water_tank` (water and gravity, no wall: a bench tank whose walls are
    /// far away). The error lists the valid names.
    pub fn named(name: &str) -> Result<Environment, SimError> {
        match name {
            "vacuum" => Ok(Environment::none()),
            "blood_vessel" => Ok(Environment {
                fluid: Some(Fluid::blood()),
                wall: Some(Wall::vessel_wall()),
                gravity: true,
            }),
            "water_tank" => Ok(Environment {
                fluid: Some(Fluid::water()),
                wall: None,
                gravity: true,
            }),
            other => Err(unknown_name("environment", other, &Environment::NAMES)),
        }
    }

    /// True for [`Environment::none`].
    pub fn is_none(&self) -> bool {
        *self == Environment::none()
    }

    /// The name of the preset this environment is, if it is one.
    pub fn name(&self) -> Option<&'static str> {
        Environment::NAMES
            .into_iter()
            .find(|n| Environment::named(n).ok().as_ref() == Some(self))
    }

    /// Check every field for the given profile; the error names the field. The `paper`
    /// profile takes only [`Environment::none`].
    pub fn validate(&self, profile: Profile) -> Result<(), SimError> {
        if profile == Profile::Paper && !self.is_none() {
            return Err(bad(
                "environment",
                "the paper profile reproduces the reference engine, which has no environment: \
                 use \"vacuum\" or the physical profile",
            ));
        }
        if let Some(fluid) = &self.fluid {
            non_negative("environment.fluid.density_kg_m3", fluid.density_kg_m3)?;
            non_negative("environment.fluid.viscosity_pa_s", fluid.viscosity_pa_s)?;
        }
        if let Some(wall) = &self.wall {
            if wall.point_m.iter().any(|x| !x.is_finite()) {
                return Err(bad(
                    "environment.wall.point_m",
                    format!("must be finite, got {:?}", wall.point_m),
                ));
            }
            let n = wall.normal;
            let len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
            if !(len2.is_finite() && len2 > 0.0) {
                return Err(bad(
                    "environment.wall.normal",
                    format!("must be a finite vector of non-zero length, got {n:?}"),
                ));
            }
            non_negative("environment.wall.mu_static", wall.mu_static)?;
            non_negative("environment.wall.mu_kinetic", wall.mu_kinetic)?;
            if wall.mu_kinetic > wall.mu_static {
                return Err(bad(
                    "environment.wall.mu_kinetic",
                    format!(
                        "must not exceed mu_static = {} (sliding never grips harder than \
                         sticking), got {}",
                        wall.mu_static, wall.mu_kinetic
                    ),
                ));
            }
        }
        Ok(())
    }
}

impl FromStr for Environment {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Environment::named(s)
    }
}

impl fmt::Display for Environment {
    /// The preset's name, or the fields of a custom environment.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.name() {
            Some(name) => f.write_str(name),
            None => write!(f, "{self:?}"),
        }
    }
}

fn bad(field: &'static str, problem: impl Into<String>) -> SimError {
    SimError::InvalidSettings {
        field,
        problem: problem.into(),
    }
}

fn non_negative(field: &'static str, value: f64) -> Result<(), SimError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(bad(field, format!("must be finite and ≥ 0, got {value}")))
    }
}

fn unknown_name(field: &'static str, name: &str, names: &[&str]) -> SimError {
    bad(
        field,
        format!(
            "unknown preset {name:?} (expected one of: {})",
            names.join(", ")
        ),
    )
}

// ---------------------------------------------------------------------------------------------
// Serde: a preset's name where the value is a preset, a table of fields otherwise.

/// The table form of a fluid.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct FluidTable {
    density_kg_m3: f64,
    viscosity_pa_s: f64,
}

impl From<FluidTable> for Fluid {
    fn from(t: FluidTable) -> Fluid {
        Fluid {
            density_kg_m3: t.density_kg_m3,
            viscosity_pa_s: t.viscosity_pa_s,
        }
    }
}

/// The table form of an environment; every field may be left out.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct EnvironmentTable {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    fluid: Option<Fluid>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    wall: Option<Wall>,
    #[serde(default)]
    gravity: bool,
}

impl From<EnvironmentTable> for Environment {
    fn from(t: EnvironmentTable) -> Environment {
        Environment {
            fluid: t.fluid,
            wall: t.wall,
            gravity: t.gravity,
        }
    }
}

impl Serialize for Fluid {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.name() {
            Some(name) => s.serialize_str(name),
            None => FluidTable {
                density_kg_m3: self.density_kg_m3,
                viscosity_pa_s: self.viscosity_pa_s,
            }
            .serialize(s),
        }
    }
}

impl Serialize for Environment {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self.name() {
            Some(name) => s.serialize_str(name),
            None => EnvironmentTable {
                fluid: self.fluid,
                wall: self.wall,
                gravity: self.gravity,
            }
            .serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for Fluid {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NameOrTable::<Fluid, FluidTable>(PhantomData))
    }
}

impl<'de> Deserialize<'de> for Environment {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        d.deserialize_any(NameOrTable::<Environment, EnvironmentTable>(PhantomData))
    }
}

/// Reads a `T` from a preset's name (through its `FromStr`, whose error lists the names) or
/// from its table form `Table` (whose errors name the field).
struct NameOrTable<T, Table>(PhantomData<(T, Table)>);

impl<'de, T, Table> Visitor<'de> for NameOrTable<T, Table>
where
    T: FromStr<Err = SimError> + From<Table>,
    Table: Deserialize<'de>,
{
    type Value = T;

    fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a preset's name or a table of fields")
    }

    fn visit_str<E: de::Error>(self, name: &str) -> Result<T, E> {
        name.parse().map_err(E::custom)
    }

    fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<T, A::Error> {
        Table::deserialize(de::value::MapAccessDeserializer::new(map)).map(T::from)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_parse_name_and_serialise_as_their_names() {
        for name in Environment::NAMES {
            let env: Environment = name.parse().unwrap();
            assert_eq!(env.name(), Some(name));
            assert_eq!(env.to_string(), name);
            let text = serde_json::to_string(&env).unwrap();
            assert_eq!(text, format!("\"{name}\""));
            assert_eq!(serde_json::from_str::<Environment>(&text).unwrap(), env);
        }
        assert!(Environment::named("vacuum").unwrap().is_none());
        for name in Fluid::NAMES {
            let fluid: Fluid = name.parse().unwrap();
            assert_eq!(fluid.name(), Some(name));
        }
    }

    #[test]
    fn an_unknown_name_lists_the_valid_ones() {
        let msg = "swamp".parse::<Environment>().unwrap_err().to_string();
        for name in Environment::NAMES {
            assert!(msg.contains(name), "{msg}");
        }
        let msg = serde_json::from_str::<Environment>(r#"{"fluid": "honey"}"#)
            .unwrap_err()
            .to_string();
        assert!(msg.contains("blood") && msg.contains("water"), "{msg}");
    }

    #[test]
    fn a_table_round_trips_and_may_name_its_fluid() {
        let env = Environment {
            fluid: Some(Fluid {
                density_kg_m3: 1260.0,
                viscosity_pa_s: 1.4,
            }),
            wall: Some(Wall {
                point_m: [0.0, 0.0, -0.01],
                normal: [0.0, 1.0, 1.0],
                mu_static: 0.4,
                mu_kinetic: 0.3,
            }),
            gravity: true,
        };
        let text = serde_json::to_string(&env).unwrap();
        assert_eq!(serde_json::from_str::<Environment>(&text).unwrap(), env);
        let named: Environment = serde_json::from_str(r#"{"fluid": "water"}"#).unwrap();
        assert_eq!(named.fluid, Some(Fluid::water()));
        assert_eq!((named.wall, named.gravity), (None, false));
        assert_eq!(
            serde_json::to_string(&named).unwrap(),
            r#"{"fluid":"water","gravity":false}"#
        );
        assert!(serde_json::from_str::<Environment>(r#"{"fluid": "water", "tide": 1}"#).is_err());
    }

    /// A change to an environment, for the table of refused settings.
    type EnvironmentChange = dyn Fn(&mut Environment);

    #[test]
    fn bad_environments_are_refused_with_the_field_named() {
        let custom = |f: &dyn Fn(&mut Environment)| {
            let mut env = Environment::named("blood_vessel").unwrap();
            f(&mut env);
            env.validate(Profile::Physical).unwrap_err().to_string()
        };
        fn fluid(e: &mut Environment) -> &mut Fluid {
            e.fluid.as_mut().unwrap()
        }
        fn wall(e: &mut Environment) -> &mut Wall {
            e.wall.as_mut().unwrap()
        }
        let cases: [(&str, &EnvironmentChange); 7] = [
            ("environment.fluid.viscosity_pa_s", &|e| {
                fluid(e).viscosity_pa_s = -1e-3
            }),
            ("environment.fluid.density_kg_m3", &|e| {
                fluid(e).density_kg_m3 = -1.0
            }),
            ("environment.fluid.density_kg_m3", &|e| {
                fluid(e).density_kg_m3 = f64::NAN
            }),
            ("environment.wall.mu_kinetic", &|e| wall(e).mu_kinetic = 0.2),
            ("environment.wall.mu_static", &|e| wall(e).mu_static = -0.1),
            ("environment.wall.normal", &|e| wall(e).normal = [0.0; 3]),
            ("environment.wall.normal", &|e| {
                wall(e).normal = [f64::INFINITY, 0.0, 0.0]
            }),
        ];
        for (field, change) in cases {
            let msg = custom(change);
            assert!(msg.contains(&format!("`{field}`")), "{field}: {msg}");
        }
        for name in Environment::NAMES {
            let env = Environment::named(name).unwrap();
            env.validate(Profile::Physical).unwrap();
            let paper = env.validate(Profile::Paper);
            assert_eq!(paper.is_ok(), env.is_none(), "{name}");
        }
        let msg = Environment::named("water_tank")
            .unwrap()
            .validate(Profile::Paper)
            .unwrap_err()
            .to_string();
        assert!(
            msg.contains("`environment`") && msg.contains("paper"),
            "{msg}"
        );
    }
}
