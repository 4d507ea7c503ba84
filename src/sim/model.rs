//! Pure LAUV surface model: kinematics with a first-order speed response, a
//! yaw-rate limit, line-of-sight guidance onto Goto legs, station keeping, circular
//! loiter, coasting and drifting in a current.
//!
//! The model holds no clock: [`VehicleModel::step`] advances it by `dt` seconds, so
//! tests and the formation scenario harness run it on a virtual clock.
//!
//! # Units and conventions
//! * Positions are [`Wgs84`] (radians, metres) outside and a local NED offset (metres)
//!   inside, relative to a reference point that the model moves to the vehicle's
//!   position once the vehicle is more than
//!   [`ModelParams::max_distance_to_reference_m`] away, like DUNE's navigation does.
//! * Heading `psi` is radians clockwise from north in `(-pi, pi]`; speeds in m/s.
//! * The current is a ground velocity (m/s) north and east added to the vehicle's
//!   water-relative velocity.

use std::f64::consts::{FRAC_PI_2, PI};

use crate::geo::{Ned, Wgs84, displace, displacement};

/// Tunable parameters of the model. [`ModelParams::default`] is a LAUV.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelParams {
    /// Lowest speed a moving command is raised to, m/s.
    pub min_speed_mps: f64,
    /// Highest speed a command is clipped to, m/s.
    pub max_speed_mps: f64,
    /// Time constant of the first-order speed response while propelled, s.
    pub speed_time_constant_s: f64,
    /// Time constant of the speed decay when the propeller is off (coasting), s.
    pub coast_time_constant_s: f64,
    /// Absolute yaw-rate limit, rad/s.
    pub max_yaw_rate_rad_s: f64,
    /// Smallest turning radius, m: the yaw rate is also limited to `u / radius`,
    /// which is how a finned vehicle turns (no turning without speed).
    pub min_turn_radius_m: f64,
    /// Heading controller gain: commanded yaw rate per radian of heading error, 1/s.
    pub heading_gain: f64,
    /// A Goto is complete within this distance of its target, m...
    pub acceptance_radius_m: f64,
    /// ...or when it would reach the target within this time at its current speed, s
    /// (DUNE's path control declares arrival about 5 s early: `Time Of Arrival
    /// Factor`).
    pub arrival_time_s: f64,
    /// Line-of-sight look-ahead distance, m.
    pub lookahead_m: f64,
    /// Current (ground velocity of the water) towards north, m/s.
    pub current_north_mps: f64,
    /// Current towards east, m/s.
    pub current_east_mps: f64,
    /// When the vehicle is farther than this from the reference point, the reference
    /// moves to the vehicle and the NED offset resets to zero (DUNE: 1000 m).
    pub max_distance_to_reference_m: f64,
    /// Speed held per m/s commanded in the long run (ideal: 1). Without a speed
    /// integrator ([`ModelParams::speed_integral_gain`] 0) the thrust is this times
    /// the command at once; with one, the feed-forward starts the vehicle off at
    /// [`ModelParams::speed_feedforward`] times the command and the integrator
    /// brings the speed to this (DUNE: 1.0, reached after minutes).
    pub speed_bias: f64,
    /// Thrust (as the water speed it sustains) per m/s commanded before the
    /// integrator has acted (DUNE: 1000 rpm per m/s at 1.22e-3 m/s per rpm =
    /// 1.22; ideal: 1). Only used with a speed integrator.
    pub speed_feedforward: f64,
    /// Integral gain of the speed controller, m/s of thrust per m/s of speed error
    /// per s (DUNE: 25 rpm per m/s per s = 0.0305; ideal: 0 = no integrator).
    pub speed_integral_gain: f64,
    /// Largest magnitude of the integrator's share of the thrust, m/s (DUNE:
    /// 400 rpm = 0.49).
    pub speed_integral_limit_mps: f64,
    /// Largest rate at which the thrust changes, m/s² (DUNE's 80 rpm/s: 0.098;
    /// ideal: infinite). Limits increases; with a speed integrator decreases too.
    pub max_acceleration_mps2: f64,
    /// Largest thrust, m/s (DUNE's RPM limit, ~1675 rpm: 2.04; ideal: infinite).
    pub max_thrust_mps: f64,
    /// Highest speed through water whatever the thrust, m/s (DUNE's simulated
    /// LAUV tops out at 1.87 m/s over ground, u 1.79; ideal: infinite).
    pub top_speed_mps: f64,
    /// Least thrust while the speed loop drives the propeller, m/s (DUNE's
    /// 200 rpm floor: 0.24); also where a ramp from zero starts.
    pub thrust_start_mps: f64,
    /// On activation after the speed loop was off for `idle` seconds, the first
    /// thrust is up to `max_acceleration_mps2 * idle` (capped at the feed-forward)
    /// and the integrator starts at `speed_integral_gain * idle * error`: DUNE
    /// applies its rate limit and integrator over the whole time since the loop
    /// last ran (a START after a 30 s rest jumps to 1000 rpm with the integrator
    /// wound up; a START while moving drops to the floor). Never after boot.
    /// False: every activation ramps from `thrust_start_mps` (ideal).
    pub kick_after_idle: bool,
    /// After a PlanControl START the propeller stays at zero thrust this long, s
    /// (DUNE: ~0.2, the motor slews to its new RPM; ideal: 0).
    pub start_thrust_gap_s: f64,
    /// Rudder authority: the yaw rate is also limited to `gain * u²`, rad/s per
    /// (m/s)² (a finned vehicle barely turns at low speed; ideal: infinite).
    pub rudder_yaw_gain: f64,
    /// Fraction of the speed lost while turning at the full yaw-rate limit
    /// (DUNE: about 0.15; ideal: 0).
    pub turn_speed_loss: f64,
    /// Coasting drag `du/dt = -(linear * u + quadratic * u²)`, 1/s and 1/m. When both
    /// are zero the first-order [`ModelParams::coast_time_constant_s`] applies.
    pub coast_drag_linear: f64,
    /// See [`ModelParams::coast_drag_linear`].
    pub coast_drag_quadratic: f64,
    /// A new Goto leg starts at the previous Goto's end point (not at the vehicle)
    /// when the vehicle is within this distance of it, m: DUNE's path controller
    /// chains legs, so after an early arrival the next leg is the planned line, and
    /// a Goto to the point just reached is done at once (ideal: 0, legs always
    /// start at the vehicle).
    pub leg_start_nearby_m: f64,
}

