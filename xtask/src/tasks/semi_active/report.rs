//! docs/semi_active.md, its CSV twin for the figures, and the lines printed at the end: tables of
//! what each case gave (RMS and E of the accelerations) and cost (travel, cushion margins,
//! switching), and the statements the numbers support, computed from them.

use super::metrics::{reduction, Metrics, ACCELERATIONS, MARGINS, TRAVEL};
use super::{Case, Cell, Study, CASES, CLASSES, SPEEDS};
use crate::cosim::VALVES;
use crate::units;

/// The column heads of `ACCELERATIONS`.
const HEADS: [&str; 9] =
    ["floor z", "lower z", "lower pitch", "lower roll", "upper z", "upper pitch", "upper roll", "seat z", "seat Wk"];

fn leaf(cell: &Cell) -> &Metrics {
    let at = CASES.iter().position(|&case| case == Case::Leaf).expect("leaf is a case");
    &cell.metrics[at]
}

fn of<'a>(cell: &'a Cell, name: &str) -> &'a Metrics {
    &cell.metrics[CASES.iter().position(|case| case.name() == name).expect("a case of that name")]
}

/// E of acceleration `i` of `m` against the cell's leaf case.
fn e(cell: &Cell, m: &Metrics, i: usize) -> f64 {
    reduction(m.rms[i], leaf(cell).rms[i])
}

fn index(name: &str) -> usize {
    ACCELERATIONS.iter().position(|&n| n == name).expect("an acceleration")
}

/// The summary's columns with their units: per case the metrics of `Metrics`, in its order.
fn summary_columns() -> Vec<(String, &'static str)> {
    let unit = |name: &str| units::of(name).unwrap_or("");
    let mut columns = vec![("class".to_owned(), ""), ("speed".to_owned(), "m/s"), ("case".to_owned(), "")];
    let mut add = |metric: &str, names: &[&str], unit_of: &dyn Fn(&str) -> &'static str| {
        columns.extend(names.iter().map(|n| (format!("{metric}:{n}"), unit_of(n))));
    };
    add("rms", &ACCELERATIONS, &unit);
    add("E", &ACCELERATIONS, &|_| "1");
    add("travel_rms", &TRAVEL, &unit);
    add("travel_peak", &TRAVEL, &unit);
    add("margin_min", &MARGINS, &unit);
    add("margin_below", &MARGINS, &|_| "1");
    add("switch_rate", &VALVES, &|_| "1/s");
    add("open_share", &VALVES, &|_| "1");
    columns
}

/// A row of names, a row of units, then a row per case and road.
pub fn summary_csv(study: &Study) -> String {
    let (head, units): (Vec<String>, Vec<&str>) = summary_columns().into_iter().unzip();
    let mut text = head.join(",") + "\n" + &units.join(",") + "\n";
    for cell in &study.cells {
        for (case, m) in CASES.iter().zip(&cell.metrics) {
            let mut row = vec![cell.class.to_owned(), cell.speed.to_string(), case.name().to_owned()];
            let es = (0..ACCELERATIONS.len()).map(|i| e(cell, m, i));
            let numbers = m.rms.iter().copied().chain(es).chain(m.travel_rms.iter().copied());
            let numbers = numbers.chain(m.travel_peak.iter().copied()).chain(m.margin_min.iter().copied());
            let numbers = numbers.chain(m.margin_below.iter().copied()).chain(m.switch_rate.iter().copied());
            let numbers = numbers.chain(m.open_share.iter().copied());
            row.extend(numbers.map(|x| x.to_string()));
            text += &(row.join(",") + "\n");
        }
    }
    text
}

