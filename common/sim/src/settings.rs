//! Every numeric setting of a simulation, in one typed struct with named presets.
//!
//! [`SimSettings::paper`] holds the values of `reference/base_controller.vxa` read the way the
//! reference engine reads them; [`SimSettings::physical`] switches off the reference artefacts
//! (docs/design/physics.md, section 11). The worker receives these settings over the wire, so the struct
//! is serde (de)serialisable and [`SimSettings::validate`] rejects anything non-finite or out of
//! range with the field's name.

use serde::{Deserialize, Serialize};

use crate::environment::Environment;
use crate::error::SimError;

/// Which model a simulation follows (see `docs/design/physics.md`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Profile {
    /// The reference engine of the paper, artefacts included (sections 0-10).
    Paper,
    /// The same engine without the artefacts: measures real bending (section 11).
    Physical,
}

impl Profile {
    /// Every profile.
    pub const ALL: &'static [Profile] = &[Profile::Paper, Profile::Physical];

    /// One line on the profile.
    pub fn summary(self) -> &'static str {
        match self {
            Profile::Paper => "The paper's reference engine, artefacts included.",
            Profile::Physical => {
                "Real bending: radians, no rest-state contacts, whole actuation periods."
            }
        }
    }

    /// The lower-case name used on the command line and in result metadata.
    pub fn name(self) -> &'static str {
        match self {
            Profile::Paper => "paper",
            Profile::Physical => "physical",
        }
    }
}

impl std::fmt::Display for Profile {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Profile {
    type Err = SimError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match Profile::ALL.iter().find(|p| p.name() == s) {
            Some(&p) => Ok(p),
            None => Err(SimError::InvalidSettings {
                field: "profile",
                problem: format!("unknown profile {s:?} (expected \"paper\" or \"physical\")"),
            }),
        }
    }
}

/// The command line's `--profile` values: [`Profile::name`], [`Profile::summary`] as help.
#[cfg(feature = "clap")]
impl clap::ValueEnum for Profile {
    fn value_variants<'a>() -> &'a [Self] {
        Profile::ALL
    }

    fn to_possible_value(&self) -> Option<clap::builder::PossibleValue> {
        Some(clap::builder::PossibleValue::new(self.name()).help(self.summary()))
    }
}

/// How a voxel's phase offset φ enters the actuation waveform.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PhaseUnit {
    /// Fractions of a period: `sin(2π (t/T + φ))`, the reference engine's reading of the file.
    Periods,
    /// Radians: `sin(2π t/T + φ)`, as the paper's text intends.
    Radians,
}

/// Which amplitude the actuation uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum AmplitudeRule {
    /// `TempAmp − TempBase` (the reference engine's quirk: 14.47 for the paper's file).
    AmpMinusBase,
    /// `TempAmp` as written.
    AsWritten,
}

/// The self-collision (contact) model.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactModel {
    /// The reference rule: contact distance 1.5 voxels, exclusion of voxels within 3 bond hops,
    /// the first voxel's size used twice in the candidate test, no damping (repels edge-touching
    /// voxels at rest).
    Reference,
    /// Contact distance 1 voxel, excluding bonded and diagonal lattice neighbours, damped by
    /// `col_damping_z`: no force at rest.
    Physical,
}

/// Which point is the "tip" whose displacement is the fitness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TipRule {
    /// The last voxel in array order (the (19,7,7) corner for the catheters), between the first
    /// and the last trace entries, as the authors' fitness does.
    LastVoxel,
    /// The mean position of the voxels of the free-end face (x = max), between the state before
    /// the first step and the state after the last step.
    FreeEndFaceMean,
}

/// When the simulation stops.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Horizon {
    /// Step until the simulated time exceeds `seconds` (the reference `SC_MAX_SIM_TIME`).
    StopTime {
        /// Stop time, in s.
        seconds: f64,
    },
    /// Run the whole number of steps nearest to `count · temp_period_s / dt`, i.e. `count`
    /// actuation periods.
    Periods {
        /// Number of actuation periods (≥ 1).
        count: u32,
    },
}