impl Default for ModelParams {
    fn default() -> Self {
        Self {
            min_speed_mps: 0.5,
            max_speed_mps: 2.0,
            speed_time_constant_s: 2.0,
            coast_time_constant_s: 8.0,
            max_yaw_rate_rad_s: 0.35,
            // LAUV turns on a circle of roughly 10-15 m at cruise speed.
            min_turn_radius_m: 12.0,
            heading_gain: 1.0,
            acceptance_radius_m: 4.0,
            arrival_time_s: 5.0,
            lookahead_m: 15.0,
            current_north_mps: 0.0,
            current_east_mps: 0.0,
            max_distance_to_reference_m: 1000.0,
            speed_bias: 1.0,
            speed_feedforward: 1.0,
            speed_integral_gain: 0.0,
            speed_integral_limit_mps: 0.0,
            max_acceleration_mps2: f64::INFINITY,
            max_thrust_mps: f64::INFINITY,
            top_speed_mps: f64::INFINITY,
            thrust_start_mps: 0.0,
            kick_after_idle: false,
            start_thrust_gap_s: 0.0,
            rudder_yaw_gain: f64::INFINITY,
            turn_speed_loss: 0.0,
            coast_drag_linear: 0.0,
            coast_drag_quadratic: 0.0,
            leg_start_nearby_m: 0.0,
        }
    }
}

impl ModelParams {
    /// The ideal LAUV of the unit tests: holds the commanded speed, first-order speed
    /// response, 12 m turning circle (same as [`ModelParams::default`]).
    pub fn ideal() -> Self {
        Self::default()
    }

