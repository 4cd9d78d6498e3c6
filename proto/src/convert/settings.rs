//! The typed wire forms of the settings inside an evaluation context: the simulation settings
//! ([`SimSettings`]) and the controller decoding ([`ControllerSpec`]). Incoming settings are
//! validated as the domain crates validate them; errors name the field.

use crate::v1 as pb;
use bha_evo::hyperneat::{
    HyperNeatSettings, MappingStyle, Point, Substrate, SubstrateActivation, SubstrateLayer,
    WeightMapping,
};
use bha_evo::{ControllerSettings, NetworkKind};
use bha_sim::{
    AmplitudeRule, ContactModel, Environment, Fluid, Horizon, PhaseUnit, Profile, SimError,
    SimSettings, TipRule, Wall,
};

use super::{invalid, WireError};
use bha_eval::ControllerSpec;

use pb::sim_settings as ss;
use pb::SimSettings as WireSimSettings;

// ---------------------------------------------------------------------------------------------
// Simulation settings

/// Builds settings of type `$ty` from `$src`: the fields that travel unchanged (numbers and
/// flags, listed once here for both directions) are copied, the others given.
macro_rules! with_plain_fields {
    ($ty:ident, $src:ident, $($field:ident: $value:expr),* $(,)?) => {
        $ty {
            dt_frac: $src.dt_frac,
            bond_damping_z: $src.bond_damping_z,
            col_damping_z: $src.col_damping_z,
            slow_damping_z: $src.slow_damping_z,
            self_collision: $src.self_collision,
            collision_horizon: $src.collision_horizon,
            temp_amp: $src.temp_amp,
            temp_base: $src.temp_base,
            temp_period_s: $src.temp_period_s,
            actuation_start_s: $src.actuation_start_s,
            reference_rounding: $src.reference_rounding,
            gravity: $src.gravity,
            grav_acc_m_s2: $src.grav_acc_m_s2,
            floor: $src.floor,
            min_temp_fact: $src.min_temp_fact,
            max_temp_fact: $src.max_temp_fact,
            trace_interval_s: $src.trace_interval_s,
            max_strain: $src.max_strain,
            fluid_drag_n_s_m: $src.fluid_drag_n_s_m,
            max_steps: $src.max_steps,
            $($field: $value,)*
        }
    };
}

/// The wire form of simulation settings.
pub(super) fn sim_settings_to_wire(s: &SimSettings) -> pb::SimSettings {
    with_plain_fields! { WireSimSettings, s,
        profile: match s.profile {
            Profile::Paper => ss::Profile::Paper,
            Profile::Physical => ss::Profile::Physical,
        } as i32,
        contact_model: match s.contact_model {
            ContactModel::Reference => ss::ContactModel::Reference,
            ContactModel::Physical => ss::ContactModel::Physical,
        } as i32,
        horizon: Some(match s.horizon {
            Horizon::StopTime { seconds } => ss::Horizon::StopTimeS(seconds),
            Horizon::Periods { count } => ss::Horizon::Periods(count),
        }),
        amplitude_rule: match s.amplitude_rule {
            AmplitudeRule::AmpMinusBase => ss::AmplitudeRule::AmpMinusBase,
            AmplitudeRule::AsWritten => ss::AmplitudeRule::AsWritten,
        } as i32,
        phase_unit: match s.phase_unit {
            PhaseUnit::Periods => ss::PhaseUnit::Periods,
            PhaseUnit::Radians => ss::PhaseUnit::Radians,
        } as i32,
        tip: match s.tip {
            TipRule::LastVoxel => ss::TipRule::LastVoxel,
            TipRule::FreeEndFaceMean => ss::TipRule::FreeEndFaceMean,
        } as i32,
        environment: environment_to_wire(&s.environment),
    }
}

