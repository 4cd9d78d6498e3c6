//! Initialisation and mutation of gene attributes, with neat-python 0.93's exact probability
//! semantics (docs/design/evolution.md §8.3), including the RNG draws it makes even when a rate is 0.

use rand::{Rng, RngExt};
use rand_distr::StandardNormal;

use crate::config::{
    BoolAttributeConfig, BoolDefault, ChoiceAttributeConfig, FloatAttributeConfig, InitType,
};

/// Python's `random.gauss(mean, stdev)`: one standard-normal draw, scaled.
pub(crate) fn gauss<R: Rng + ?Sized>(rng: &mut R, mean: f64, stdev: f64) -> f64 {
    let z: f64 = rng.sample(StandardNormal);
    mean + z * stdev
}

/// Python's `random.random()`.
pub(crate) fn random<R: Rng + ?Sized>(rng: &mut R) -> f64 {
    rng.random::<f64>()
}

/// Python's `random.choice(seq)` for a non-empty sequence of length `len`: an index.
pub(crate) fn choice<R: Rng + ?Sized>(rng: &mut R, len: usize) -> usize {
    rng.random_range(0..len)
}

impl FloatAttributeConfig {
    /// `max(min_value, min(max_value, v))`.
    pub fn clamp(&self, v: f64) -> f64 {
        let v = if self.max_value < v {
            self.max_value
        } else {
            v
        };
        if self.min_value > v {
            self.min_value
        } else {
            v
        }
    }

    /// A fresh initial value.
    pub fn init<R: Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        match self.init_type {
            InitType::Gaussian => self.clamp(gauss(rng, self.init_mean, self.init_stdev)),
            InitType::Uniform => {
                let lo = self.min_value.max(self.init_mean - 2.0 * self.init_stdev);
                let hi = self.max_value.min(self.init_mean + 2.0 * self.init_stdev);
                lo + (hi - lo) * random(rng)
            }
        }
    }

    /// One mutation call: `r < mutate_rate` perturbs, `r < mutate_rate + replace_rate`
    /// re-initialises, otherwise the value is kept. The draw of `r` always happens.
    pub fn mutate<R: Rng + ?Sized>(&self, v: f64, rng: &mut R) -> f64 {
        let r = random(rng);
        if r < self.mutate_rate {
            return self.clamp(v + gauss(rng, 0.0, self.mutate_power));
        }
        if r < self.replace_rate + self.mutate_rate {
            return self.init(rng);
        }
        v
    }
}

impl BoolAttributeConfig {
    /// A fresh initial value.
    pub fn init<R: Rng + ?Sized>(&self, rng: &mut R) -> bool {
        match self.default {
            BoolDefault::True => true,
            BoolDefault::False => false,
            BoolDefault::Random => random(rng) < 0.5,
        }
    }

    /// One mutation call: with probability `rate` (plus the directional add-on) the value is
    /// re-drawn as a coin flip. No draw happens when the rate is 0.
    pub fn mutate<R: Rng + ?Sized>(&self, v: bool, rng: &mut R) -> bool {
        let rate = self.mutate_rate
            + if v {
                self.rate_to_false_add
            } else {
                self.rate_to_true_add
            };
        if rate > 0.0 && random(rng) < rate {
            return random(rng) < 0.5;
        }
        v
    }
}

impl<T: Copy> ChoiceAttributeConfig<T> {
    /// A fresh initial value: the default, or a uniform choice from the options.
    pub fn init<R: Rng + ?Sized>(&self, rng: &mut R) -> T {
        match self.default {
            Some(v) => v,
            None => self.options[choice(rng, self.options.len())],
        }
    }

    /// One mutation call: with probability `mutate_rate`, a uniform choice from the options
    /// (possibly the same value). No draw happens when the rate is 0.
    pub fn mutate<R: Rng + ?Sized>(&self, v: T, rng: &mut R) -> T {
        if self.mutate_rate > 0.0 && random(rng) < self.mutate_rate {
            return self.options[choice(rng, self.options.len())];
        }
        v
    }
}