    /// DUNE's simulated LAUV (`lauv-simulator`, Simulation profile, surface), fitted
    /// to DUNE's own logs (`tests/fixtures/dune-formation-demo/`, commanded 1.5 m/s,
    /// and `tests/fixtures/dune-field-*`, 1 m/s). Speed: DUNE's speed controller, a
    /// feed-forward of 1.22 x the command plus an integrator (0.0305 /s, +-0.49 m/s),
    /// rate-limited to 0.098 m/s², floor 0.24 m/s: after every START the vehicle
    /// overshoots (1 m/s commanded: 1.3-1.6 m/s) and converges to the command with a
    /// ~33 s time constant; a START after a rest jumps to the feed-forward with the
    /// integrator wound up, a START while moving drops to the floor (u ~0.4 m/s) and
    /// ramps again. A Goto leg chains from the previous leg's end; turns at up to
    /// 0.41 rad/s on a ~3.5 m circle, losing ~15 % speed; a Goto reports arrival
    /// ~4.7 s before the target; with the propeller off it coasts (`du/dt =
    /// -(0.156 u + 0.0785 u²)`, 1.79 -> 0.57 m/s in 5 s); line-of-sight look-ahead ~6 m.
    pub fn dune() -> Self {
        Self {
            speed_time_constant_s: 1.0,
            max_yaw_rate_rad_s: 0.41,
            min_turn_radius_m: 3.5,
            heading_gain: 1.0,
            acceptance_radius_m: 4.0,
            arrival_time_s: 4.7,
            lookahead_m: 6.0,
            speed_bias: 1.0,
            speed_feedforward: 1.22,
            speed_integral_gain: 0.0305,
            speed_integral_limit_mps: 0.49,
            max_acceleration_mps2: 0.098,
            max_thrust_mps: 2.04,
            top_speed_mps: 1.87,
            thrust_start_mps: 0.244,
            kick_after_idle: true,
            start_thrust_gap_s: 0.2,
            rudder_yaw_gain: 0.33,
            turn_speed_loss: 0.15,
            coast_drag_linear: 0.156,
            coast_drag_quadratic: 0.0785,
            leg_start_nearby_m: 15.0,
            ..Self::default()
        }
    }
}

/// What the guidance is asked to do.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Guidance {
    /// No propulsion: the vehicle coasts to a halt and drifts with the current.
    Idle,
    /// Follow the straight leg from the position at command time to `target`.
    Goto {
        /// Leg end point.
        target: Wgs84,
        /// Commanded speed through water, m/s (clamped to the model limits).
        speed_mps: f64,
    },
    /// Go to `center`; idle while within `radius_m`, come back when drifted out.
    StationKeeping {
        /// Station centre.
        center: Wgs84,
        /// Allowed radius, m.
        radius_m: f64,
        /// Transit speed, m/s.
        speed_mps: f64,
    },
    /// Circle around `center` at `radius_m`.
    Loiter {
        /// Circle centre.
        center: Wgs84,
        /// Circle radius, m.
        radius_m: f64,
        /// Speed, m/s.
        speed_mps: f64,
        /// Clockwise seen from above (north up, east right).
        clockwise: bool,
    },
}

/// Snapshot of the vehicle state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModelState {
    /// Reference point of `ned` (EstimatedState lat/lon/height).
    pub reference: Wgs84,
    /// Offset from the reference, m (EstimatedState x/y/z).
    pub ned: Ned,
    /// Absolute position = DUNE displace of `reference` by `ned`.
    pub position: Wgs84,
    /// Heading, rad clockwise from north, `(-pi, pi]`.
    pub heading_rad: f64,
    /// Surge speed through water, m/s.
    pub u_mps: f64,
    /// Ground velocity north, m/s.
    pub vx_mps: f64,
    /// Ground velocity east, m/s.
    pub vy_mps: f64,
    /// Yaw rate, rad/s.
    pub r_rad_s: f64,
    /// Horizontal speed over ground, m/s.
    pub speed_over_ground_mps: f64,
}

/// Guidance target expressed in the local frame (refreshed when the reference moves).
#[derive(Debug, Clone, Copy)]
struct LocalTarget {
    start: [f64; 2],
    end: [f64; 2],
}

/// The vehicle model. See the module documentation.
#[derive(Debug, Clone)]
pub struct VehicleModel {
    params: ModelParams,
    reference: Wgs84,
    north: f64,
    east: f64,
    psi: f64,
    u: f64,
    r: f64,
    guidance: Guidance,
    local: LocalTarget,
    arrived: bool,
    // Station keeping hysteresis: true while moving back to the centre.
    sk_moving: bool,
    speed_factor: f64,
    propulsion: bool,
    // Thrust as the water speed it sustains, m/s (ramp-limited, see ModelParams).
    thrust: f64,
    // Seconds of zero thrust left after a START (speed controller restart).
    thrust_gap_s: f64,
    // Multiplier on the held speed from outside disturbances (realistic preset).
    speed_noise: f64,
    // End of the last Goto leg (local frame), where DUNE chains the next leg from.
    last_goto_end: Option<[f64; 2]>,
    // Integrator of the speed controller (its share of the thrust), m/s.
    speed_integral: f64,
    // The speed loop drives the propeller now.
    loop_active: bool,
    // Model time when the speed loop last stopped (None: never ran since boot), s.
    loop_off_since: Option<f64>,
    // Model time (sum of the steps), s.
    clock_s: f64,
    // Extra current from the disturbances (added to the configured one), m/s.
    extra_current: (f64, f64),
}

