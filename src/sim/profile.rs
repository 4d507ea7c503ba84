//! Vehicle profiles: which model a simulated vehicle flies, and the seeded
//! disturbances of the realistic preset.
//!
//! * [`VehicleProfile::Ideal`]: [`ModelParams::ideal`], no disturbance (unit tests).
//! * [`VehicleProfile::Dune`]: [`ModelParams::dune`], DUNE's simulated LAUV as
//!   measured in its logs, no disturbance.
//! * [`VehicleProfile::Realistic`]: DUNE's model made less perfect, per vehicle and
//!   seeded ([`Realism`]): a speed bias and a slow fluctuation of the held speed, a
//!   slower start, optionally a wider-turning "heavy" vehicle, and a slowly varying
//!   current. The same seed gives the same vehicle every time.
//!
//! Pure: [`Disturbances::step`] advances the random processes by `dt`.

use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use super::model::ModelParams;

/// Knobs of the realistic preset (defaults: a calm day, a healthy vehicle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Realism {
    /// Seed of this vehicle's draws (bias, start, fluctuation).
    pub seed: u64,
    /// Seed of the current; vehicles in the same water share it.
    #[serde(default)]
    pub current_seed: u64,
    /// Standard deviation of the vehicle's speed bias (fraction of the speed).
    #[serde(default = "defaults::speed_bias_sd")]
    pub speed_bias_sd: f64,
    /// Standard deviation of the slow speed fluctuation (fraction of the speed).
    #[serde(default = "defaults::speed_fluctuation")]
    pub speed_fluctuation: f64,
    /// Correlation time of the fluctuation and of the current's variation, s.
    #[serde(default = "defaults::correlation_s")]
    pub correlation_s: f64,
    /// Acceleration is DUNE's times a factor drawn in `[slow_start, 1]`.
    #[serde(default = "defaults::slow_start")]
    pub slow_start: f64,
    /// A heavy vehicle: turns on a 12 m circle at most 0.2 rad/s, losing 25 % speed.
    #[serde(default)]
    pub heavy: bool,
    /// Mean current, m/s (direction drawn from `current_seed`).
    #[serde(default = "defaults::current_mps")]
    pub current_mps: f64,
    /// Standard deviation of the current's slow variation, m/s per component.
    #[serde(default = "defaults::current_variation_mps")]
    pub current_variation_mps: f64,
}

mod defaults {
    pub fn speed_bias_sd() -> f64 {
        0.04
    }
    pub fn speed_fluctuation() -> f64 {
        0.03
    }
    pub fn correlation_s() -> f64 {
        30.0
    }
    pub fn slow_start() -> f64 {
        0.6
    }
    pub fn current_mps() -> f64 {
        0.08
    }
    pub fn current_variation_mps() -> f64 {
        0.03
    }
}

impl Realism {
    /// The defaults with `seed` (the current seeded by `current_seed`).
    pub fn new(seed: u64, current_seed: u64) -> Self {
        Self {
            seed,
            current_seed,
            speed_bias_sd: defaults::speed_bias_sd(),
            speed_fluctuation: defaults::speed_fluctuation(),
            correlation_s: defaults::correlation_s(),
            slow_start: defaults::slow_start(),
            heavy: false,
            current_mps: defaults::current_mps(),
            current_variation_mps: defaults::current_variation_mps(),
        }
    }

    /// Every number finite and in a sensible range; the error names the field.
    pub fn validate(&self) -> Result<(), String> {
        let checks: [(&str, f64, f64, f64); 6] = [
            ("speed_bias_sd", self.speed_bias_sd, 0.0, 0.3),
            ("speed_fluctuation", self.speed_fluctuation, 0.0, 0.3),
            ("correlation_s", self.correlation_s, 1.0, 3600.0),
            ("slow_start", self.slow_start, 0.1, 1.0),
            ("current_mps", self.current_mps, 0.0, 2.0),
            (
                "current_variation_mps",
                self.current_variation_mps,
                0.0,
                1.0,
            ),
        ];
        for (name, v, lo, hi) in checks {
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(format!("{name} must be in [{lo}, {hi}], got {v}"));
            }
        }
        Ok(())
    }
}