/// All settings of one simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimSettings {
    /// The model variant (recorded in every result).
    pub profile: Profile,
    /// Fraction of the stability limit used as time step (`DtFrac`, dimensionless, (0, 1]).
    pub dt_frac: f64,
    /// Bond damping ratio ζ_b (`BondDampingZ`, dimensionless, ≥ 0).
    pub bond_damping_z: f64,
    /// Collision damping ratio (`ColDampingZ`, dimensionless, ≥ 0): floor contact in both
    /// profiles, self-contact in the physical contact model.
    pub col_damping_z: f64,
    /// Damping ratio of the "slow" damping to ground (`SlowDampingZ`, dimensionless, ≥ 0).
    pub slow_damping_z: f64,
    /// Self-collision on or off (`SelfColEnabled`).
    pub self_collision: bool,
    /// The contact model used when `self_collision` is on.
    pub contact_model: ContactModel,
    /// Collision horizon H in voxel lengths (`CollisionHorizon`, ≥ 1): candidate pairs lie within
    /// 1.5·H voxels, the reference excludes ⌊1.5·H⌋ bond hops, and the pair list is rebuilt when
    /// the accumulated maximum displacement exceeds (H − 1)/2 voxels.
    pub collision_horizon: f64,
    /// When to stop.
    pub horizon: Horizon,
    /// `TempAmp` of the .vxa (temperature units; with the CTE it gives the strain amplitude).
    pub temp_amp: f64,
    /// `TempBase` of the .vxa (temperature units).
    pub temp_base: f64,
    /// Which amplitude the actuation uses.
    pub amplitude_rule: AmplitudeRule,
    /// Actuation period T (`TempPeriod`), in s (> 0).
    pub temp_period_s: f64,
    /// How phase offsets are read.
    pub phase_unit: PhaseUnit,
    /// Actuation starts at this time (`ActuationStartTime`), in s (≥ 0).
    pub actuation_start_s: f64,
    /// Reproduce the reference engine's `float` storage: phase offset, amplitude, period and the
    /// initial voxel size are rounded to f32 (the last one gives every voxel a "prenatal" growth
    /// δ = float(L)/L − 1 ≈ 1.5e-8), and 2π is `2·3.1415926f`; the rotations use libm's acos,
    /// sin and cos in the reference's formulas. Off, nothing is rounded and the rotations use the
    /// engine's own arccosine (within 2 ulp of libm's) and half-angle identities
    /// (docs/design/physics.md, section 11).
    pub reference_rounding: bool,
    /// Gravity on or off.
    pub gravity: bool,
    /// Gravitational acceleration along z, in m/s² (negative pulls down).
    pub grav_acc_m_s2: f64,
    /// A floor at z = 0 (frictionless, normal stiffness of the voxel, damped by `col_damping_z`).
    pub floor: bool,
    /// A voxel's size may not shrink below this fraction of L (`MinTempFact`, (0, 1]).
    pub min_temp_fact: f64,
    /// A voxel's size may not grow above this multiple of L (≥ 1; the reference uses 3).
    pub max_temp_fact: f64,
    /// Minimum time between two trace entries (`TimeBetweenTraces`), in s (> 0).
    pub trace_interval_s: f64,
    /// A bond strain above this marks the run as diverged (dimensionless, > 0; reference 100).
    pub max_strain: f64,
    /// Linear fluid drag on every free voxel, F = −c·v, in N·s/m per voxel (≥ 0; 0 = off).
    pub fluid_drag_n_s_m: f64,
    /// Which point is the tip.
    pub tip: TipRule,
    /// Upper bound on the number of steps, so that a bad setting cannot run forever (≥ 1).
    pub max_steps: u64,
    /// The fluid, wall and gravity around the body ([`Environment`]; none in both presets, and
    /// only none in the `paper` profile). Left out of the serialised form when none, so settings
    /// without an environment read and write as they always did.
    #[serde(default, skip_serializing_if = "Environment::is_none")]
    pub environment: Environment,
}