/// DUNE's time-of-arrival factor: a StationKeeping moving to its centre stops
/// when the distance is within this many seconds at the current speed, s.
pub const SK_ARRIVAL_FACTOR_S: f64 = 5.0;
/// Smallest StationKeeping radius modelled, m.
pub const SK_MIN_RADIUS_M: f64 = 0.5;

/// Wraps an angle into `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    if !a.is_finite() {
        return 0.0;
    }
    let mut x = a % (2.0 * PI);
    if x <= -PI {
        x += 2.0 * PI;
    } else if x > PI {
        x -= 2.0 * PI;
    }
    x
}

impl VehicleModel {
    /// A vehicle at rest at `start` (height ignored: surface), heading `heading_rad`.
    pub fn new(params: ModelParams, start: Wgs84, heading_rad: f64) -> Self {
        let reference = Wgs84 {
            height: 0.0,
            ..start
        };
        Self {
            params,
            reference,
            north: 0.0,
            east: 0.0,
            psi: wrap_angle(heading_rad),
            u: 0.0,
            r: 0.0,
            guidance: Guidance::Idle,
            local: LocalTarget {
                start: [0.0; 2],
                end: [0.0; 2],
            },
            arrived: false,
            sk_moving: true,
            speed_factor: 1.0,
            propulsion: true,
            thrust: 0.0,
            thrust_gap_s: 0.0,
            speed_noise: 1.0,
            last_goto_end: None,
            speed_integral: 0.0,
            loop_active: false,
            loop_off_since: None,
            clock_s: 0.0,
            extra_current: (0.0, 0.0),
        }
    }

    /// What DUNE's speed controller does on a PlanControl START: every control loop
    /// is switched off and on again (the next activation follows the
    /// [`ModelParams::kick_after_idle`] rule), and the propeller stays at zero
    /// thrust for [`ModelParams::start_thrust_gap_s`].
    pub fn restart_propulsion(&mut self) {
        if self.params.max_acceleration_mps2.is_finite() {
            self.stop_speed_loop();
            self.thrust_gap_s = self.params.start_thrust_gap_s.max(0.0);
        }
    }

    fn stop_speed_loop(&mut self) {
        if self.loop_active {
            self.loop_active = false;
            self.loop_off_since = Some(self.clock_s);
        }
        self.speed_integral = 0.0;
    }

    /// A current added to the configured one (the realistic preset's slowly varying
    /// water), m/s north and east; non-finite values are treated as zero.
    pub fn set_disturbance_current(&mut self, north_mps: f64, east_mps: f64) {
        self.extra_current = (finite_or_zero(north_mps), finite_or_zero(east_mps));
    }

    /// Multiplies the held speed by `factor` (a disturbance: fluctuation, fouling);
    /// clamped to `[0.5, 1.5]`, non-finite = 1.
    pub fn set_speed_noise(&mut self, factor: f64) {
        self.speed_noise = if factor.is_finite() {
            factor.clamp(0.5, 1.5)
        } else {
            1.0
        };
    }

    /// The parameters in use.
    pub fn params(&self) -> &ModelParams {
        &self.params
    }

    /// Sets the current (water ground velocity), m/s north and east. Non-finite
    /// values are treated as zero.
    pub fn set_current(&mut self, north_mps: f64, east_mps: f64) {
        self.params.current_north_mps = finite_or_zero(north_mps);
        self.params.current_east_mps = finite_or_zero(east_mps);
    }

    /// Scales every commanded speed by `factor` in `[0, 1]` (speed degradation fault).
    pub fn set_speed_factor(&mut self, factor: f64) {
        self.speed_factor = if factor.is_finite() {
            factor.clamp(0.0, 1.0)
        } else {
            1.0
        };
    }

