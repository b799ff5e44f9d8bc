//! The printed report: the run's case, the RMS of every recorded column per suspension (linear
//! accelerations in g) with the vibration reduction E, and the ISO 2631-1 comfort of the seat,
//! from a time-domain trace or from the spectral engine's exact figures alike (`Figures`).

use super::options::{Options, Setting, RMS_FROM};
use super::trace::Trace;
use crate::model::Suspension;
use crate::units;
use signal::Comfort;

/// The seat's acceleration as the FMU weights it by ISO 2631-1 Wk.
pub const WEIGHTED_SEAT: &str = "seat_acc_z_Wk";

/// What was run: road, time, step and the parameters set.
pub fn case(options: &Options) -> String {
    let road = &options.road;
    let mut text = format!(
        "\nISO 8608 class {} road, {} m/s, seed {}, left/right {}, {} s at {} s steps",
        road.class, road.speed, road.seed, road.coherence, options.stop_time, options.step
    );
    if !options.settings.is_empty() {
        let set: Vec<String> = options.settings.iter().map(Setting::to_string).collect();
        text += &format!("; set: {}", set.join(", "));
    }
    text + "\n"
}

/// What the tables show of one run.
pub struct Figures {
    pub suspension: Suspension,
    pub names: Vec<&'static str>,
    /// Per name.
    pub rms: Vec<f64>,
    /// ISO 2631-1's figures of the Wk-weighted seat, when it was recorded; a crest factor that
    /// is NaN says they are a stationary Gaussian response's (awz exact, VDV expected).
    pub comfort: Option<Comfort>,
    /// The time they are over, s.
    pub seconds: f64,
}

impl Figures {
    /// A trace's figures over t >= RMS_FROM.
    pub fn of_trace(trace: &Trace) -> Figures {
        let weighted = trace.recorded().find(|(name, _)| *name == WEIGHTED_SEAT);
        Figures {
            suspension: trace.suspension,
            names: trace.recorded().map(|(name, _)| name).collect(),
            rms: trace.recorded().map(|(_, x)| signal::stats::rms(x)).collect(),
            comfort: weighted.map(|(_, x)| Comfort::of_weighted(x, trace.step)),
            seconds: trace.recorded().next().map_or(0, |(_, x)| x.len() - 1) as f64 * trace.step,
        }
    }
}

/// The RMS table under `heading`; E columns only when both suspensions ran. docs/model.md asks
/// for E from RMS and from mean-square values, since the paper's figures may be the latter.
pub fn rms_table(figures: &[Figures], heading: &str) -> String {
    let mut text = format!("RMS {heading} (accelerations in g = 9.80665 m/s2)\n");
    let rms: Vec<(Suspension, &Vec<f64>)> = figures.iter().map(|f| (f.suspension, &f.rms)).collect();
    let of = |wanted| rms.iter().find(|(suspension, _)| *suspension == wanted).map(|(_, rms)| *rms);
    let comparison = of(Suspension::Air).zip(of(Suspension::Leaf));
    text += &format!("{:<18} {:<8}", "output", "unit");
    for (suspension, _) in &rms {
        text += &format!(" {:>13}", format!("RMS {}", suspension.name()));
    }
    if comparison.is_some() {
        text += &format!(" {:>9} {:>9}", "E rms %", "E ms %");
    }
    text += "\n";
    for (i, name) in figures[0].names.iter().enumerate() {
        let (unit, factor) = units::shown(units::of(name).unwrap_or(""));
        text += &format!("{name:<18} {unit:<8}");
        for (_, values) in &rms {
            text += &format!(" {:>13.6}", factor * values[i]);
        }
        if let Some((air, leaf)) = comparison {
            let ratio = air[i] / leaf[i];
            text += &format!(" {:>9.2} {:>9.2}", 100.0 * (1.0 - ratio), 100.0 * (1.0 - ratio * ratio));
        }
        text += "\n";
    }
    text
}

/// The share of the run's steps at which the FMU's mode did not hold (its `out_of_range`),
/// per suspension and condition (docs/validity.md, "What the FMU checks").
pub fn out_of_range(traces: &[Trace]) -> String {
    let mut text = String::new();
    for trace in traces {
        let Some(shares) = &trace.out_of_range else { continue };
        let failing: Vec<String> = shares
            .conditions
            .iter()
            .filter(|(_, share)| *share > 0.0)
            .map(|(name, share)| format!("{name} {:.2} %", 100.0 * share))
            .collect();
        let name = trace.suspension.name();
        text += &match failing.is_empty() {
            true => format!("  {name:<5} within the model's range at every step\n"),
            false => format!(
                "  {name:<5} out of the model's range {:.2} % of the time: {}\n",
                100.0 * shares.any,
                failing.join(", ")
            ),
        };
    }
    match text.is_empty() {
        true => text,
        false => format!("\nValidity (out_of_range after every step; docs/validity.md)\n{text}"),
    }
}

