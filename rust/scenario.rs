//! A complete simulation scenario: plant, controller model, reference, controller, initial
//! state and run-time safety limits. `Scenario::paper` is the paper's helix (docs/model.md section 8).

use std::sync::Arc;

use crate::actuation::Actuators;
use crate::control::{AdaptiveGains, CeGains, LqrGains, PidGains};
use crate::environment::Wind;
use crate::error::{check_finite, check_positive, SimError};
use crate::params::AirshipParams;
use crate::reference::{AttitudeMode, Helix, Trajectory};
use crate::{Vec3, Vec6, Vec8};

/// Which controller closes the loop.
// The LQR's gains (114 numbers) make its variant large; the configuration is built once per
// run, never in the step loop, and stays `Copy`.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControllerConfig {
    Adaptive(AdaptiveGains),
    Pid(PidGains),
    /// The input vector held at `u_trim` (docs/model.md section 3.6; zero: the passive airship).
    OpenLoop {
        u_trim: Vec6,
    },
    /// Certainty-equivalence (Slotine-Li) adaptive baseline, `docs/model.md` section 13.
    Ce(CeGains),
    /// The command comes from outside and is held between updates
    /// ([`crate::control::External`]); `initial` is held before the first update.
    External {
        output: crate::control::ExternalOutput,
        initial: Vec6,
    },
    /// LQR baseline `u = u_ff - K e - K_i int e_x dt`, `docs/model.md` section 18.
    Lqr(LqrGains),
}

/// Initial plant state (the order of docs/model.md section 1: attitude, position, body rates, body velocity).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InitialState {
    pub gamma_rad: Vec3,
    pub zeta_m: Vec3,
    pub omega_rad_s: Vec3,
    pub upsilon_m_s: Vec3,
}

impl InitialState {
    /// The paper's: zeta(0) = [-300, 0, -19800] m, upsilon(0) = [5, 0, 0] m/s, the rest zero.
    pub fn paper() -> Self {
        InitialState {
            gamma_rad: Vec3::zeros(),
            zeta_m: Vec3::new(-300.0, 0.0, -19800.0),
            omega_rad_s: Vec3::zeros(),
            upsilon_m_s: Vec3::new(5.0, 0.0, 0.0),
        }
    }

    pub fn x(&self) -> Vec6 {
        crate::kinematics::join(&self.gamma_rad, &self.zeta_m)
    }

    pub fn y(&self) -> Vec6 {
        crate::kinematics::join(&self.omega_rad_s, &self.upsilon_m_s)
    }
}

/// Run-time checks: the run stops with an error when one is violated.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// |theta| must stay below this (rad); the Euler singularity is at pi/2.
    pub max_pitch_rad: f64,
    /// The airspeed must stay above this (m/s): B is singular at zero airspeed.
    pub min_airspeed_m_s: f64,
    /// Divergence bounds.
    pub max_rate_rad_s: f64,
    pub max_speed_m_s: f64,
    pub max_position_error_m: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_pitch_rad: 1.5,
            min_airspeed_m_s: 0.1,
            max_rate_rad_s: 10.0,
            max_speed_m_s: 1000.0,
            max_position_error_m: 1.0e6,
        }
    }
}

impl Limits {
    pub fn validate(&self) -> Result<(), SimError> {
        check_positive("limits.max_pitch_rad", self.max_pitch_rad)?;
        if self.max_pitch_rad >= std::f64::consts::FRAC_PI_2 {
            return Err(SimError::config(
                "limits.max_pitch_rad",
                self.max_pitch_rad,
                "must be < pi/2 (Euler singularity)",
            ));
        }
        check_positive("limits.min_airspeed_m_s", self.min_airspeed_m_s)?;
        check_positive("limits.max_rate_rad_s", self.max_rate_rad_s)?;
        check_positive("limits.max_speed_m_s", self.max_speed_m_s)?;
        check_positive("limits.max_position_error_m", self.max_position_error_m)?;
        Ok(())
    }
}