    /// Turns propulsion on or off; off = the vehicle coasts and drifts whatever the
    /// guidance says (stop fault).
    pub fn set_propulsion(&mut self, on: bool) {
        self.propulsion = on;
    }

    /// Current guidance command.
    pub fn command(&self) -> Guidance {
        self.guidance
    }

    /// Replaces the guidance command. A Goto leg starts at the current position.
    pub fn set_command(&mut self, guidance: Guidance) {
        self.guidance = guidance;
        self.arrived = false;
        let here = [self.north, self.east];
        let end = self.local_point(guidance).unwrap_or(here);
        // DUNE's StationKeep started inside its radius stops the propeller at once.
        self.sk_moving = match guidance {
            Guidance::StationKeeping { radius_m, .. } => {
                (end[0] - here[0]).hypot(end[1] - here[1]) > radius_m.max(SK_MIN_RADIUS_M)
            }
            _ => true,
        };
        let mut start = here;
        if let Guidance::Goto { .. } = guidance {
            if let Some(prev) = self.last_goto_end
                && (prev[0] - here[0]).hypot(prev[1] - here[1]) <= self.params.leg_start_nearby_m
            {
                start = prev;
            }
            self.last_goto_end = Some(end);
        }
        self.local = LocalTarget { start, end };
    }

    /// True when the current Goto reached its target, the vehicle is inside the
    /// station-keeping radius, or it is on the loiter circle. False when idle.
    pub fn arrived(&self) -> bool {
        self.arrived
    }

    /// Distance still to cover before [`VehicleModel::arrived`] becomes true, m
    /// (0 when arrived or idle).
    pub fn distance_to_go(&self) -> f64 {
        let d = self.distance_to_end();
        match self.guidance {
            Guidance::Idle => 0.0,
            Guidance::Goto { .. } => d,
            Guidance::StationKeeping { radius_m, .. } => (d - radius_m).max(0.0),
            Guidance::Loiter { radius_m, .. } => (d - radius_m).abs(),
        }
    }

    /// The current state.
    pub fn state(&self) -> ModelState {
        let ned = Ned {
            north: self.north,
            east: self.east,
            down: 0.0,
        };
        let (vx, vy) = self.ground_velocity();
        ModelState {
            reference: self.reference,
            ned,
            position: displace(self.reference, ned),
            heading_rad: self.psi,
            u_mps: self.u,
            vx_mps: vx,
            vy_mps: vy,
            r_rad_s: self.r,
            speed_over_ground_mps: vx.hypot(vy),
        }
    }

    /// Advances the model by `dt_s` seconds (non-positive or non-finite: no-op).
    /// Long steps are split into sub-steps of at most 0.05 s so that the result does
    /// not depend much on the caller's step size.
    pub fn step(&mut self, dt_s: f64) {
        if !dt_s.is_finite() || dt_s <= 0.0 {
            return;
        }
        // Bound the work for absurd steps (an hour at most per call).
        let dt_total = dt_s.min(3600.0);
        let n = (dt_total / 0.05).ceil().max(1.0);
        let h = dt_total / n;
        let mut i = 0.0;
        while i < n {
            self.substep(h);
            self.clock_s += h;
            i += 1.0;
        }
        self.rebase_if_far();
    }