fn accelerations_table(study: &Study, class: &str) -> String {
    let mut text = format!("| speed | case | {} |\n", HEADS.join(" | "));
    text += &format!("| --- | --- |{}\n", " ---: |".repeat(HEADS.len()));
    for cell in study.cells.iter().filter(|cell| cell.class == class) {
        for (case, m) in CASES.iter().zip(&cell.metrics) {
            let values: Vec<String> = (0..ACCELERATIONS.len())
                .map(|i| match case {
                    Case::Leaf => format!("{:.3}", m.rms[i]),
                    _ => format!("{:.3} ({:+.1} %)", m.rms[i], 100.0 * e(cell, m, i)),
                })
                .collect();
            text += &format!("| {} m/s | {} | {} |\n", cell.speed, case.name(), values.join(" | "));
        }
    }
    text
}

fn costs_table(study: &Study, class: &str) -> String {
    let mut text = String::from(
        "| speed | case | RMS h_rl / h_rr (mm) | peak h_rl / h_rr (mm) | lower cushion: min margin (mm), time below 0 | \
         upper cushion: min margin (mm), time below 0 | switches/s rl / rr | open rl / rr |\n\
         | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |\n",
    );
    let mm = |x: f64| format!("{:.2}", 1e3 * x);
    let pct = |x: f64| if x == 0.0 { "0 %".to_owned() } else { format!("{:.2} %", 100.0 * x) };
    for cell in study.cells.iter().filter(|cell| cell.class == class) {
        for (case, m) in CASES.iter().zip(&cell.metrics) {
            text += &format!(
                "| {} m/s | {} | {} / {} | {} / {} | {}, {} | {}, {} | {:.1} / {:.1} | {:.0} / {:.0} % |\n",
                cell.speed,
                case.name(),
                mm(m.travel_rms[0]),
                mm(m.travel_rms[1]),
                mm(m.travel_peak[0]),
                mm(m.travel_peak[1]),
                mm(m.margin_min[0]),
                pct(m.margin_below[0]),
                mm(m.margin_min[1]),
                pct(m.margin_below[1]),
                m.switch_rate[0],
                m.switch_rate[1],
                100.0 * m.open_share[0],
                100.0 * m.open_share[1]
            );
        }
    }
    text
}

/// min … max over the cells of `f(cell)`, in % with a sign.
fn range(study: &Study, f: impl Fn(&Cell) -> f64) -> String {
    let values: Vec<f64> = study.cells.iter().map(f).collect();
    let (lo, hi) = values.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
    format!("{:+.1} … {:+.1} %", 100.0 * lo, 100.0 * hi)
}

/// The change of `case` against passive open, as a ratio minus one, of the quantity `q`.
fn against_open(cell: &Cell, case: &str, q: impl Fn(&Metrics) -> f64) -> f64 {
    q(of(cell, case)) / q(of(cell, "passive open")) - 1.0
}