/// Everything a run needs.
#[derive(Debug, Clone)]
pub struct Scenario {
    /// The true airship.
    pub plant: AirshipParams,
    /// The controller's model for N3 and B (rho, aerodynamic coefficients, propellers).
    pub model: AirshipParams,
    pub trajectory: Arc<dyn Trajectory>,
    pub attitude_mode: AttitudeMode,
    pub controller: ControllerConfig,
    pub initial: InitialState,
    /// Initial estimate thetahat(0) (also the nominal parameters of the PID acceleration mode).
    pub theta_hat0: Vec8,
    /// Add the Munk moment to T (plant and regressor alike).
    pub munk: bool,
    pub limits: Limits,
    /// Physical actuators (docs/model.md section 10); `None`: ideal (the paper).
    pub actuators: Option<Actuators>,
    /// Wind (docs/model.md section 11); `None`: still air (the paper).
    pub wind: Option<Wind>,
    /// Sampled-data control (docs/model.md section 15, sampled-data control): the controller reads the state at
    /// `t_k = k T_s` and its command is held until `t_{k+1}`; `None`: continuous control.
    pub sample_period_s: Option<f64>,
    /// Sensors of the sampled controller (docs/model.md section 16); `None`: exact
    /// measurements. Requires `sample_period_s`.
    pub sensors: Option<crate::simulator::sensors::Sensors>,
}

/// The paper's initial estimate thetahat(0).
pub const PAPER_THETA_HAT0: [f64; 8] = [5e7, 3e8, 3e8, -6e4, 6.5e4, 1.1e5, 3e5, 9e5];

impl Scenario {
    /// The paper's helix scenario with the given controller.
    pub fn paper(controller: ControllerConfig) -> Self {
        Scenario {
            plant: AirshipParams::default(),
            model: AirshipParams::default(),
            trajectory: Arc::new(Helix::paper()),
            attitude_mode: AttitudeMode::Frenet,
            controller,
            initial: InitialState::paper(),
            theta_hat0: Vec8::from(PAPER_THETA_HAT0),
            munk: false,
            limits: Limits::default(),
            actuators: None,
            wind: None,
            sample_period_s: None,
            sensors: None,
        }
    }

    /// The "stratosphere" scenario (docs/model.md section 14): a flyable task for the real
    /// airship. Table 1 with `x_g = 0` (trimmed), a level circle of 3 km radius at 20 km
    /// altitude flown at 8 m/s, actuators with the limits, lags and rates of section 14, a
    /// 3 m/s west wind with 2 m/s per km of shear and Dryden turbulence (sigma 0.9 m/s, seed
    /// `seed`), the hull along the air-relative path (attitude mode `Air`), starting 100 m
    /// outside the path, heading 20 deg away from the centre, at 6 m/s airspeed, from the
    /// paper's `thetahat(0)` with `thetahat_7(0) = m x_g = 0` (trimmed). Gains tuned
    /// for it by a batch sweep: `STRATOSPHERE_GAINS` in `python/stratotrack/config/presets.py`
    /// (docs/realism.md, "Gains for the stratosphere scenario").
    pub fn stratosphere(controller: ControllerConfig, seed: u64) -> Result<Self, SimError> {
        use crate::actuation::{ActuatorConfig, ChannelDynamics};
        use crate::environment::{DrydenConfig, Turbulence, WindConfig};
        const RADIUS_M: f64 = 3000.0;
        const SPEED_M_S: f64 = 8.0;
        let prm = AirshipParams {
            x_g_m: 0.0,
            ..AirshipParams::default()
        };
        let w_mean = Vec3::new(0.0, 3.0, 0.0);
        let surface = ChannelDynamics {
            lag_s: Some(0.5),
            rate: Some(10f64.to_radians()),
        };
        let actuators = Actuators::new(ActuatorConfig {
            thrust_max_n: Some(1.0e4),
            rudder_max_rad: Some(20f64.to_radians()),
            elevator_max_rad: Some(20f64.to_radians()),
            thrust: ChannelDynamics {
                lag_s: Some(2.0),
                rate: Some(2.0e3),
            },
            vectoring_dynamics: ChannelDynamics {
                lag_s: Some(2.0),
                rate: Some(0.5),
            },
            rudder: surface,
            elevator: surface,
            ..ActuatorConfig::default()
        })?;
        let wind = Wind::new(&WindConfig {
            mean_m_s: w_mean,
            shear_per_m: Vec3::new(0.0, 2.0e-3, 0.0),
            h_ref_m: 20_000.0,
            turbulence: Turbulence::Dryden(DrydenConfig {
                seed,
                ..DrydenConfig::stratosphere(SPEED_M_S)
            }),
        })?;
        let center = Vec3::new(0.0, 0.0, -20_000.0);
        // The circle starts east of the centre heading north (Helix): 100 m further east,
        // yawed 20 deg towards the east (away from the centre).
        Ok(Scenario {
            plant: prm,
            model: prm,
            trajectory: Arc::new(Helix::new(
                RADIUS_M,
                SPEED_M_S / RADIUS_M,
                0.0,
                center,
                0.0,
            )?),
            attitude_mode: AttitudeMode::Air { w_mean_m_s: w_mean },
            controller,
            initial: InitialState {
                gamma_rad: Vec3::new(0.0, 0.0, 20f64.to_radians()),
                zeta_m: center + Vec3::new(0.0, RADIUS_M + 100.0, 0.0),
                omega_rad_s: Vec3::zeros(),
                upsilon_m_s: Vec3::new(6.0, 0.0, 0.0),
            },
            // The paper's thetahat(0) except thetahat_7(0) = m x_g = 0, the trimmed airship's.
            theta_hat0: {
                let mut t = Vec8::from(PAPER_THETA_HAT0);
                t[6] = 0.0;
                t
            },
            munk: false,
            limits: Limits::default(),
            actuators: Some(actuators),
            wind: Some(wind),
            sample_period_s: None,
            sensors: None,
        })
    }