    fn substep(&mut self, dt: f64) {
        let (speed_cmd, heading_cmd) = self.guide();
        let p = self.params;
        let propelled = match (self.propulsion, speed_cmd) {
            (true, Some(s)) => Some(s),
            _ => None,
        };
        match propelled {
            Some(s) => {
                let turning = if p.max_yaw_rate_rad_s > 0.0 {
                    (self.r.abs() / p.max_yaw_rate_rad_s).min(1.0)
                } else {
                    0.0
                };
                self.drive_thrust(s * self.speed_factor, dt);
                // Turning and disturbances change the speed the thrust gives, not
                // the thrust itself (DUNE keeps its RPM through a turn).
                let output = if self.thrust_gap_s > 0.0 {
                    0.0
                } else {
                    self.thrust
                };
                let held = output.min(p.top_speed_mps)
                    * self.speed_noise
                    * (1.0 - p.turn_speed_loss.clamp(0.0, 0.9) * turning);
                let alpha = 1.0 - (-dt / p.speed_time_constant_s.max(1e-3)).exp();
                self.u += (held - self.u) * alpha;
            }
            None => {
                // A Goto that just arrived keeps its RPM until the plan engine starts
                // the next maneuver (or ends the plan: Idle).
                if !(self.arrived && matches!(self.guidance, Guidance::Goto { .. })) {
                    self.thrust = 0.0;
                    self.stop_speed_loop();
                }
                if p.coast_drag_linear > 0.0 || p.coast_drag_quadratic > 0.0 {
                    let drag = p.coast_drag_linear * self.u
                        + p.coast_drag_quadratic * self.u * self.u.abs();
                    let next = self.u - drag * dt;
                    // Drag slows the vehicle down, never reverses it.
                    self.u = if next * self.u <= 0.0 { 0.0 } else { next };
                } else {
                    let alpha = 1.0 - (-dt / p.coast_time_constant_s.max(1e-3)).exp();
                    self.u -= self.u * alpha;
                }
            }
        }
        let mut r_limit = p
            .max_yaw_rate_rad_s
            .min(self.u.abs() / p.min_turn_radius_m.max(0.1));
        if p.rudder_yaw_gain.is_finite() {
            r_limit = r_limit.min(p.rudder_yaw_gain.max(0.0) * self.u * self.u);
        }
        self.r = match (self.propulsion, heading_cmd) {
            (true, Some(h)) => (p.heading_gain * wrap_angle(h - self.psi)).clamp(-r_limit, r_limit),
            _ => 0.0,
        };
        self.psi = wrap_angle(self.psi + self.r * dt);
        let (vx, vy) = self.ground_velocity();
        self.north += vx * dt;
        self.east += vy * dt;
    }

    /// The speed controller for a command of `v` m/s: activation (first thrust and
    /// integrator from the time the loop was off), integrator, rate limit, floor.
    /// Without a finite acceleration limit the thrust is `speed_bias * v` at once.
    fn drive_thrust(&mut self, v: f64, dt: f64) {
        let p = self.params;
        let goal = v * p.speed_bias;
        if !p.max_acceleration_mps2.is_finite() {
            self.thrust = goal;
            self.loop_active = true;
            return;
        }
        let accel = p.max_acceleration_mps2.max(0.0);
        let integrating = p.speed_integral_gain > 0.0;
        let limit = p.speed_integral_limit_mps.max(0.0);
        let feedforward = if integrating {
            p.speed_feedforward.max(0.0) * v
        } else {
            goal
        };
        if !self.loop_active {
            self.loop_active = true;
            let idle = match (p.kick_after_idle, self.loop_off_since) {
                (true, Some(off)) => (self.clock_s - off).max(0.0),
                _ => 0.0,
            };
            self.speed_integral = if integrating {
                (p.speed_integral_gain * idle * (goal - self.u)).clamp(-limit, limit)
            } else {
                0.0
            };
            self.thrust = (accel * idle)
                .min(feedforward)
                .max(p.thrust_start_mps.min(goal));
            return;
        }
        // The loop runs from the START on; the motor follows after the gap.
        if self.thrust_gap_s > 0.0 {
            self.thrust_gap_s -= dt;
            return;
        }
        let target = if integrating {
            self.speed_integral = (self.speed_integral
                + p.speed_integral_gain * (goal - self.u) * dt)
                .clamp(-limit, limit);
            feedforward + self.speed_integral
        } else {
            goal
        };
        let step = accel * dt;
        self.thrust = if target >= self.thrust {
            target.min(self.thrust + step)
        } else if integrating {
            target.max(self.thrust - step)
        } else {
            target
        };
        self.thrust = self
            .thrust
            .min(p.max_thrust_mps)
            .max(p.thrust_start_mps.min(goal));
    }

    fn ground_velocity(&self) -> (f64, f64) {
        (
            self.u * self.psi.cos() + self.params.current_north_mps + self.extra_current.0,
            self.u * self.psi.sin() + self.params.current_east_mps + self.extra_current.1,
        )
    }

    fn clamp_speed(&self, s: f64) -> f64 {
        finite_or_zero(s).clamp(self.params.min_speed_mps, self.params.max_speed_mps)
    }

    fn distance_to_end(&self) -> f64 {
        (self.local.end[0] - self.north).hypot(self.local.end[1] - self.east)
    }