fn findings(study: &Study) -> String {
    let (upper_z, upper_pitch, lower_z) = (index("cargo2_acc_z"), index("cargo2_acc_pitch"), index("cargo1_acc_z"));
    let (floor, seat) = (index("floor_acc_z"), index("seat_acc_z_Wk"));
    let travel = |m: &Metrics| m.travel_rms.iter().map(|x| x * x).sum::<f64>().sqrt();
    let mut text = String::from(
        "## Findings\n\nComputed from the tables (ranges over the six roads and speeds); \
         changes are against passive open on the same road, E against leaf.\n\n",
    );
    for case in CASES.iter().filter(|case| !matches!(case, Case::Leaf | Case::Air("passive open", _))) {
        let name = case.name();
        let change = |i: usize| range(study, |cell| against_open(cell, name, |m| m.rms[i]));
        let margin = |cell: &Cell| of(cell, name).margin_min[0].min(of(cell, name).margin_min[1]);
        let worst = study.cells.iter().map(margin).fold(f64::INFINITY, f64::min);
        let below = study.cells.iter().map(|cell| of(cell, name).margin_below[0].max(of(cell, name).margin_below[1]));
        let below = below.fold(0.0, f64::max);
        text += &format!(
            "- **{name}**: upper cargo vertical {} (E {}), upper pitch {}, lower vertical {}, floor vertical {}, \
             seat Wk {}; rear travel RMS {}; smallest cushion margin {:.2} mm{}; {:.1} … {:.1} switches/s a side, \
             open {:.0} … {:.0} % of the time.\n",
            change(upper_z),
            range(study, |cell| e(cell, of(cell, name), upper_z)),
            change(upper_pitch),
            change(lower_z),
            change(floor),
            change(seat),
            range(study, |cell| against_open(cell, name, travel)),
            1e3 * worst,
            if below > 0.0 {
                format!(" (below 0 for up to {:.2} % of the time)", 100.0 * below)
            } else {
                String::new()
            },
            study.cells.iter().map(|c| of(c, name).switch_rate[0]).fold(f64::INFINITY, f64::min),
            study.cells.iter().map(|c| of(c, name).switch_rate[0]).fold(0.0, f64::max),
            100.0 * study.cells.iter().map(|c| of(c, name).open_share[0]).fold(f64::INFINITY, f64::min),
            100.0 * study.cells.iter().map(|c| of(c, name).open_share[0]).fold(0.0, f64::max),
        );
    }
    let open_e = range(study, |cell| e(cell, of(cell, "passive open"), upper_z));
    text += &format!("- **passive open** against leaf: upper cargo vertical E {open_e}.\n");
    // Where a cushion corner lifts off, the linear model stops holding there.
    let cases =
        study.cells.iter().flat_map(|cell| CASES.iter().zip(&cell.metrics).map(move |(case, m)| (cell, case, m)));
    let below = |m: &Metrics| m.margin_below.iter().copied().fold(0.0, f64::max);
    let lifting: Vec<_> = cases.clone().filter(|(_, _, m)| m.margin_min.iter().any(|&x| x < 0.0)).collect();
    let contact: Vec<String> = study
        .cells
        .iter()
        .filter(|cell| cell.metrics.iter().all(|m| m.margin_min.iter().all(|&x| x >= 0.0)))
        .map(|cell| format!("class {} at {} m/s", cell.class, cell.speed))
        .collect();
    text += &match cases.clone().max_by(|a, b| below(a.2).total_cmp(&below(b.2))) {
        Some((cell, case, m)) if !lifting.is_empty() => format!(
            "- A cushion corner lifts off (margin below 0: the linear model stops holding there, and the tables \
             describe a stack that stays together) in {} of the {} cases, for at most {:.2} % of the time \
             (class {} at {} m/s, {}); {}.\n",
            lifting.len(),
            cases.count(),
            100.0 * below(m),
            cell.class,
            cell.speed,
            case.name(),
            if contact.is_empty() {
                "on no road and speed do all cases keep contact".to_owned()
            } else {
                format!("every case keeps contact on {}", contact.join(", "))
            }
        ),
        _ => "- No cushion corner lifts off in any case: the linear model holds throughout.\n".to_owned(),
    };
    text
}

