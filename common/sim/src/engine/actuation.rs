//! Actuation: each voxel's size is set directly from a sinusoid at the end of its Euler step,
//! using the time before the step (`CVXS_Voxel::getNewScale`, docs/design/physics.md section 2).

use crate::engine::lanes::Lane;
use crate::engine::math::REFERENCE_PI_F32;
use crate::settings::{PhaseUnit, SimSettings};

/// The waveform constants of one run.
#[derive(Clone, Copy, Debug)]
pub struct Actuation {
    /// 2π as the reference writes it (`2·3.1415926f`) or exactly.
    two_pi: f64,
    amplitude: f64,
    period: f64,
    phase_unit: PhaseUnit,
    start_s: f64,
    min_fact: f64,
    max_fact: f64,
    reference_rounding: bool,
}

impl Actuation {
    pub fn new(settings: &SimSettings) -> Self {
        let r = settings.reference_rounding;
        let round = |x: f64| if r { x as f32 as f64 } else { x };
        Actuation {
            two_pi: if r {
                (2.0f32 * REFERENCE_PI_F32) as f64
            } else {
                std::f64::consts::TAU
            },
            amplitude: round(settings.actuation_amplitude()),
            period: round(settings.temp_period_s),
            phase_unit: settings.phase_unit,
            start_s: settings.actuation_start_s,
            min_fact: settings.min_temp_fact,
            max_fact: settings.max_temp_fact,
            reference_rounding: r,
        }
    }

    /// The phase offset as the voxel stores it (`float` in the reference).
    pub fn stored_phase(&self, phase: f64) -> f64 {
        if self.reference_rounding {
            phase as f32 as f64
        } else {
            phase
        }
    }

    /// An upper bound on the size (m) a voxel of nominal size `nominal` and expansion
    /// coefficient `cte` reaches: the waveform's crest `(1 + δ + |cte·amplitude|)·nominal` (the
    /// size starts at `nominal` and a step never grows it past the waveform's value), a
    /// millionth above it for rounding.
    pub fn max_size(&self, cte: f64, nominal: f64) -> f64 {
        let crest = 1.0 + self.prenatal(nominal).abs() + (cte * self.amplitude).abs();
        crest * nominal * (1.0 + 1e-6)
    }

    /// The "prenatal" growth δ = float(L)/L − 1 of the reference (0 without its rounding).
    pub fn prenatal(&self, nominal: f64) -> f64 {
        if self.reference_rounding {
            (nominal as f32 as f64) / nominal - 1.0
        } else {
            0.0
        }
    }

    /// The waveform's state at time `t` (before the step), shared by every voxel.
    pub fn clock(&self, t: f64) -> Clock {
        Clock {
            started: t >= self.start_s,
            periods: t / self.period,
        }
    }

    /// The new size of a voxel with stored phase offset `phase` (`getNewScale`), given its
    /// last size; per lane in the batch engine (the voxel's constants are shared by the
    /// lanes). The waveform is the reference's sin(2π·(t/T + φ)) (periods) or sin(2π·t/T + φ)
    /// (radians), one sine per actuated voxel and step.
    #[inline(always)]
    pub fn new_scale<L: Lane>(
        &self,
        clock: &Clock,
        cte: f64,
        phase: L,
        nominal: f64,
        prenatal: f64,
        last: L,
    ) -> L {
        let max_scale = L::splat(self.max_fact * nominal);
        let min_scale = L::splat(self.min_fact * nominal);
        let this_cte = if clock.started { cte } else { 0.0 };
        let ctrl = if this_cte == 0.0 {
            L::splat(0.0)
        } else {
            let two_pi = L::splat(self.two_pi);
            let periods = L::splat(clock.periods);
            let angle = match self.phase_unit {
                PhaseUnit::Periods => two_pi * (periods + phase),
                PhaseUnit::Radians => two_pi * periods + phase,
            };
            L::splat(this_cte * self.amplitude) * angle.sin()
        };
        let scale = ctrl * L::splat(nominal) + L::splat((1.0 + prenatal) * nominal);
        let shrink_stop = L::and(scale.lt(last), scale.lt(min_scale));
        let scale = L::select(shrink_stop, last, scale);
        let grow_stop = L::and(scale.gt(last), scale.gt(max_scale));
        L::select(grow_stop, last, scale)
    }
}

/// The waveform at one time: whether actuation has started, and t/T.
#[derive(Clone, Copy, Debug)]
pub struct Clock {
    started: bool,
    periods: f64,
}