/// The wire form of an environment: unset for none.
fn environment_to_wire(e: &Environment) -> Option<pb::Environment> {
    use pb::environment as env;
    (!e.is_none()).then(|| pb::Environment {
        fluid: e.fluid.map(|f| env::Fluid {
            density_kg_m3: f.density_kg_m3,
            viscosity_pa_s: f.viscosity_pa_s,
        }),
        wall: e.wall.map(|w| env::Wall {
            point_m: w.point_m.to_vec(),
            normal: w.normal.to_vec(),
            mu_static: w.mu_static,
            mu_kinetic: w.mu_kinetic,
        }),
        gravity: e.gravity,
    })
}

/// An environment from the wire (unset: none); its values are checked with the settings.
fn environment_from_wire(
    field: &str,
    e: Option<pb::Environment>,
) -> Result<Environment, WireError> {
    let Some(e) = e else {
        return Ok(Environment::none());
    };
    let xyz = |name: &str, v: &[f64]| -> Result<[f64; 3], WireError> {
        <[f64; 3]>::try_from(v).map_err(|_| {
            invalid(
                format!("{field}.wall.{name}"),
                format!("needs 3 values, got {}", v.len()),
            )
        })
    };
    let wall = match e.wall {
        None => None,
        Some(w) => Some(Wall {
            point_m: xyz("point_m", &w.point_m)?,
            normal: xyz("normal", &w.normal)?,
            mu_static: w.mu_static,
            mu_kinetic: w.mu_kinetic,
        }),
    };
    Ok(Environment {
        fluid: e.fluid.map(|f| Fluid {
            density_kg_m3: f.density_kg_m3,
            viscosity_pa_s: f.viscosity_pa_s,
        }),
        wall,
        gravity: e.gravity,
    })
}

/// Decodes a wire enum value, refusing unknown and unspecified values with the field's name.
fn wire_enum<E, T>(
    field: &str,
    value: i32,
    map: impl FnOnce(E) -> Option<T>,
) -> Result<T, WireError>
where
    E: TryFrom<i32>,
{
    E::try_from(value)
        .ok()
        .and_then(map)
        .ok_or_else(|| invalid(field, format!("{value} is not a known value")))
}

/// Simulation settings from the wire, validated by [`SimSettings::validate`].
pub(super) fn sim_settings_from_wire(s: Option<pb::SimSettings>) -> Result<SimSettings, WireError> {
    const F: &str = "context.settings";
    let s = s.ok_or_else(|| invalid(F, "no simulation settings set"))?;
    let field = |name: &str| format!("{F}.{name}");
    let settings = with_plain_fields! { SimSettings, s,
        profile: wire_enum(&field("profile"), s.profile, |p| match p {
            ss::Profile::Paper => Some(Profile::Paper),
            ss::Profile::Physical => Some(Profile::Physical),
            ss::Profile::Unspecified => None,
        })?,
        contact_model: wire_enum(&field("contact_model"), s.contact_model, |c| match c {
            ss::ContactModel::Reference => Some(ContactModel::Reference),
            ss::ContactModel::Physical => Some(ContactModel::Physical),
            ss::ContactModel::Unspecified => None,
        })?,
        horizon: match s.horizon {
            Some(ss::Horizon::StopTimeS(seconds)) => Horizon::StopTime { seconds },
            Some(ss::Horizon::Periods(count)) => Horizon::Periods { count },
            None => {
                return Err(invalid(
                    field("horizon"),
                    "neither stop_time_s nor periods set",
                ))
            }
        },
        amplitude_rule: wire_enum(&field("amplitude_rule"), s.amplitude_rule, |a| match a {
            ss::AmplitudeRule::AmpMinusBase => Some(AmplitudeRule::AmpMinusBase),
            ss::AmplitudeRule::AsWritten => Some(AmplitudeRule::AsWritten),
            ss::AmplitudeRule::Unspecified => None,
        })?,
        phase_unit: wire_enum(&field("phase_unit"), s.phase_unit, |p| match p {
            ss::PhaseUnit::Periods => Some(PhaseUnit::Periods),
            ss::PhaseUnit::Radians => Some(PhaseUnit::Radians),
            ss::PhaseUnit::Unspecified => None,
        })?,
        tip: wire_enum(&field("tip"), s.tip, |t| match t {
            ss::TipRule::LastVoxel => Some(TipRule::LastVoxel),
            ss::TipRule::FreeEndFaceMean => Some(TipRule::FreeEndFaceMean),
            ss::TipRule::Unspecified => None,
        })?,
        environment: environment_from_wire(&field("environment"), s.environment)?,
    };
    settings.validate().map_err(|e| match e {
        SimError::InvalidSettings {
            field: name,
            problem,
        } => invalid(field(name), problem),
        other => invalid(F, other.to_string()),
    })?;
    Ok(settings)
}