/// Which model a vehicle flies.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum VehicleProfile {
    /// The ideal model (default).
    #[default]
    Ideal,
    /// DUNE's simulated LAUV, undisturbed.
    Dune,
    /// DUNE's model with seeded per-vehicle imperfections and a current.
    Realistic(Realism),
}

impl VehicleProfile {
    /// The model parameters of this profile (the realistic ones drawn from the seed).
    pub fn params(&self) -> ModelParams {
        match self {
            VehicleProfile::Ideal => ModelParams::ideal(),
            VehicleProfile::Dune => ModelParams::dune(),
            VehicleProfile::Realistic(r) => {
                let mut rng = SmallRng::seed_from_u64(r.seed);
                let mut p = ModelParams::dune();
                let bias = 1.0 + (gauss(&mut rng) * r.speed_bias_sd).clamp(-0.12, 0.12);
                // The integrator converges to the biased speed (a vehicle whose
                // speed estimate is off holds the wrong speed for good).
                p.speed_bias *= bias;
                p.speed_feedforward *= bias;
                let start = rng.gen_range(r.slow_start.clamp(0.1, 1.0)..=1.0);
                p.max_acceleration_mps2 *= start;
                if r.heavy {
                    p.min_turn_radius_m = 12.0;
                    p.max_yaw_rate_rad_s = 0.2;
                    p.turn_speed_loss = 0.25;
                }
                p
            }
        }
    }

    /// The disturbance processes of this profile (None: undisturbed).
    pub fn disturbances(&self) -> Option<Disturbances> {
        match self {
            VehicleProfile::Realistic(r) => Some(Disturbances::new(r)),
            _ => None,
        }
    }
}

/// One standard normal draw (Box-Muller; `rand_distr` is not a dependency).
fn gauss(rng: &mut SmallRng) -> f64 {
    let u1: f64 = rng.gen_range(f64::EPSILON..1.0);
    let u2: f64 = rng.r#gen();
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// What the disturbances do to the vehicle at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbance {
    /// Multiplier on the held speed.
    pub speed_factor: f64,
    /// Current towards north, m/s.
    pub current_north_mps: f64,
    /// Current towards east, m/s.
    pub current_east_mps: f64,
}

/// Seeded Ornstein-Uhlenbeck processes: the speed fluctuation (own seed) and the
/// current's variation around its mean (current seed, so a team shares the water).
#[derive(Debug, Clone)]
pub struct Disturbances {
    cfg: Realism,
    rng: SmallRng,
    current_rng: SmallRng,
    speed: f64,
    mean: (f64, f64),
    var: (f64, f64),
}

impl Disturbances {
    /// The processes of `cfg`, at their stationary start.
    pub fn new(cfg: &Realism) -> Self {
        let mut current_rng = SmallRng::seed_from_u64(cfg.current_seed ^ 0x5eed_c0de);
        let dir = current_rng.gen_range(0.0..std::f64::consts::TAU);
        let mean = (cfg.current_mps * dir.cos(), cfg.current_mps * dir.sin());
        // The vehicle's own stream is independent of the draws in `params`.
        let rng = SmallRng::seed_from_u64(cfg.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 1);
        Self {
            cfg: *cfg,
            rng,
            current_rng,
            speed: 0.0,
            mean,
            var: (0.0, 0.0),
        }
    }

    /// Advances the processes by `dt` seconds (non-positive or non-finite: no-op)
    /// and returns the disturbance now.
    pub fn step(&mut self, dt: f64) -> Disturbance {
        if dt.is_finite() && dt > 0.0 {
            let dt = dt.min(60.0);
            let tau = self.cfg.correlation_s.max(1.0);
            let a = (-dt / tau).exp();
            let b = (1.0 - a * a).sqrt();
            self.speed = a * self.speed + b * self.cfg.speed_fluctuation * gauss(&mut self.rng);
            let sd = self.cfg.current_variation_mps;
            self.var.0 = a * self.var.0 + b * sd * gauss(&mut self.current_rng);
            self.var.1 = a * self.var.1 + b * sd * gauss(&mut self.current_rng);
        }
        self.now()
    }

    /// The disturbance as of the last step.
    pub fn now(&self) -> Disturbance {
        Disturbance {
            speed_factor: 1.0 + self.speed.clamp(-0.3, 0.3),
            current_north_mps: self.mean.0 + self.var.0,
            current_east_mps: self.mean.1 + self.var.1,
        }
    }
}
