//! The markdown table `cargo xtask bench` prints: each measurement with its median, spread,
//! ratio and target, and a note on the machine it ran on.

use std::fs;

use super::fmpy::Fmpy;
use super::memory::Memory;
use super::sampling::{median, ratio, Timing};
use super::timings::NEW_STEP_SIZE;
use super::timings::{Timings, C_ABI_STEPS, FLOOR_COLUMNS, FLOOR_NATIVE, FLOOR_ROWS, MODEL, NEW_RF, NEW_RF_RK4};
use super::timings::{EXACT_PRODUCT, NEW_VALVE, NONLINEAR_STEPS, SAME_RF, SWITCHED_VALVES};

pub(super) fn table(timings: &Timings, memory: &Memory, fmpy: &Fmpy, repetitions: usize) -> String {
    let ns = |t: Timing| format!("{:.0} ns (±{:.0} %)", t.median, 50.0 * t.spread);
    let us = |t: Timing| format!("{:.1} µs (±{:.0} %)", t.median / 1e3, 50.0 * t.spread);
    let floor = timings.floor();
    let exact_air = timings.of(C_ABI_STEPS[0].0);
    let mut rows: Vec<[String; 4]> = Vec::new();
    let mut row = |what: &str, value: String, ratio: String, target: &str| {
        rows.push([what.to_owned(), value, ratio, target.to_owned()]);
    };
    let times_floor_of = |samples: &[f64]| format!("{:.2}× floor", ratio(samples, &floor));
    let times_floor = |name: &str| times_floor_of(timings.of(name));

    row(
        "floor: the truck's 32×32 state update, the weighting's 8×40, the 40×4 input term, in plain Rust, by columns",
        ns(Timing::of(timings.of(FLOOR_COLUMNS))),
        times_floor(FLOOR_COLUMNS),
        "",
    );
    row("floor: the same by row dot products", ns(Timing::of(timings.of(FLOOR_ROWS))), times_floor(FLOOR_ROWS), "");
    let native = timings.native_floor();
    // Against the native floor where the CPU has one (the goal's), else the baseline's.
    let times_native = |name: &str| match &native {
        Some(native) => format!("{}, {:.2}× native floor", times_floor(name), ratio(timings.of(name), native)),
        None => times_floor(name),
    };
    if let Some(width) = timings.native {
        row(
            &format!(
                "the same by columns compiled for {width}, the widest the step runs on here (no fused multiply–add)"
            ),
            ns(Timing::of(timings.of(FLOOR_NATIVE))),
            times_native(FLOOR_NATIVE),
            "",
        );
    }
    row(
        "the FMU's own product alone (exact, air): ExactStep::advance on the FMU's kernel path, the model's matrices",
        ns(Timing::of(timings.of(EXACT_PRODUCT))),
        times_native(EXACT_PRODUCT),
        "",
    );
    if let Some(native) = &native {
        row(
            "native floor: the faster of the two above in each repetition (the same arithmetic)",
            ns(Timing::of(native)),
            times_floor_of(native),
            "",
        );
    }
    row(
        "the model's step in Rust without the C ABI (exact, air): Simulation::step + output accelerations",
        ns(Timing::of(timings.of(MODEL))),
        times_native(MODEL),
        "",
    );
    for (i, (name, _, _)) in C_ABI_STEPS.into_iter().enumerate() {
        row(
            &format!("step through the C ABI: {name}"),
            ns(Timing::of(timings.of(name))),
            times_native(name),
            if i == 0 { "≤ 2× native floor (aim 1.5×)" } else { "" },
        );
    }
    let times_step = |name: &str| format!("{:.2}× the plain step", ratio(timings.of(name), exact_air));
    row(
        "the same with fmi2SetReal(RF) of the value it has before each step",
        ns(Timing::of(timings.of(SAME_RF))),
        times_step(SAME_RF),
        "≤ 1.2× the plain step",
    );
    row(
        "the same with both valves switched 0/1 before each step (two settings, each cached)",
        ns(Timing::of(timings.of(SWITCHED_VALVES))),
        times_step(SWITCHED_VALVES),
        "≤ 1.5× the plain step",
    );
    for (name, _) in NONLINEAR_STEPS {
        row(&format!("step through the C ABI: {name}"), ns(Timing::of(timings.of(name))), times_step(name), "");
    }
    let in_steps = |name: &str| format!("≈ {:.0} exact steps", ratio(timings.of(name), exact_air));
    row(
        "fmi2DoStep with a step size not seen before (exact, air)",
        us(Timing::of(timings.of(NEW_STEP_SIZE))),
        in_steps(NEW_STEP_SIZE),
        "aim < 50 µs",
    );
    row(
        "fmi2SetReal(RF) + fmi2DoStep, a new RF every step (exact, air)",
        us(Timing::of(timings.of(NEW_RF))),
        in_steps(NEW_RF),
        "aim < 50 µs",
    );
    row(
        "fmi2SetReal(valve_rl) + fmi2DoStep, an opening never seen before every step (exact, air)",
        us(Timing::of(timings.of(NEW_VALVE))),
        in_steps(NEW_VALVE),
        "aim < 50 µs",
    );
    row(
        "the same with rk4 (a new RF re-checks RK4's stability limit: eigenvalues of A)",
        us(Timing::of(timings.of(NEW_RF_RK4))),
        in_steps(NEW_RF_RK4),
        "",
    );
    let exact_air = median(exact_air);
    match fmpy {
        Fmpy::Measured { slave_loop, simulate_fmu } => {
            row(
                "fmpy FMU2Slave loop: setReal, doStep, getReal (exact, air)",
                format!("{slave_loop:.0} ns"),
                format!("{:.0}× C ABI step", slave_loop / exact_air),
                "",
            );
            row(
                "fmpy simulate_fmu, 10 s with an input table, per step (exact, air)",
                format!("{simulate_fmu:.0} ns"),
                format!("{:.0}× C ABI step", simulate_fmu / exact_air),
                "",
            );
        }
        Fmpy::Skipped(why) => row("fmpy", why.clone(), String::new(), ""),
    }
    let kib = |bytes: f64| format!("{:.1} KiB", bytes / 1024.0);
    row(
        "heap per instance (air, initialized, one step size cached)",
        kib(memory.per_instance),
        String::new(),
        "< 64 KiB",
    );
    row(
        "heap per instance (air, 4 step sizes cached; the cache holds 8 discretizations of 15 KiB)",
        kib(memory.per_instance_cache_full),
        String::new(),
        "",
    );
    row("heap per saved FMU state (fmi2GetFMUstate)", kib(memory.per_fmu_state), String::new(), "");
    row("fmi2SerializedFMUstateSize", format!("{} bytes", memory.serialized_state), String::new(), "");
    row("fmi2GetFMUstate (into the same state) + fmi2SetFMUstate", us(memory.save_restore), String::new(), "");

    let mut text = String::from("| measurement | median | ratio | target |\n| --- | ---: | ---: | --- |\n");
    for [what, value, ratio, target] in rows {
        text += &format!("| {what} | {value} | {ratio} | {target} |\n");
    }
    text += &format!(
        "\nMedian of {repetitions} repetitions (± half their range); a ratio is the median of the \
         per-repetition ratios. {}\n",
        machine()
    );
    text
}