/// ISO 2631-1's figures of the Wk-weighted seat acceleration with Annex C's comfort reaction,
/// per suspension; nothing when it was not recorded.
pub fn comfort(figures: &[Figures]) -> String {
    let mut text = String::new();
    for (suspension, c) in figures.iter().filter_map(|f| Some((f.suspension, f.comfort.as_ref()?))) {
        let g = c.awz * units::g_per_m_s2();
        let (vdv, crest) = if c.crest_factor.is_nan() {
            ("expected VDV", "crest factor of a Gaussian signal: unbounded".to_owned())
        } else {
            let read =
                if c.basic_method_suffices() { "" } else { " (crest factor above 9: read the VDV, clause 6.2.1)" };
            ("VDV", format!("crest factor {:.2}{read}", c.crest_factor))
        };
        text += &format!(
            "  {:<5} awz {:.4} m/s2 ({g:.4} g), {vdv} {:.3} m/s^1.75, {crest}: {}\n",
            suspension.name(),
            c.awz,
            c.vdv,
            signal::comfort::comfort_scale(c.awz)
        );
    }
    if text.is_empty() {
        return text;
    }
    let seconds = figures[0].seconds;
    format!("\nISO 2631-1 comfort at the driver's seat ({WEIGHTED_SEAT}, over t >= {RMS_FROM} s: {seconds} s)\n{text}")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// 3 s at 10 ms steps of columns `f(name, t)`.
    fn trace(suspension: Suspension, f: impl Fn(&str, f64) -> f64) -> Trace {
        let names = ["floor_acc_z", "floor_acc_pitch", WEIGHTED_SEAT];
        let mut trace = Trace::new(suspension, 0.01, &names);
        for k in 0..=300 {
            let t = k as f64 * 0.01;
            trace.push(t, &[0.0; 4], &names.map(|name| f(name, t)));
        }
        trace
    }

    fn row<'a>(table: &'a str, name: &str) -> Vec<&'a str> {
        table.lines().find(|line| line.starts_with(name)).unwrap().split_whitespace().collect()
    }

    #[test]
    fn linear_accelerations_are_shown_in_g_and_e_compares_the_suspensions() {
        // Before t = 1 s the columns are huge: the table must not see them.
        let air = trace(Suspension::Air, |name, t| match (t < 1.0 - 1e-9, name) {
            (true, _) => 1e6,
            (_, "floor_acc_z") => 9.80665,
            _ => 0.5,
        });
        let leaf = trace(Suspension::Leaf, |_, t| if t < 1.0 - 1e-9 { 1e6 } else { 1.0 });
        let table = rms_table(&[Figures::of_trace(&air), Figures::of_trace(&leaf)], "over t >= 1 s");
        assert_eq!(row(&table, "floor_acc_z"), ["floor_acc_z", "g", "1.000000", "0.101972", "-880.66", "-9517.04"]);
        assert_eq!(
            row(&table, "floor_acc_pitch"),
            ["floor_acc_pitch", "rad/s2", "0.500000", "1.000000", "50.00", "75.00"]
        );
    }

    #[test]
    fn comfort_is_read_from_the_weighted_seat() {
        // A 4 Hz sine of amplitude 1 m/s² over t = 1..3 s: 200 samples of whole periods (Σ sin² =
        // 100) and one zero, so awz = √(100/201); VDV⁴ = 3/8 · 2 s; the largest sample is at a
        // phase of 0.24 periods, 0.01 periods before the crest.
        let sine = |_: &str, t: f64| (2.0 * std::f64::consts::PI * 4.0 * t).sin();
        let text = comfort(&[Figures::of_trace(&trace(Suspension::Air, sine))]);
        let awz = (100.0f64 / 201.0).sqrt();
        let figures = format!(
            "air   awz {awz:.4} m/s2 ({:.4} g), VDV {:.3} m/s^1.75, crest factor {:.2}: fairly uncomfortable\n",
            awz / 9.80665,
            (0.75f64).powf(0.25),
            (2.0 * std::f64::consts::PI * 0.01).cos() / awz
        );
        assert!(text.contains("over t >= 1 s: 2 s)") && text.contains(&figures), "{text}\n{figures}");
        let mut without = trace(Suspension::Air, sine);
        without.names.pop();
        without.columns.pop();
        assert_eq!(comfort(&[Figures::of_trace(&without)]), "");
    }

    /// Only the failing conditions are listed, with their shares; a run without the output
    /// (another FMU) says nothing.
    #[test]
    fn out_of_range_lists_the_failing_conditions() {
        let mut air = trace(Suspension::Air, |_, _| 0.0);
        let conditions = vec![("cushion_lift_off", 0.16), ("tyre_lift_off", 0.095), ("large_angle", 0.0)];
        air.out_of_range = Some(crate::engine::OutOfRange { any: 0.248, conditions });
        let mut leaf = trace(Suspension::Leaf, |_, _| 0.0);
        leaf.out_of_range = Some(crate::engine::OutOfRange { any: 0.0, conditions: vec![("large_angle", 0.0)] });
        let text = out_of_range(&[air, leaf]);
        assert!(
            text.contains(
                "air   out of the model's range 24.80 % of the time: cushion_lift_off 16.00 %, tyre_lift_off 9.50 %\n"
            ),
            "{text}"
        );
        assert!(text.contains("leaf  within the model's range at every step\n"), "{text}");
        assert_eq!(out_of_range(&[trace(Suspension::Air, |_, _| 0.0)]), "");
    }
}