// ---------------------------------------------------------------------------------------------
// Controller decoding

fn network_to_wire(n: NetworkKind) -> pb::CppnNetwork {
    use pb::cppn_network::Kind;
    let (kind, ticks) = match n {
        NetworkKind::FeedForward => (Kind::FeedForward, 0),
        NetworkKind::Recurrent { ticks } => (Kind::Recurrent, ticks),
        NetworkKind::PaperFeedForward => (Kind::PaperFeedForward, 0),
    };
    pb::CppnNetwork {
        kind: kind as i32,
        ticks,
    }
}

fn network_from_wire(field: &str, n: Option<pb::CppnNetwork>) -> Result<NetworkKind, WireError> {
    use pb::cppn_network::Kind;
    let n = n.ok_or_else(|| invalid(field, "no network set"))?;
    let kind = wire_enum(&format!("{field}.kind"), n.kind, |k: Kind| Some(k))?;
    match kind {
        Kind::FeedForward => Ok(NetworkKind::FeedForward),
        Kind::PaperFeedForward => Ok(NetworkKind::PaperFeedForward),
        Kind::Recurrent if n.ticks >= 1 => Ok(NetworkKind::Recurrent { ticks: n.ticks }),
        Kind::Recurrent => Err(invalid(format!("{field}.ticks"), "must be at least 1")),
        Kind::Unspecified => Err(invalid(format!("{field}.kind"), "unspecified")),
    }
}

/// A clamp bound: finite and > 0 radians.
fn offset_bound(field: &str, v: f64) -> Result<f64, WireError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(
            field,
            format!("{v} is not a finite bound > 0 radians"),
        ))
    }
}

fn activation_to_wire(a: SubstrateActivation) -> pb::substrate::Activation {
    use pb::substrate::Activation as W;
    match a {
        SubstrateActivation::Relu => W::Relu,
        SubstrateActivation::Tanh => W::Tanh,
        SubstrateActivation::Sin => W::Sin,
        SubstrateActivation::Sigmoid => W::Sigmoid,
        SubstrateActivation::Identity => W::Identity,
    }
}

fn activation_from_wire(a: pb::substrate::Activation) -> SubstrateActivation {
    use pb::substrate::Activation as W;
    match a {
        W::Relu => SubstrateActivation::Relu,
        W::Tanh => SubstrateActivation::Tanh,
        W::Sin => SubstrateActivation::Sin,
        W::Sigmoid => SubstrateActivation::Sigmoid,
        W::Identity => SubstrateActivation::Identity,
    }
}