pub fn document(study: &Study, figures: bool) -> String {
    let seeds: Vec<String> = study.seeds.iter().map(u64::to_string).collect();
    let mut text = format!(
        "# The semi-active rear valves: what each strategy gives and costs\n\n\
Generated by `cargo xtask semi-active` (xtask/src/tasks/semi_active/: {runs} runs of {stop} s at {h} ms steps, \
{secs:.0} s on this machine) from the packed FMUs; do not edit by hand.\n\n\
The question: VehicleCargo's two rear orifice valves switched by ValveController, each strategy against \
the passive air suspension with the valves open (the paper's) and closed (the main chambers alone), and \
against the leaf springs, on ISO 8608 class B and C roads at 10, 20 and 30 m/s. No strategy has to win: \
these are the measurements.\n\n\
- **System**: target/ssp/semi_active.ssp's loop, run natively: the Rust `road` crate (RoadProfile's \
generator; the same road to an ulp of the distance) drives VehicleCargo, whose rear sensors (h, h_vel, \
body_z_vel of each side) drive ValveController, whose commands drive VehicleCargo's valve_rl and valve_rr. \
Both FMUs run as packed, through their C ABI (`xtask::cosim`).\n\
- **Exchange**: the SSP masters' (fmpy's and libcosim's, fmu-tests/test_semi_active.py): Jacobi, with \
libcosim's start (the truck at equilibrium on the road under it, the controller's first command for the \
truck's sensors at t_0). The truck holds from t_k+1 the command for the sensors of t_k: one step ({h} ms) \
of pure delay (docs/systems.md, \"The closed semi-active loop\"). On the SSP's own case (class B, 20 m/s, seed 1, \
skyhook) this master's run is libcosim's to rounding, every switch on the same step \
(`cargo xtask semi-active --trace`, checked by fmu-tests/test_semi_active.py).\n\
- **Cases**: ValveController's strategies at its defaults (velocity dead band 5 mm/s, compression dead \
band 0.5 mm, dwell 20 ms; frequency-selective: crossover 1.7 Hz over a 2 s window); the leaf truck keeps \
the controller in the loop (its valves do nothing there). The paper's truck: 3000 kg of cargo, \
P10 = 0.57 MPa, RF = 0.5e6 Pa·s/kg.\n\
- **Roads**: seeds {seeds}, each case on the same roads; the metrics pool the seeds as one run of \
{pooled} s, skipping each run's first second.\n\
- **Metrics**: RMS in m/s² (vertical, seat) and rad/s² (pitch, roll); in brackets E = (rms_leaf − rms)/rms_leaf, \
as docs/validation.md defines it (positive: better than leaf). seat Wk is ISO 2631-1 weighted. Travel is \
the rear suspension compression h (positive compressed); a cushion margin is the smallest compression over \
the cushion's four footprint corners, static compression included (11.8 mm lower, 5.9 mm upper at rest): below \
0 a corner has lifted off and the linear model no longer holds there.\n\n",
        runs = study.runs,
        stop = study.stop_time,
        h = study.step * 1e3,
        secs = study.seconds,
        seeds = seeds.join(", "),
        pooled = (study.stop_time - super::metrics::FROM) * study.seeds.len() as f64,
    );
    for class in CLASSES {
        text += &format!(
            "## Class {class} road\n\n### Accelerations: RMS (E against leaf)\n\n{}\n### Travel, cushion margins, switching\n\n{}\n",
            accelerations_table(study, class),
            costs_table(study, class)
        );
    }
    text += &findings(study);
    if figures {
        text += "\n![E of the upper cargo layer, the floor and the seat per strategy](figures/semi_active_reduction.png)\n\n\
![What each strategy costs: travel and cushion margins](figures/semi_active_costs.png)\n\n\
![Skyhook at work, class C at 20 m/s](figures/semi_active_time.png)\n";
    }
    text
}

/// A few lines for the terminal: the upper layer at every road and speed.
pub fn headline(study: &Study) -> String {
    let upper = index("cargo2_acc_z");
    let mut text = format!(
        "\nupper cargo vertical RMS, m/s² (E against leaf), {} s × {} seeds:\n",
        study.stop_time,
        study.seeds.len()
    );
    text += &format!("{:<10}", "road");
    for case in CASES {
        text += &format!(" {:>21}", case.name());
    }
    text.push('\n');
    for class in CLASSES {
        for speed in SPEEDS {
            let cell = study.cells.iter().find(|c| c.class == class && c.speed == speed).expect("every cell ran");
            text += &format!("{:<10}", format!("{class} {speed}"));
            for m in &cell.metrics {
                text += &format!(" {:>21}", format!("{:.3} ({:+.1} %)", m.rms[upper], 100.0 * e(cell, m, upper)));
            }
            text.push('\n');
        }
    }
    text
}
