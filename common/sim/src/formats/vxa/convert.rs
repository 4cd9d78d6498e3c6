//! Between the .vxa view of the settings ([`VxaSettings`]) and the engine's [`SimSettings`].

use super::VxaSettings;
use crate::settings::{Horizon, SimSettings};

impl VxaSettings {
    /// `preset` with the values this file sets: time step fraction, damping, self-collision and
    /// its horizon, the temperature (actuation) settings, trace interval, `MinTempFact`,
    /// actuation start, and gravity (`GravAcc` only when `GravEnabled`). A stop-time horizon takes
    /// the file's `StopConditionValue`; a horizon in actuation periods (the `physical` profile) is
    /// kept. The profile's switches (phase unit, amplitude rule, contact model, tip) stay the
    /// preset's.
    pub fn apply_to(&self, preset: &SimSettings) -> SimSettings {
        let horizon = match preset.horizon {
            Horizon::StopTime { .. } => Horizon::StopTime {
                seconds: self.stop_time_s,
            },
            periods @ Horizon::Periods { .. } => periods,
        };
        SimSettings {
            dt_frac: self.dt_frac,
            bond_damping_z: self.bond_damping_z,
            col_damping_z: self.col_damping_z,
            slow_damping_z: self.slow_damping_z,
            self_collision: self.self_collisions,
            collision_horizon: self.collision_horizon,
            horizon,
            temp_amp: self.temp_amp,
            temp_base: self.temp_base,
            temp_period_s: self.temp_period_s,
            actuation_start_s: self.actuation_start_s,
            gravity: self.gravity,
            grav_acc_m_s2: if self.gravity {
                self.grav_acc_m_s2
            } else {
                preset.grav_acc_m_s2
            },
            min_temp_fact: self.min_temp_fact,
            trace_interval_s: self.time_between_traces_s,
            ..preset.clone()
        }
    }

    /// The .vxa view of `settings`, for export. A horizon in periods is written as the stop time
    /// `count · TempPeriod`; gravity's acceleration is written only when gravity is on.
    pub fn from_sim(settings: &SimSettings) -> Self {
        let stop_time_s = match settings.horizon {
            Horizon::StopTime { seconds } => seconds,
            Horizon::Periods { count } => f64::from(count) * settings.temp_period_s,
        };
        VxaSettings {
            dt_frac: settings.dt_frac,
            bond_damping_z: settings.bond_damping_z,
            col_damping_z: settings.col_damping_z,
            slow_damping_z: settings.slow_damping_z,
            self_collisions: settings.self_collision,
            collision_horizon: settings.collision_horizon,
            stop_time_s,
            init_cm_time_s: 0.0,
            actuation_start_s: settings.actuation_start_s,
            min_temp_fact: settings.min_temp_fact,
            gravity: settings.gravity,
            grav_acc_m_s2: if settings.gravity {
                settings.grav_acc_m_s2
            } else {
                0.0
            },
            temp_amp: settings.temp_amp,
            temp_base: settings.temp_base,
            temp_period_s: settings.temp_period_s,
            time_between_traces_s: settings.trace_interval_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::Profile;

    #[test]
    fn the_paper_file_gives_the_paper_preset() {
        let paper = SimSettings::paper();
        assert_eq!(VxaSettings::paper().apply_to(&paper), paper);
        assert_eq!(VxaSettings::from_sim(&paper), VxaSettings::paper());
    }

    #[test]
    fn physical_keeps_its_switches_and_horizon() {
        let physical = SimSettings::physical();
        let mut file = VxaSettings::paper();
        file.stop_time_s = 1.5;
        file.temp_period_s = 0.5;
        let s = file.apply_to(&physical);
        assert_eq!(s.profile, Profile::Physical);
        assert_eq!(s.horizon, physical.horizon);
        assert_eq!(s.phase_unit, physical.phase_unit);
        assert_eq!(s.temp_period_s, 0.5);
        assert_eq!(VxaSettings::from_sim(&s).stop_time_s, 1.0);
    }

    #[test]
    fn gravity_acceleration_applies_only_when_enabled() {
        let mut file = VxaSettings::paper();
        file.grav_acc_m_s2 = -3.0;
        assert_eq!(
            file.apply_to(&SimSettings::paper()).grav_acc_m_s2,
            SimSettings::paper().grav_acc_m_s2
        );
        file.gravity = true;
        let s = file.apply_to(&SimSettings::paper());
        assert!(s.gravity);
        assert_eq!(s.grav_acc_m_s2, -3.0);
        assert_eq!(VxaSettings::from_sim(&s), file);
    }
}