/// The wire form of a controller decoding.
pub(super) fn controller_to_wire(c: &ControllerSpec) -> pb::ControllerSpec {
    use pb::controller_spec::Kind;
    let kind = match c {
        ControllerSpec::Ga => Kind::Ga(pb::GaController {}),
        ControllerSpec::Neat(s) => Kind::Neat(pb::NeatController {
            network: Some(network_to_wire(s.network)),
            max_abs_offset: s.max_abs_offset,
        }),
        ControllerSpec::HyperNeat(h) => Kind::Hyperneat(pb::HyperNeatController {
            cppn: Some(network_to_wire(h.cppn)),
            substrate: Some(pb::Substrate {
                input_channels: h
                    .substrate
                    .input_channels()
                    .iter()
                    .map(|&c| c as u32)
                    .collect(),
                layers: h
                    .substrate
                    .layers()
                    .iter()
                    .map(|l| pb::SubstrateLayer {
                        neurons: l
                            .neurons
                            .iter()
                            .map(|p| pb::SubstratePoint { x: p.x, y: p.y })
                            .collect(),
                        sources: l.sources.iter().map(|&s| s as u32).collect(),
                    })
                    .collect(),
                activation: activation_to_wire(h.substrate.activation()) as i32,
            }),
            mapping: Some(pb::WeightMapping {
                link_threshold: h.mapping.link_threshold,
                max_weight: h.mapping.max_weight,
                max_bias: h.mapping.max_bias,
                style: match h.mapping.style {
                    MappingStyle::Continuous => pb::weight_mapping::Style::Continuous,
                    MappingStyle::PaperCode => pb::weight_mapping::Style::PaperCode,
                } as i32,
            }),
            offset_bound: h.offset_bound,
        }),
    };
    pb::ControllerSpec { kind: Some(kind) }
}

