//! Every parameter of the model, with the paper's values (Tables 1–3) as defaults. Errors name
//! a parameter by its field; the FMI glue turns that into the interface's name.

use std::fmt;

/// Rear suspension type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Suspension {
    /// Two frequency-dependent air springs per rear side.
    Air,
    /// Linear leaf springs `Krl`, `Krr` (the paper's baseline).
    Leaf,
}

/// Time integration scheme of one communication step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// Matrix-exponential discretization: exact for inputs held constant or linear.
    Exact,
    /// Classical Runge–Kutta with equal internal steps no longer than `rk4_step`.
    Rk4,
    /// Dormand–Prince 5(4) with error control to `rtol`, stepping onto contact changes.
    Adaptive,
}

/// Which equations the truck follows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ModelType {
    /// The paper's model, linearized about the static equilibrium.
    Linear,
    /// Large motion (docs/model.md): the air springs' gas laws, contacts that open, gravity.
    Nonlinear,
}

/// Declares each Real parameter once: its field, its default (the paper's value) and the
/// domain in which the equations make sense. Generates the struct, `Default`, the field names
/// (which the FMI glue matches with the interface at build time) and the domain checks.
macro_rules! parameters {
    ($($(#[doc = $doc:literal])* $field:ident = $default:expr, $domain:expr;)*) => {
        /// The physical parameters and the integration settings of one run (SI units).
        #[derive(Clone, Debug, PartialEq)]
        pub struct Params {
            $($(#[doc = $doc])* pub $field: f64,)*
            pub rear_suspension: Suspension,
            pub integrator: Integrator,
            /// A levelling valve: the air springs run at [`Params::p10_static`] instead of `p10`.
            pub levelling: bool,
            pub model_type: ModelType,
        }

        impl Default for Params {
            fn default() -> Self {
                Params {
                    $($field: $default,)*
                    rear_suspension: Suspension::Air,
                    integrator: Integrator::Exact,
                    levelling: false,
                    model_type: ModelType::Linear,
                }
            }
        }

        impl Params {
            /// The Real parameters' field names, in declaration order.
            pub const NAMES: [&'static str; [$(stringify!($field)),*].len()] = [$(stringify!($field)),*];
            /// Their defaults, in the same order.
            pub const DEFAULTS: [f64; Self::NAMES.len()] = [$($default),*];
            const DOMAINS: [Domain; Self::NAMES.len()] = {
                use Domain::*;
                [$($domain),*]
            };

            /// The Real parameters, in the order of [`Params::NAMES`].
            pub fn reals(&self) -> [f64; Self::NAMES.len()] {
                [$(self.$field),*]
            }

            pub fn reals_mut(&mut self) -> [&mut f64; Self::NAMES.len()] {
                [$(&mut self.$field),*]
            }
        }
    };
}

parameters! {
    /// Orifice resistance between main and auxiliary chamber, Pa·s/kg.
    rf = 0.5e6, Positive;
    /// Main-chamber absolute pressure at static equilibrium, Pa.
    p10 = 0.57e6, Positive;
    /// Distributed cushion stiffness under each cargo layer, N/m³.
    kc = 3.9e5, Positive;
    /// Distributed cushion damping under each cargo layer, N·s/m³.
    cc = 3460.0, NonNegative;
    /// Total cargo mass of both layers, kg.
    mc = 3000.0, Positive;
    /// The lower layer's share of `mc` (the upper layer carries the rest); 0.5 splits it equally.
    cargo_split = 0.5, Fraction;
    /// Length of one cargo layer (along x), m.
    cargo_length = 4.0, Positive;
    /// Width of one cargo layer (along y), m.
    cargo_width = 1.6, Positive;
    /// Height of one cargo layer, m.
    cargo_height = 1.0, Positive;
    /// Longitudinal distance from the body CM back to the cargo CM, m.
    l9 = 2.1, Any;
    /// Body mass, kg.
    mb = 3400.0, Positive;
    /// Seat and occupant mass, kg.
    ms = 150.0, Positive;
    /// Unsprung mass, front left, kg.
    mfl = 325.0, Positive;
    /// Unsprung mass, front right, kg.
    mfr = 325.0, Positive;
    /// Unsprung mass, rear left, kg.
    mrl = 525.0, Positive;
    /// Unsprung mass, rear right, kg.
    mrr = 525.0, Positive;
    /// Body pitch inertia, kg·m².
    ib_pitch = 11970.0, Positive;
    /// Body roll inertia, kg·m².
    ib_roll = 1023.0, Positive;
    /// Seat stiffness, N/m.
    ks = 8e3, Positive;
    /// Seat damping, N·s/m.
    cs = 1e3, NonNegative;
    /// Front-left leaf spring, N/m.
    kfl = 1.7e5, Positive;
    /// Front-right leaf spring, N/m.
    kfr = 1.7e5, Positive;
    /// Rear-left leaf spring (leaf suspension), N/m.
    krl = 4.8e5, Positive;
    /// Rear-right leaf spring (leaf suspension), N/m.
    krr = 4.8e5, Positive;
    /// Front-left damper, N·s/m.
    cfl = 7e3, NonNegative;
    /// Front-right damper, N·s/m.
    cfr = 7e3, NonNegative;
    /// Rear-left damper, N·s/m.
    crl = 1.4e4, NonNegative;
    /// Rear-right damper, N·s/m.
    crr = 1.4e4, NonNegative;
    /// Tyre stiffness, front left, N/m.
    ktfl = 9.6e5, Positive;
    /// Tyre stiffness, front right, N/m.
    ktfr = 9.6e5, Positive;
    /// Tyre stiffness, rear left, N/m.
    ktrl = 1.92e6, Positive;
    /// Tyre stiffness, rear right, N/m.
    ktrr = 1.92e6, Positive;
    /// Tyre damping, front left, N·s/m.
    ctfl = 0.0, NonNegative;
    /// Tyre damping, front right, N·s/m.
    ctfr = 0.0, NonNegative;
    /// Tyre damping, rear left, N·s/m.
    ctrl = 0.0, NonNegative;
    /// Tyre damping, rear right, N·s/m.
    ctrr = 0.0, NonNegative;
    /// Body CM to the front axle, m.
    l1 = 2.2, Positive;
    /// Body CM to the rear axle, m.
    l2 = 4.3, Positive;
    /// Half track of the front suspension, m.
    l3 = 0.97, Positive;
    /// Half track of the rear suspension, m.
    l4 = 0.93, Positive;
    /// Lateral position of the seat, m.
    l5 = 0.1, Any;
    /// Longitudinal position of the seat ahead of the body CM, m.
    l6 = 0.3, Any;
    /// Effective area of one air spring at equilibrium, m².
    a0 = 0.01667, Positive;
    /// Polytropic (adiabatic) exponent of the air.
    gamma = 1.4, Positive;
    /// Main-chamber volume lost per metre of compression, m².
    nu = 0.01686, NonNegative;
    /// Effective area lost per metre of compression (negative), m.
    alpha = -0.1138, Any;
    /// Main-chamber volume at equilibrium, m³.
    v10 = 0.00292, Positive;
    /// Auxiliary-chamber volume, m³.
    v20 = 0.012, Positive;
    /// Gas constant of air, J/(kg·K).
    r = 286.9, Positive;
    /// Air temperature, K.
    t0 = 293.0, Positive;
    /// Atmospheric pressure, Pa.
    pa = 0.10e6, NonNegative;
    /// Largest internal step of the rk4 integrator, s.
    rk4_step = 0.0025, Positive;
    /// Relative tolerance of the adaptive integrator.
    rtol = 1e-6, Positive;
    /// Heat conductance of the main chamber's wall (nonlinear mode; 0: adiabatic), W/K.
    ha1 = 1.5, Within(0.0, 10.0);
    /// Heat conductance of the auxiliary chamber's wall (nonlinear mode; 0: adiabatic), W/K.
    ha2 = 2.5, Within(0.0, 20.0);
    /// Free compression travel of the front corners to their bump stops (nonlinear mode), m.
    bump_clearance_front = 0.08, Within(0.001, 0.5);
    /// Free compression travel of the rear corners to their bump stops (nonlinear mode), m.
    bump_clearance_rear = 0.07, Within(0.001, 0.5);
    /// Free extension travel of the front corners to their rebound limits (nonlinear mode), m.
    rebound_clearance_front = 0.08, Within(0.001, 0.5);
    /// Free extension travel of the rear corners to their rebound limits (nonlinear mode), m.
    rebound_clearance_rear = 0.07, Within(0.001, 0.5);
}

/// A parameter set the model cannot run with, naming the offending parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub reason: String,
}

impl fmt::Display for ParamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "parameter {} = {} {}", self.name, self.value, self.reason)
    }
}

impl std::error::Error for ParamError {}

/// What a parameter must satisfy for the equations to make sense.
#[derive(Clone, Copy)]
enum Domain {
    Positive,
    NonNegative,
    /// Strictly between 0 and 1: a share that leaves each part something.
    Fraction,
    /// Between two bounds, both included: a travel or a conductance the model was made for.
    Within(f64, f64),
    Any,
}

impl Params {
    /// Standard gravity for the static load (docs/model.md).
    pub const G: f64 = 9.81;

    /// Mass of cargo layer `k` (0 lower, 1 upper).
    pub fn layer_mass(&self, k: usize) -> f64 {
        let share = [self.cargo_split, 1.0 - self.cargo_split][k];
        self.mc * share
    }

    /// Pitch inertia of cargo layer `k`, a uniform box (both layers have the same dimensions).
    pub fn ic_pitch(&self, k: usize) -> f64 {
        self.layer_mass(k) * (self.cargo_length.powi(2) + self.cargo_height.powi(2)) / 12.0
    }

    /// Roll inertia of cargo layer `k`, a uniform box.
    pub fn ic_roll(&self, k: usize) -> f64 {
        self.layer_mass(k) * (self.cargo_width.powi(2) + self.cargo_height.powi(2)) / 12.0
    }

    /// Main-chamber pressure whose two springs per side carry the static rear load.
    pub fn p10_static(&self) -> f64 {
        self.pa + (self.rear_static_load() / 2.0) / (2.0 * self.a0)
    }

    /// The static load of the rear axle's springs (both sides), from the sprung masses' moments
    /// about the front axle.
    pub fn rear_static_load(&self) -> f64 {
        Self::G * (self.mb * self.l1 + self.ms * (self.l1 - self.l6) + self.mc * (self.l1 + self.l9))
            / (self.l1 + self.l2)
    }

    /// The main-chamber pressure the air springs run at: `p10` as set, or with a levelling
    /// valve the one that carries the load (leaf springs have no air to level: `p10`).
    pub fn p10_used(&self) -> f64 {
        match self.levelling && self.rear_suspension == Suspension::Air {
            true => self.p10_static(),
            false => self.p10,
        }
    }

    /// How far `p10` is from carrying the static rear load, as a fraction of `p10_static`.
    pub fn p10_mismatch(&self) -> f64 {
        (self.p10 - self.p10_static()) / self.p10_static()
    }

    /// Refuses a parameter set the equations cannot run with: non-finite values, values outside
    /// their physical domain, and a main chamber below atmospheric pressure.
    pub fn validate(&self) -> Result<(), ParamError> {
        for ((name, value), domain) in Self::NAMES.into_iter().zip(self.reals()).zip(Self::DOMAINS) {
            let reason = if !value.is_finite() {
                Some("is not finite".to_string())
            } else {
                match domain {
                    Domain::Positive if value <= 0.0 => Some("must be positive".into()),
                    Domain::NonNegative if value < 0.0 => Some("must not be negative".into()),
                    Domain::Fraction if !(value > 0.0 && value < 1.0) => {
                        Some("must lie strictly between 0 and 1".into())
                    }
                    Domain::Within(lo, hi) if !(lo..=hi).contains(&value) => Some(format!("must lie in [{lo}, {hi}]")),
                    _ => None,
                }
            };
            if let Some(reason) = reason {
                return Err(ParamError { name, value, reason });
            }
        }
        if self.p10_used() <= self.pa {
            return Err(ParamError {
                name: "p10",
                value: self.p10_used(),
                reason: "must exceed the atmospheric pressure PA".into(),
            });
        }
        if !(1e-12..=1e-2).contains(&self.rtol) {
            return Err(ParamError {
                name: "rtol",
                value: self.rtol,
                reason: "must lie in [1e-12, 1e-2]: tighter is below rounding, looser is no error control".into(),
            });
        }
        if self.model_type == ModelType::Nonlinear && self.integrator == Integrator::Exact {
            return Err(ParamError {
                name: "integrator",
                value: 1.0,
                reason: "(exact) cannot run modelType = nonlinear: the exact step is the matrix exponential of a linear model, and the gas laws and opening contacts are not linear; use integrator = adaptive (or rk4)".into(),
            });
        }
        if self.rear_suspension == Suspension::Air {
            let stiffness = crate::model::air_spring::AirSpring::new(self).static_stiffness();
            // Compared with the tyres, not with 0: a subnormal stiffness is positive and nothing.
            if stiffness <= 1e-9 * self.ktrl.min(self.ktrr) {
                return Err(ParamError {
                    name: "nu",
                    value: self.nu,
                    reason: format!(
                        "with alpha = {} leaves the rear air springs without static stiffness (KV12 + KA = {stiffness} N/m): the body has no equilibrium",
                        self.alpha
                    ),
                });
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid() {
        Params::default().validate().unwrap();
    }

    #[test]
    fn cargo_inertias_match_table_2() {
        let p = Params { mc: 3000.0, ..Params::default() };
        for k in 0..2 {
            assert!((p.ic_pitch(k) - 2125.2).abs() / 2125.2 < 0.001, "{}", p.ic_pitch(k));
            assert!((p.ic_roll(k) - 445.2).abs() / 445.2 < 0.005, "{}", p.ic_roll(k));
        }
    }

    #[test]
    fn the_split_shares_the_mass_and_the_equal_split_is_exactly_half() {
        let p = Params::default();
        assert_eq!([p.layer_mass(0), p.layer_mass(1)], [p.mc / 2.0, p.mc / 2.0]);
        let p = Params { cargo_split: 0.7, ..Params::default() };
        assert!((p.layer_mass(0) - 2100.0).abs() < 1e-9 && (p.layer_mass(1) - 900.0).abs() < 1e-9);
        assert!((p.ic_pitch(0) / p.ic_pitch(1) - 7.0 / 3.0).abs() < 1e-12);
        for split in [0.0, 1.0, -0.1, f64::NAN] {
            let e = Params { cargo_split: split, ..Params::default() }.validate().unwrap_err();
            assert_eq!(e.name, "cargo_split", "{split}");
        }
    }

    #[test]
    fn levelling_runs_the_springs_at_p10_static() {
        let p = Params { mc: 5000.0, ..Params::default() };
        assert_eq!(p.p10_used(), p.p10);
        assert!((p.p10_mismatch() + 0.252).abs() < 0.002, "{}", p.p10_mismatch());
        let levelled = Params { levelling: true, ..p };
        assert_eq!(levelled.p10_used(), levelled.p10_static());
        assert!(Params::default().p10_mismatch().abs() < 0.01);
        let leaf = Params { rear_suspension: Suspension::Leaf, ..levelled };
        assert_eq!(leaf.p10_used(), leaf.p10);
    }

    #[test]
    fn p10_static_reproduces_table_4() {
        for (mc, table4, model_md) in [(1000.0, 0.37e6, 0.373e6), (3000.0, 0.57e6, 0.568e6), (5000.0, 0.77e6, 0.762e6)]
        {
            let p = Params { mc, ..Params::default() }.p10_static();
            assert!((p - table4).abs() / table4 < 0.02, "Mc = {mc}: {p} vs Table 4 {table4}");
            assert!((p - model_md).abs() / model_md < 0.002, "Mc = {mc}: {p} vs docs/model.md {model_md}");
        }
    }

    #[test]
    fn validation_names_the_parameter() {
        let e = Params { kc: f64::NAN, ..Params::default() }.validate().unwrap_err();
        assert_eq!(e.name, "kc");
        let e = Params { mrl: 0.0, ..Params::default() }.validate().unwrap_err();
        assert_eq!((e.name, e.reason.as_str()), ("mrl", "must be positive"));
        let e = Params { p10: 0.09e6, ..Params::default() }.validate().unwrap_err();
        assert_eq!(e.name, "p10");
        let e = Params { nu: 0.0, alpha: 0.0, ..Params::default() }.validate().unwrap_err();
        assert_eq!(e.name, "nu");
        Params { nu: 0.0, alpha: 0.0, rear_suspension: Suspension::Leaf, ..Params::default() }.validate().unwrap();
    }

    /// The heat conductances and the end stops' clearances: hostile values are refused naming
    /// them, whatever the mode (a value the nonlinear mode cannot use is no parameter of it).
    #[test]
    fn hostile_conductances_and_clearances_are_refused_naming_them() {
        let set = |name: &str, value: f64| {
            let mut p = Params::default();
            let i = Params::NAMES.iter().position(|n| *n == name).unwrap();
            *p.reals_mut()[i] = value;
            p.validate()
        };
        for name in ["ha1", "ha2"] {
            set(name, 0.0).unwrap();
            for value in [f64::NAN, -1.0, 1e9] {
                assert_eq!(set(name, value).unwrap_err().name, name, "{value}");
            }
        }
        for name in ["bump_clearance_front", "bump_clearance_rear", "rebound_clearance_front", "rebound_clearance_rear"]
        {
            set(name, 0.5).unwrap();
            for value in [f64::NAN, f64::INFINITY, 0.0, -0.07, 1e9] {
                let e = set(name, value).unwrap_err();
                assert_eq!(e.name, name, "{value}");
                assert!(e.reason == "is not finite" || e.reason == "must lie in [0.001, 0.5]", "{}", e.reason);
            }
        }
    }
}