    /// Validate every number that does not need a run (the reference at t = 0 is checked when
    /// the simulator is built).
    pub fn validate(&self) -> Result<(), SimError> {
        self.plant.validate("plant")?;
        self.model.validate("model")?;
        if self.model.g_m_s2 != self.plant.g_m_s2 {
            return Err(SimError::config(
                "model.g_m_s2",
                self.model.g_m_s2,
                format!("must equal plant.g_m_s2 = {}", self.plant.g_m_s2),
            ));
        }
        match &self.controller {
            ControllerConfig::Adaptive(g) => g.validate()?,
            ControllerConfig::Pid(g) => g.validate()?,
            ControllerConfig::OpenLoop { u_trim } => {
                for i in 0..6 {
                    check_finite(&format!("open_loop.u_trim[{i}]"), u_trim[i])?;
                }
            }
            ControllerConfig::Ce(g) => g.validate()?,
            ControllerConfig::External { initial, .. } => {
                for i in 0..6 {
                    check_finite(&format!("controller.initial[{i}]"), initial[i])?;
                }
            }
            ControllerConfig::Lqr(g) => g.validate()?,
        }
        let names = ["phi", "theta", "psi", "x_n", "y_e", "z_d"];
        let rates = ["p", "q", "r", "u", "v", "w"];
        let (x0, y0) = (self.initial.x(), self.initial.y());
        for i in 0..6 {
            check_finite(&format!("initial.{}", names[i]), x0[i])?;
            check_finite(&format!("initial.{}", rates[i]), y0[i])?;
        }
        if x0[1].abs() >= self.limits.max_pitch_rad {
            return Err(SimError::config(
                "initial.theta",
                x0[1],
                format!(
                    "|theta| must be < limits.max_pitch_rad = {}",
                    self.limits.max_pitch_rad
                ),
            ));
        }
        let speed = y0.fixed_rows::<3>(3).norm();
        if speed < self.limits.min_airspeed_m_s {
            return Err(SimError::config(
                "initial.upsilon",
                speed,
                format!("airspeed must be >= limits.min_airspeed_m_s = {} m/s (B is singular at zero airspeed)", self.limits.min_airspeed_m_s),
            ));
        }
        for i in 0..8 {
            check_finite(&format!("theta_hat0[{i}]"), self.theta_hat0[i])?;
        }
        if let ControllerConfig::Ce(g) = &self.controller {
            // K = k_s diag(M(theta_hat0)) must be positive definite.
            g.scaled(&self.theta_hat0)?;
        }
        if let ControllerConfig::Pid(_) = self.controller {
            if crate::dynamics::mass_matrix(&self.theta_hat0)
                .cholesky()
                .is_none()
            {
                return Err(SimError::config("theta_hat0", "nominal", "the nominal mass matrix M(theta_hat0) must be positive definite for the PID acceleration mode"));
            }
        }
        if let Some(ts) = self.sample_period_s {
            check_positive("sample_period_s", ts)?;
        }
        if let Some(s) = &self.sensors {
            if self.sample_period_s.is_none() {
                return Err(SimError::config(
                    "sensors",
                    "set",
                    "sensors need a sample period (sample_period_s): noise in a continuous ODE is not defined",
                ));
            }
            s.validate()?;
        }
        self.limits.validate()
    }
}
