//! The elements the importer knows, section by section, and what each one means for the model.
//!
//! Every leaf element of a section must be listed here; anything else is an unknown setting. A
//! setting is either modelled (a number the importer keeps), a feature the engine does not model
//! (accepted only when it is off), or without effect on the model (display colours, output files,
//! parameters of features that are off), which is read and dropped.

use std::collections::BTreeMap;

use super::tree::Element;
use super::VxaError;

/// What an element means to the importer.
#[derive(Clone, Copy, Debug)]
pub(super) enum Kind {
    /// A modelled number; must be present.
    Number,
    /// A modelled number that may be absent.
    OptionalNumber,
    /// A text value; must be present.
    Text,
    /// A feature the engine does not model: absent, or equal to `value`.
    Off { value: f64, reason: &'static str },
    /// A mode the engine requires: present and equal to `value`.
    Required { value: f64, reason: &'static str },
    /// A leaf without effect on the model.
    Ignored,
    /// A subtree without effect on the model.
    IgnoredTree,
}

use Kind::{Ignored, IgnoredTree, Number, OptionalNumber, Text};

const fn off(reason: &'static str) -> Kind {
    Kind::Off { value: 0.0, reason }
}

const NOT_MODELLED: &str = "the engine does not model this feature; it must be 0";

/// `VXA/Simulator`.
pub(super) const SIMULATOR: &[(&str, Kind)] = &[
    (
        "Integration/Integrator",
        Kind::Required {
            value: 0.0,
            reason: "only the Euler integrator (0) is modelled",
        },
    ),
    ("Integration/DtFrac", Number),
    ("Damping/BondDampingZ", Number),
    ("Damping/ColDampingZ", Number),
    ("Damping/SlowDampingZ", Number),
    ("Collisions/SelfColEnabled", Number),
    ("Collisions/ColSystem", OptionalNumber),
    ("Collisions/CollisionHorizon", Number),
    (
        "Features/MaxVelLimitEnabled",
        off("a voxel speed limit is not modelled; it must be 0"),
    ),
    (
        "Features/BlendingEnabled",
        off("material blending is not modelled; it must be 0"),
    ),
    ("Features/FluidDampEnabled", off(NOT_MODELLED)),
    ("Features/PoissonKickBackEnabled", off(NOT_MODELLED)),
    ("Features/EnforceLatticeEnabled", off(NOT_MODELLED)),
    (
        "Features/VolumeEffectsEnabled",
        off("volume (Poisson) effects are not modelled; it must be 0"),
    ),
    ("SurfMesh", IgnoredTree),
    (
        "StopCondition/StopConditionType",
        Kind::Required {
            value: 2.0,
            reason: "only a stop after a simulated time (2) is modelled",
        },
    ),
    ("StopCondition/StopConditionValue", Number),
    ("StopCondition/InitCmTime", OptionalNumber),
    ("StopCondition/ActuationStartTime", OptionalNumber),
    ("EquilibriumMode/EquilibriumModeEnabled", off(NOT_MODELLED)),
    ("GA", IgnoredTree),
    ("MinTempFact", Number),
    ("MaxTempFactChange", Ignored),
    ("DampEvolvedStiffness", Ignored),
    ("MaxStiffnessChange", Ignored),
    ("MinElasticMod", Ignored),
    ("MaxElasticMod", Ignored),
    ("ErrorThreshold", Ignored),
    ("ThresholdTime", Ignored),
    ("MaxKP", Ignored),
    ("MaxKI", Ignored),
    ("MaxANTIWINDUP", Ignored),
];

/// `VXA/Environment` (its `Boundary_Conditions` are read with [`FREGION`]).
pub(super) const ENVIRONMENT: &[(&str, Kind)] = &[
    ("Boundary_Conditions", IgnoredTree),
    ("Gravity/GravEnabled", Number),
    ("Gravity/GravAcc", Number),
    (
        "Gravity/FloorEnabled",
        off("the floor is not modelled; it must be 0"),
    ),
    ("Gravity/FloorSlope", Ignored),
    (
        "Thermal/TempEnabled",
        Kind::Required {
            value: 1.0,
            reason: "actuation is temperature-driven; it must be 1",
        },
    ),
    ("Thermal/TempAmp", Number),
    ("Thermal/TempBase", Number),
    (
        "Thermal/VaryTempEnabled",
        Kind::Required {
            value: 1.0,
            reason: "actuation is a varying temperature; it must be 1",
        },
    ),
    ("Thermal/TempPeriod", Number),
    ("LightSource", IgnoredTree),
    (
        "RegenerationModel/TiltVectorsUpdatesPerTempCycle",
        off(NOT_MODELLED),
    ),
    (
        "RegenerationModel/RegenerationModelUpdatesPerTempCycle",
        off(NOT_MODELLED),
    ),
    ("RegenerationModel/NumHiddenRegenerationNeurons", Ignored),
    ("RegenerationModel/RegenerationModelInputBias", Ignored),
    (
        "ForwardModel/ForwardModelUpdatesPerTempCycle",
        off(NOT_MODELLED),
    ),
    (
        "Controller/ControllerUpdatesPerTempCycle",
        off(NOT_MODELLED),
    ),
    ("Signaling/SignalingUpdatesPerTempCycle", off(NOT_MODELLED)),
    ("Signaling/DepolarizationsPerTempCycle", Ignored),
    ("Signaling/RepolarizationsPerTempCycle", Ignored),
    (
        "GrowthAmplitude",
        off("growth is not modelled; it must be 0"),
    ),
    ("GrowthSpeedLimit", Ignored),
    ("GreedyGrowth", off("growth is not modelled; it must be 0")),
    ("GreedyThreshold", Ignored),
    ("TimeBetweenTraces", Number),
    ("SavePassiveData", Ignored),
    (
        "StickyFloor",
        off("the floor is not modelled; it must be 0"),
    ),
    ("BlockPushing", off(NOT_MODELLED)),
    ("BlockMaterial", Ignored),
    (
        "ContractOnly",
        off("actuation is a full sine; it must be 0"),
    ),
    ("ExpandOnly", off("actuation is a full sine; it must be 0")),
    ("FallingProhibited", off(NOT_MODELLED)),
    (
        "FluidEnvironment",
        off("the fluid environment is not modelled; it must be 0"),
    ),
    ("AggregateDragCoefficient", Ignored),
];

/// `VXA/VXC/Lattice`.
pub(super) const LATTICE: &[(&str, Kind)] = &[
    ("Lattice_Dim", Number),
    (
        "X_Dim_Adj",
        Kind::Required {
            value: 1.0,
            reason: "only cubic voxels are modelled; it must be 1",
        },
    ),
    (
        "Y_Dim_Adj",
        Kind::Required {
            value: 1.0,
            reason: "only cubic voxels are modelled; it must be 1",
        },
    ),
    (
        "Z_Dim_Adj",
        Kind::Required {
            value: 1.0,
            reason: "only cubic voxels are modelled; it must be 1",
        },
    ),
    (
        "X_Line_Offset",
        off("only a cubic lattice is modelled; it must be 0"),
    ),
    (
        "Y_Line_Offset",
        off("only a cubic lattice is modelled; it must be 0"),
    ),
    (
        "X_Layer_Offset",
        off("only a cubic lattice is modelled; it must be 0"),
    ),
    (
        "Y_Layer_Offset",
        off("only a cubic lattice is modelled; it must be 0"),
    ),
];

/// `VXA/VXC/Voxel`.
pub(super) const VOXEL: &[(&str, Kind)] = &[
    ("Vox_Name", Text),
    (
        "X_Squeeze",
        Kind::Required {
            value: 1.0,
            reason: "only full cubes are modelled; it must be 1",
        },
    ),
    (
        "Y_Squeeze",
        Kind::Required {
            value: 1.0,
            reason: "only full cubes are modelled; it must be 1",
        },
    ),
    (
        "Z_Squeeze",
        Kind::Required {
            value: 1.0,
            reason: "only full cubes are modelled; it must be 1",
        },
    ),
];

/// `VXA/VXC/Palette/Material`.
pub(super) const MATERIAL: &[(&str, Kind)] = &[
    (
        "MatType",
        Kind::Required {
            value: 0.0,
            reason: "only basic materials (0) are modelled",
        },
    ),
    ("Name", Text),
    ("Display", IgnoredTree),
    (
        "Mechanical/MatModel",
        Kind::Required {
            value: 0.0,
            reason: "only the linear elastic material model (0) is modelled",
        },
    ),
    ("Mechanical/Elastic_Mod", Number),
    ("Mechanical/Plastic_Mod", Ignored),
    ("Mechanical/Yield_Stress", Ignored),
    (
        "Mechanical/FailModel",
        off("material failure is not modelled; it must be 0"),
    ),
    ("Mechanical/Fail_Stress", Ignored),
    ("Mechanical/Fail_Strain", Ignored),
    ("Mechanical/Density", Number),
    ("Mechanical/Poissons_Ratio", Number),
    ("Mechanical/CTE", Number),
    ("Mechanical/uStatic", Number),
    ("Mechanical/uDynamic", Number),
];

/// `VXA/Environment/Boundary_Conditions/FRegion`.
pub(super) const FREGION: &[(&str, Kind)] = &[
    (
        "PrimType",
        Kind::Required {
            value: 0.0,
            reason: "only box regions (0) are modelled",
        },
    ),
    ("X", Number),
    ("Y", Number),
    ("Z", Number),
    ("dX", Number),
    ("dY", Number),
    ("dZ", Number),
    ("Radius", Ignored),
    ("R", Ignored),
    ("G", Ignored),
    ("B", Ignored),
    ("alpha", Ignored),
    ("DofFixed", Number),
    ("ForceX", Number),
    ("ForceY", Number),
    ("ForceZ", Number),
    ("TorqueX", Number),
    ("TorqueY", Number),
    ("TorqueZ", Number),
    (
        "DisplaceX",
        off("prescribed displacements are not modelled; it must be 0"),
    ),
    (
        "DisplaceY",
        off("prescribed displacements are not modelled; it must be 0"),
    ),
    (
        "DisplaceZ",
        off("prescribed displacements are not modelled; it must be 0"),
    ),
    (
        "AngDisplaceX",
        off("prescribed rotations are not modelled; it must be 0"),
    ),
    (
        "AngDisplaceY",
        off("prescribed rotations are not modelled; it must be 0"),
    ),
    (
        "AngDisplaceZ",
        off("prescribed rotations are not modelled; it must be 0"),
    ),
];

/// The leaf values of one section, by schema key, with their lines.
pub(super) struct Section {
    base: String,
    leaves: BTreeMap<&'static str, (String, usize)>,
}

/// Parses a number as the reference engine's `atof` would accept it, but strictly: the whole
/// (trimmed) text must be a number.
pub(super) fn parse_number(text: &str, path: &str, line: usize) -> Result<f64, VxaError> {
    let value: f64 = text.trim().parse().map_err(|_| VxaError::NotANumber {
        line,
        path: path.to_owned(),
        value: text.to_owned(),
    })?;
    if !value.is_finite() {
        return Err(VxaError::NotFinite {
            line,
            path: path.to_owned(),
            value: text.to_owned(),
        });
    }
    Ok(value)
}

impl Section {
    /// Reads `element` (at path `base`) against `schema`: every leaf must be known, features the
    /// engine does not model must be off, required modes on.
    pub fn read(
        element: &Element,
        base: &str,
        schema: &[(&'static str, Kind)],
    ) -> Result<Self, VxaError> {
        let mut section = Section {
            base: base.to_owned(),
            leaves: BTreeMap::new(),
        };
        section.walk(element, "", schema)?;
        for &(key, kind) in schema {
            let path = section.path(key);
            match (kind, section.leaves.get(key)) {
                (
                    Kind::Off { value, reason } | Kind::Required { value, reason },
                    Some((text, line)),
                ) if parse_number(text, &path, *line)? != value => {
                    return Err(VxaError::Unsupported {
                        line: *line,
                        path,
                        value: text.clone(),
                        reason: reason.to_owned(),
                    });
                }
                (Kind::Required { .. } | Kind::Number | Kind::Text, None) => {
                    return Err(VxaError::Missing { path });
                }
                _ => {}
            }
        }
        Ok(section)
    }

    fn walk(
        &mut self,
        element: &Element,
        prefix: &str,
        schema: &[(&'static str, Kind)],
    ) -> Result<(), VxaError> {
        for child in &element.children {
            let rel = if prefix.is_empty() {
                child.name.clone()
            } else {
                format!("{prefix}/{}", child.name)
            };
            match schema.iter().find(|(key, _)| *key == rel) {
                Some((_, Kind::IgnoredTree)) => {}
                Some(&(key, _)) => {
                    if !child.children.is_empty() {
                        return Err(VxaError::Unknown {
                            line: child.children[0].line,
                            path: self.path(&format!("{rel}/{}", child.children[0].name)),
                        });
                    }
                    if self
                        .leaves
                        .insert(key, (child.text.clone(), child.line))
                        .is_some()
                    {
                        return Err(VxaError::Duplicate {
                            line: child.line,
                            path: self.path(key),
                        });
                    }
                }
                None if schema
                    .iter()
                    .any(|(key, _)| key.starts_with(&format!("{rel}/"))) =>
                {
                    self.walk(child, &rel, schema)?;
                }
                None => {
                    return Err(VxaError::Unknown {
                        line: child.line,
                        path: self.path(&rel),
                    })
                }
            }
        }
        Ok(())
    }

    /// The full path of `key`.
    pub fn path(&self, key: &str) -> String {
        format!("{}/{key}", self.base)
    }

    /// The line of `key` (or 0 if absent).
    pub fn line(&self, key: &str) -> usize {
        self.leaves.get(key).map_or(0, |(_, line)| *line)
    }

    /// A number (present: the schema made sure of that for [`Kind::Number`]).
    pub fn number(&self, key: &str) -> Result<f64, VxaError> {
        self.optional_number(key)?.ok_or_else(|| VxaError::Missing {
            path: self.path(key),
        })
    }

    /// A number that may be absent.
    pub fn optional_number(&self, key: &str) -> Result<Option<f64>, VxaError> {
        self.leaves
            .get(key)
            .map(|(text, line)| parse_number(text, &self.path(key), *line))
            .transpose()
    }

    /// A number that must satisfy `accepts`, else an [`VxaError::OutOfRange`] with `problem`.
    pub fn number_in(
        &self,
        key: &str,
        accepts: impl Fn(f64) -> bool,
        problem: &'static str,
    ) -> Result<f64, VxaError> {
        let value = self.number(key)?;
        if accepts(value) {
            Ok(value)
        } else {
            Err(VxaError::OutOfRange {
                line: self.line(key),
                path: self.path(key),
                value: value.to_string(),
                problem,
            })
        }
    }

    /// A 0/1 switch.
    pub fn flag(&self, key: &str) -> Result<bool, VxaError> {
        Ok(self.number_in(key, |v| v == 0.0 || v == 1.0, "must be 0 or 1")? == 1.0)
    }

    /// A text value.
    pub fn text(&self, key: &str) -> Result<&str, VxaError> {
        self.leaves
            .get(key)
            .map(|(text, _)| text.as_str())
            .ok_or_else(|| VxaError::Missing {
                path: self.path(key),
            })
    }
}