    /// Speed and heading commands for this instant (None = no propulsion / keep
    /// heading), updating `arrived`.
    fn guide(&mut self) -> (Option<f64>, Option<f64>) {
        let [en, ee] = self.local.end;
        let (dn, de) = (en - self.north, ee - self.east);
        let dist = dn.hypot(de);
        match self.guidance {
            Guidance::Idle => {
                self.arrived = false;
                (None, None)
            }
            Guidance::Goto { speed_mps, .. } => {
                if self.arrived {
                    return (None, None);
                }
                let [sn, se] = self.local.start;
                let (ln, le) = (en - sn, ee - se);
                let len = ln.hypot(le);
                let (along, cross) = if len > 1e-6 {
                    let (tn, te) = (ln / len, le / len);
                    let (pn, pe) = (self.north - sn, self.east - se);
                    (pn * tn + pe * te, -pn * te + pe * tn)
                } else {
                    (0.0, 0.0)
                };
                // Arrived inside the acceptance circle, or past the end of the leg
                // close to it (avoids orbiting a point inside the turning circle).
                let accept = self
                    .params
                    .acceptance_radius_m
                    .max(self.params.arrival_time_s * self.u);
                if dist <= accept
                    || len <= 1e-6
                    || (along >= len && cross.abs() <= self.params.lookahead_m)
                {
                    self.arrived = true;
                    return (None, None);
                }
                let course = le.atan2(ln) - (cross / self.params.lookahead_m.max(0.1)).atan();
                (Some(self.clamp_speed(speed_mps)), Some(course))
            }
            Guidance::StationKeeping {
                radius_m,
                speed_mps,
                ..
            } => {
                // DUNE's StationKeep: moving to the centre, the propeller stops
                // once inside the radius and "near" (distance / speed <= the 5 s
                // time-of-arrival factor); it then coasts and drifts until the
                // range exceeds the radius, and goes back.
                let radius = radius_m.max(SK_MIN_RADIUS_M);
                let near = dist <= SK_ARRIVAL_FACTOR_S * self.u.max(0.0);
                if self.sk_moving && dist <= radius && near {
                    self.sk_moving = false;
                } else if !self.sk_moving && dist > radius {
                    self.sk_moving = true;
                }
                self.arrived = dist <= radius;
                if self.sk_moving {
                    (Some(self.clamp_speed(speed_mps)), Some(de.atan2(dn)))
                } else {
                    (None, None)
                }
            }
            Guidance::Loiter {
                radius_m,
                speed_mps,
                clockwise,
                ..
            } => {
                // Position angle seen from the centre, then a vector field that turns
                // the tangent towards the circle.
                let theta = (-de).atan2(-dn);
                let err = dist - radius_m;
                let corr = (err / self.params.lookahead_m.max(0.1)).atan();
                let course = if clockwise {
                    theta + FRAC_PI_2 + corr
                } else {
                    theta - FRAC_PI_2 - corr
                };
                self.arrived = err.abs() <= self.params.acceptance_radius_m;
                (Some(self.clamp_speed(speed_mps)), Some(course))
            }
        }
    }

    fn local_point(&self, g: Guidance) -> Option<[f64; 2]> {
        let p = match g {
            Guidance::Idle => return None,
            Guidance::Goto { target, .. } => target,
            Guidance::StationKeeping { center, .. } | Guidance::Loiter { center, .. } => center,
        };
        let d = displacement(self.reference, p);
        (d.north.is_finite() && d.east.is_finite()).then_some([d.north, d.east])
    }

    /// DUNE's navigation moves the reference once the vehicle is far from it.
    fn rebase_if_far(&mut self) {
        if self.north.hypot(self.east) <= self.params.max_distance_to_reference_m {
            return;
        }
        let (on, oe) = (self.north, self.east);
        let here = displace(
            self.reference,
            Ned {
                north: on,
                east: oe,
                down: 0.0,
            },
        );
        self.reference = Wgs84 {
            height: 0.0,
            ..here
        };
        self.north = 0.0;
        self.east = 0.0;
        // Keep the leg geometry: shift the local points by the same offset.
        let shift = |p: [f64; 2]| [p[0] - on, p[1] - oe];
        let end = self
            .local_point(self.guidance)
            .unwrap_or(shift(self.local.end));
        self.last_goto_end = self.last_goto_end.map(shift);
        self.local = LocalTarget {
            start: shift(self.local.start),
            end,
        };
    }
}

fn finite_or_zero(x: f64) -> f64 {
    if x.is_finite() { x } else { 0.0 }
}