/// A controller decoding from the wire, validated as the designers validate it.
pub(super) fn controller_from_wire(
    c: Option<pb::ControllerSpec>,
) -> Result<ControllerSpec, WireError> {
    use pb::controller_spec::Kind;
    const F: &str = "context.controller";
    match c.and_then(|c| c.kind) {
        None => Err(invalid(F, "missing: no controller kind set")),
        Some(Kind::Ga(pb::GaController {})) => Ok(ControllerSpec::Ga),
        Some(Kind::Neat(n)) => Ok(ControllerSpec::Neat(ControllerSettings {
            network: network_from_wire(&format!("{F}.neat.network"), n.network)?,
            max_abs_offset: offset_bound(&format!("{F}.neat.max_abs_offset"), n.max_abs_offset)?,
        })),
        Some(Kind::Hyperneat(h)) => {
            let f = |name: &str| format!("{F}.hyperneat.{name}");
            let substrate = h
                .substrate
                .ok_or_else(|| invalid(f("substrate"), "not set"))?;
            let layers = substrate
                .layers
                .into_iter()
                .map(|l| SubstrateLayer {
                    neurons: l
                        .neurons
                        .into_iter()
                        .map(|p| Point::new(p.x, p.y))
                        .collect(),
                    sources: l.sources.into_iter().map(|s| s as usize).collect(),
                })
                .collect();
            let activation = wire_enum(&f("substrate.activation"), substrate.activation, |a| {
                Some(activation_from_wire(a))
            })?;
            let substrate = Substrate::new(
                substrate
                    .input_channels
                    .into_iter()
                    .map(|c| c as usize)
                    .collect(),
                layers,
            )
            .map_err(|e| invalid(f("substrate"), e.to_string()))?
            .with_activation(activation);
            let m = h.mapping.ok_or_else(|| invalid(f("mapping"), "not set"))?;
            let mapping = WeightMapping {
                link_threshold: m.link_threshold,
                max_weight: m.max_weight,
                max_bias: m.max_bias,
                style: wire_enum(&f("mapping.style"), m.style, |s| match s {
                    pb::weight_mapping::Style::Continuous => Some(MappingStyle::Continuous),
                    pb::weight_mapping::Style::PaperCode => Some(MappingStyle::PaperCode),
                    pb::weight_mapping::Style::Unspecified => None,
                })?,
            };
            mapping
                .validate()
                .map_err(|e| invalid(f("mapping"), e.to_string()))?;
            Ok(ControllerSpec::HyperNeat(Box::new(HyperNeatSettings {
                cppn: network_from_wire(&f("cppn"), h.cppn)?,
                substrate,
                mapping,
                offset_bound: offset_bound(&f("offset_bound"), h.offset_bound)?,
            })))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_round_trips_exactly() {
        let mut periods = SimSettings::physical();
        periods.horizon = Horizon::Periods { count: 3 };
        periods.gravity = true;
        periods.fluid_drag_n_s_m = 1e-4;
        let mut vessel = SimSettings::physical();
        vessel.environment = Environment::named("blood_vessel").unwrap();
        let mut tilted = SimSettings::physical();
        tilted.environment = Environment {
            fluid: None,
            wall: Some(Wall {
                point_m: [0.01, -0.02, 0.5],
                normal: [0.0, 0.3, 1.0],
                mu_static: 0.4,
                mu_kinetic: 0.4,
            }),
            gravity: false,
        };
        for s in [
            SimSettings::paper(),
            SimSettings::physical(),
            periods,
            vessel,
            tilted,
        ] {
            let back = sim_settings_from_wire(Some(sim_settings_to_wire(&s))).unwrap();
            assert_eq!(back, s);
        }
        let controllers = [
            ControllerSpec::Ga,
            ControllerSpec::Neat(ControllerSettings::paper()),
            ControllerSpec::Neat(ControllerSettings {
                network: NetworkKind::Recurrent { ticks: 4 },
                max_abs_offset: 1.5,
            }),
            ControllerSpec::HyperNeat(Box::new(HyperNeatSettings::paper())),
            ControllerSpec::HyperNeat(Box::new(HyperNeatSettings::paper_code())),
            ControllerSpec::HyperNeat(Box::new(HyperNeatSettings {
                substrate: Substrate::layered(&[8, 8], SubstrateActivation::Sin).unwrap(),
                ..HyperNeatSettings::paper()
            })),
        ];
        for c in controllers {
            let back = controller_from_wire(Some(controller_to_wire(&c))).unwrap();
            assert_eq!(back, c);
        }
    }

    #[test]
    fn bad_settings_are_named() {
        let err = |f: &dyn Fn(&mut pb::SimSettings)| {
            let mut w = sim_settings_to_wire(&SimSettings::paper());
            f(&mut w);
            sim_settings_from_wire(Some(w)).unwrap_err().to_string()
        };
        assert!(err(&|w| w.profile = 0).contains("context.settings.profile"));
        assert!(err(&|w| w.temp_period_s = 0.0).contains("context.settings.temp_period_s"));
        assert!(err(&|w| w.max_strain = f64::INFINITY).contains("context.settings.max_strain"));
        let vessel = |f: &dyn Fn(&mut pb::Environment)| {
            let mut s = SimSettings::physical();
            s.environment = Environment::named("blood_vessel").unwrap();
            let mut w = sim_settings_to_wire(&s);
            f(w.environment.as_mut().unwrap());
            sim_settings_from_wire(Some(w)).unwrap_err().to_string()
        };
        let short = vessel(&|e| {
            e.wall.as_mut().unwrap().normal.pop();
        });
        assert!(
            short.contains("context.settings.environment.wall.normal"),
            "{short}"
        );
        let thick = vessel(&|e| e.fluid.as_mut().unwrap().viscosity_pa_s = -1.0);
        assert!(
            thick.contains("environment.fluid.viscosity_pa_s"),
            "{thick}"
        );
        let paper = err(&|w| {
            w.environment = environment_to_wire(&Environment::named("water_tank").unwrap())
        });
        assert!(paper.contains("environment"), "{paper}");
        let bad_bound = pb::ControllerSpec {
            kind: Some(pb::controller_spec::Kind::Neat(pb::NeatController {
                network: Some(network_to_wire(NetworkKind::FeedForward)),
                max_abs_offset: f64::NAN,
            })),
        };
        let e = controller_from_wire(Some(bad_bound))
            .unwrap_err()
            .to_string();
        assert!(e.contains("context.controller.neat.max_abs_offset"), "{e}");
    }
}