impl Default for SimSettings {
    fn default() -> Self {
        SimSettings::paper()
    }
}

impl SimSettings {
    /// The reference engine with the settings of `reference/base_controller.vxa`
    /// (docs/design/physics.md, sections 0-10). Reproduces `reference/conformance.json`.
    pub fn paper() -> Self {
        SimSettings {
            profile: Profile::Paper,
            dt_frac: 0.9,
            bond_damping_z: 1.0,
            col_damping_z: 0.8,
            slow_damping_z: 0.01,
            self_collision: true,
            contact_model: ContactModel::Reference,
            collision_horizon: 2.0,
            horizon: Horizon::StopTime { seconds: 0.07 },
            temp_amp: 39.4714242553,
            temp_base: 25.0,
            amplitude_rule: AmplitudeRule::AmpMinusBase,
            temp_period_s: 0.25,
            phase_unit: PhaseUnit::Periods,
            actuation_start_s: 0.0,
            reference_rounding: true,
            gravity: false,
            grav_acc_m_s2: -9.81,
            floor: false,
            min_temp_fact: 0.1,
            max_temp_fact: 3.0,
            trace_interval_s: 0.01,
            max_strain: 100.0,
            fluid_drag_n_s_m: 0.0,
            tip: TipRule::LastVoxel,
            max_steps: 10_000_000,
            environment: Environment::none(),
        }
    }

    /// The same engine without the reference artefacts (docs/design/physics.md, section 11): phase in
    /// radians, amplitude `TempAmp` as written, the physical contact model, a horizon of two
    /// actuation periods, the free-end-face tip, no f32 rounding. Gravity and drag stay off.
    pub fn physical() -> Self {
        SimSettings {
            profile: Profile::Physical,
            contact_model: ContactModel::Physical,
            horizon: Horizon::Periods { count: 2 },
            amplitude_rule: AmplitudeRule::AsWritten,
            phase_unit: PhaseUnit::Radians,
            reference_rounding: false,
            tip: TipRule::FreeEndFaceMean,
            ..SimSettings::paper()
        }
    }

    /// The preset of a profile.
    pub fn for_profile(profile: Profile) -> Self {
        match profile {
            Profile::Paper => SimSettings::paper(),
            Profile::Physical => SimSettings::physical(),
        }
    }

    /// The actuation amplitude (temperature units) after the amplitude rule.
    pub fn actuation_amplitude(&self) -> f64 {
        match self.amplitude_rule {
            AmplitudeRule::AmpMinusBase => self.temp_amp - self.temp_base,
            AmplitudeRule::AsWritten => self.temp_amp,
        }
    }

    /// Gravity acts: the `gravity` switch or the environment's.
    pub fn gravity_on(&self) -> bool {
        self.gravity || self.environment.gravity
    }