/// The date, cores, processor and load, for the note under the table: a figure copied into
/// docs/performance.md keeps when and where it was measured.
fn machine() -> String {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    let cpu = fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines().find_map(|l| l.strip_prefix("model name")?.split_once(':').map(|(_, v)| v.trim().to_owned()))
        })
        .unwrap_or_else(|| "unknown processor".to_owned());
    let load = fs::read_to_string("/proc/loadavg")
        .map_or(String::new(), |l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "));
    format!("{}, {cores} cores, {cpu}, load average {load} at the end.", today())
}

/// Today's date (UTC) as YYYY-MM-DD, from the system clock (the civil-from-days algorithm of
/// H. Hinnant's date library, for the proleptic Gregorian calendar).
fn today() -> String {
    date_of(std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs()))
}

fn date_of(seconds: u64) -> String {
    let days = (seconds / 86_400) as i64 + 719_468;
    let era = days.div_euclid(146_097);
    let day_of_era = days.rem_euclid(146_097);
    let year_of_era = (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let month_index = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * month_index + 2) / 5 + 1;
    let month = if month_index < 10 { month_index + 3 } else { month_index - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

#[cfg(test)]
mod tests {
    #[test]
    fn dates_from_seconds_since_the_epoch() {
        for (seconds, date) in [
            (0, "1970-01-01"),
            (951_782_400, "2000-02-29"),
            (1_798_070_400 + 86_399, "2026-12-24"),
            (4_107_542_400, "2100-03-01"),
        ] {
            assert_eq!(super::date_of(seconds), date, "{seconds} s");
        }
    }
}