    /// Check every field: finite numbers and sensible ranges. The error names the field.
    pub fn validate(&self) -> Result<(), SimError> {
        fn bad(field: &'static str, problem: impl Into<String>) -> SimError {
            SimError::InvalidSettings {
                field,
                problem: problem.into(),
            }
        }
        let finite: [(&'static str, f64); 14] = [
            ("dt_frac", self.dt_frac),
            ("bond_damping_z", self.bond_damping_z),
            ("col_damping_z", self.col_damping_z),
            ("slow_damping_z", self.slow_damping_z),
            ("collision_horizon", self.collision_horizon),
            ("temp_amp", self.temp_amp),
            ("temp_base", self.temp_base),
            ("temp_period_s", self.temp_period_s),
            ("actuation_start_s", self.actuation_start_s),
            ("grav_acc_m_s2", self.grav_acc_m_s2),
            ("min_temp_fact", self.min_temp_fact),
            ("max_temp_fact", self.max_temp_fact),
            ("trace_interval_s", self.trace_interval_s),
            ("max_strain", self.max_strain),
        ];
        for (field, value) in finite {
            if !value.is_finite() {
                return Err(bad(field, format!("must be a finite number, got {value}")));
            }
        }
        if !self.fluid_drag_n_s_m.is_finite() || self.fluid_drag_n_s_m < 0.0 {
            return Err(bad(
                "fluid_drag_n_s_m",
                format!("must be finite and ≥ 0, got {}", self.fluid_drag_n_s_m),
            ));
        }
        if !(self.dt_frac > 0.0 && self.dt_frac <= 1.0) {
            return Err(bad(
                "dt_frac",
                format!("must be in (0, 1], got {}", self.dt_frac),
            ));
        }
        for (field, value) in [
            ("bond_damping_z", self.bond_damping_z),
            ("col_damping_z", self.col_damping_z),
            ("slow_damping_z", self.slow_damping_z),
            ("actuation_start_s", self.actuation_start_s),
        ] {
            if value < 0.0 {
                return Err(bad(field, format!("must be ≥ 0, got {value}")));
            }
        }
        if self.collision_horizon < 1.0 {
            return Err(bad(
                "collision_horizon",
                format!("must be ≥ 1 voxel length, got {}", self.collision_horizon),
            ));
        }
        if self.temp_period_s <= 0.0 {
            return Err(bad(
                "temp_period_s",
                format!("must be > 0 s, got {}", self.temp_period_s),
            ));
        }
        if !(self.min_temp_fact > 0.0 && self.min_temp_fact <= 1.0) {
            return Err(bad(
                "min_temp_fact",
                format!("must be in (0, 1], got {}", self.min_temp_fact),
            ));
        }
        if self.max_temp_fact < 1.0 {
            return Err(bad(
                "max_temp_fact",
                format!("must be ≥ 1, got {}", self.max_temp_fact),
            ));
        }
        if self.trace_interval_s <= 0.0 {
            return Err(bad(
                "trace_interval_s",
                format!("must be > 0 s, got {}", self.trace_interval_s),
            ));
        }
        if self.max_strain <= 0.0 {
            return Err(bad(
                "max_strain",
                format!("must be > 0, got {}", self.max_strain),
            ));
        }
        if self.max_steps == 0 {
            return Err(bad("max_steps", "must be ≥ 1"));
        }
        match self.horizon {
            Horizon::StopTime { seconds } => {
                if !seconds.is_finite() || seconds <= 0.0 {
                    return Err(bad(
                        "horizon.seconds",
                        format!("must be a finite time > 0 s, got {seconds}"),
                    ));
                }
            }
            Horizon::Periods { count } => {
                if count == 0 {
                    return Err(bad("horizon.count", "must be ≥ 1 actuation period"));
                }
            }
        }
        self.environment.validate(self.profile)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_are_valid() {
        SimSettings::paper().validate().unwrap();
        SimSettings::physical().validate().unwrap();
        assert_eq!(
            SimSettings::for_profile(Profile::Physical).profile,
            Profile::Physical
        );
    }

    #[test]
    fn paper_amplitude_is_amp_minus_base() {
        let s = SimSettings::paper();
        assert!((s.actuation_amplitude() - 14.4714242553).abs() < 1e-12);
        assert_eq!(SimSettings::physical().actuation_amplitude(), 39.4714242553);
    }

    #[test]
    fn validate_names_the_field() {
        let mut s = SimSettings::paper();
        s.dt_frac = f64::NAN;
        let msg = s.validate().unwrap_err().to_string();
        assert!(msg.contains("dt_frac"), "{msg}");
        let mut s = SimSettings::physical();
        s.horizon = Horizon::Periods { count: 0 };
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("horizon.count"));
        let mut s = SimSettings::paper();
        s.temp_period_s = 0.0;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("temp_period_s"));
    }

    #[test]
    fn serde_round_trip_and_unknown_fields() {
        let s = SimSettings::physical();
        let text = serde_json::to_string(&s).unwrap();
        let back: SimSettings = serde_json::from_str(&text).unwrap();
        assert_eq!(back, s);
        let mut value: serde_json::Value = serde_json::from_str(&text).unwrap();
        value["no_such_field"] = serde_json::json!(1);
        assert!(serde_json::from_value::<SimSettings>(value).is_err());
    }
}
