//! The engine's line protocol (docs/sweeps.md, "The run engine"): a case is a block of lines
//! `keyword arguments…` ended by `run`; its answer is one line of JSON. Words are separated
//! by spaces; names and paths hold none (FMI names do not, and the sweep writes its files in
//! folders of its own).

use std::fs;
use std::path::PathBuf;

use super::analysis::PeakSearch;
use super::{surface, Case, Inputs, Outcome, RoadCase, Value};

/// A case whose lines were refused: its id (if it had one before the bad line) and why.
#[derive(Debug, PartialEq)]
pub struct Refused {
    pub id: String,
    pub error: String,
}

/// Reads one case from `lines` (up to and including its `run`, also after a bad line, so that
/// every case gets one answer); `Ok(None)` at the end of the input before any line of a case.
pub fn read_case(lines: &mut impl Iterator<Item = std::io::Result<String>>) -> Result<Option<Case>, Refused> {
    let mut case = Case::new("", f64::NAN, 0, &[], Inputs::None);
    let mut started = false;
    let mut error = None;
    for line in lines {
        let line = line.map_err(|e| Refused { id: case.id.clone(), error: format!("reading the case: {e}") })?;
        let words: Vec<&str> = line.split_whitespace().collect();
        let Some((&keyword, args)) = words.split_first() else { continue };
        if keyword.starts_with('#') {
            continue;
        }
        started = true;
        if keyword == "run" {
            return match error {
                None => Ok(Some(case)),
                Some(error) => Err(Refused { id: case.id, error }),
            };
        }
        if error.is_none() {
            error = apply(&mut case, keyword, args).err().map(|e| format!("{line:?}: {e}"));
        }
    }
    match (started, error) {
        (false, _) => Ok(None),
        (true, error) => Err(Refused {
            id: case.id,
            error: error.unwrap_or_else(|| "the input ended inside a case (no `run`)".into()),
        }),
    }
}

/// The case's road, which an `event` or `enveloping` line follows.
fn road(case: &mut Case) -> Result<&mut RoadCase, String> {
    match &mut case.inputs {
        Inputs::Road(road) => Ok(road),
        _ => Err("no road line before it".into()),
    }
}

fn apply(case: &mut Case, keyword: &str, args: &[&str]) -> Result<(), String> {
    let number = |text: &str| text.parse::<f64>().map_err(|e| format!("{text:?}: {e}"));
    let count = |text: &str| text.parse::<usize>().map_err(|e| format!("{text:?}: {e}"));
    let one = || match args {
        [value] => Ok(*value),
        _ => Err(format!("{keyword} takes one argument")),
    };
    let output_indices = |case: &Case, names: &[&str]| {
        names
            .iter()
            .map(|name| case.outputs.iter().position(|o| o == name).ok_or(format!("{name} is not among the outputs")))
            .collect::<Result<Vec<usize>, String>>()
    };
    match (keyword, args) {
        ("case", [id]) => case.id = id.to_string(),
        ("step", _) => case.step = number(one()?)?,
        ("steps", _) => case.steps = count(one()?)?,
        ("skip", _) => case.skip = count(one()?)?,
        ("outputs", names) => case.outputs = names.iter().map(|name| name.to_string()).collect(),
        ("real", [name, value]) => case.starts.push((name.to_string(), Value::Real(number(value)?))),
        ("integer", [name, value]) => {
            let value = value.parse().map_err(|e| format!("{value:?}: {e}"))?;
            case.starts.push((name.to_string(), Value::Integer(value)));
        }
        ("boolean", [name, value]) => {
            let value = value.parse().map_err(|_| format!("{value:?} is not true or false"))?;
            case.starts.push((name.to_string(), Value::Boolean(value)));
        }
        ("copy", [name, source]) => case.copies.push((name.to_string(), source.to_string())),
        ("road", [class, seed, speed, coherence, wheelbase @ ..]) if wheelbase.len() <= 1 => {
            case.inputs = Inputs::Road(RoadCase {
                class: class.parse()?,
                seed: seed.parse().map_err(|e| format!("seed {seed:?}: {e}"))?,
                speed: number(speed)?,
                coherence: coherence.parse()?,
                wheelbase: wheelbase.first().map(|w| number(w)).transpose()?,
                surface: Default::default(),
            })
        }
        ("event", words) => road(case)?.surface.events.push(surface::event(words)?),
        ("enveloping", words) => road(case)?.surface.cam = surface::enveloping(words)?,
        ("inputs", [path]) => case.inputs = Inputs::Table(read_rows(path)?),
        ("hold", _) => case.hold = one()?.parse()?,
        ("psd", [segment, names @ ..]) => {
            case.analysis.segment = count(segment)?;
            case.analysis.psd = output_indices(case, names)?;
        }
        ("keep-psd", []) => case.analysis.keep_psd = true,
        ("peaks", [lo, hi, share]) => {
            let (lo, hi, share) = (number(lo)?, number(hi)?, number(share)?);
            if !(0.0 <= lo && lo < hi && (0.0..=1.0).contains(&share)) {
                return Err(format!("the band needs 0 <= lo < hi and the share 0 … 1, not {lo} {hi} {share}"));
            }
            case.analysis.peaks = Some(PeakSearch { band: (lo, hi), share });
        }
        ("band", [lo, hi]) => case.analysis.bands.push((number(lo)?, number(hi)?)),
        ("comfort", names) => case.analysis.comfort = output_indices(case, names)?,
        ("write-inputs", [path]) => case.write_inputs = Some(PathBuf::from(path)),
        ("write-series", [path]) => case.write_series = Some(PathBuf::from(path)),
        ("spectral", []) => case.spectral = true,
        _ => return Err(format!("unknown line or wrong number of arguments for {keyword:?}")),
    }
    Ok(())
}

/// Rows of four little-endian f64 (q1..q4), as `write-inputs` writes them.
fn read_rows(path: &str) -> Result<Vec<[f64; 4]>, String> {
    let bytes = fs::read(path).map_err(|error| format!("{path}: {error}"))?;
    if bytes.len() % 32 != 0 {
        return Err(format!("{path}: {} bytes is no whole number of rows of four f64", bytes.len()));
    }
    Ok(bytes
        .chunks_exact(32)
        .map(|row| std::array::from_fn(|i| f64::from_le_bytes(row[8 * i..8 * i + 8].try_into().expect("8 bytes"))))
        .collect())
}

/// The answer to a case: `{"id", "error", "copied", "seconds", "road_seconds", "metrics_seconds",
/// "instance_run", "initial", "out_of_range", "outputs": {name: metrics}}`; `out_of_range` is
/// `{"any": share, condition: share, …}` for an FMU that says when its model leaves its range,
/// else null.
pub fn answer(id: &str, outputs: &[String], result: &Result<Outcome, String>) -> String {
    let mut json = format!("{{\"id\":{}", string(id));
    match result {
        Err(error) => json += &format!(",\"error\":{}", string(error)),
        Ok(outcome) => {
            json += ",\"error\":null,\"copied\":{";
            let copied: Vec<String> =
                outcome.copied.iter().map(|(name, value)| format!("{}:{}", string(name), number(*value))).collect();
            json += &copied.join(",");
            json += &format!(
                "}},\"seconds\":{},\"road_seconds\":{},\"metrics_seconds\":{},\"instance_run\":{},\"initial\":{},\
                 \"out_of_range\":{},\"outputs\":{{",
                number(outcome.seconds),
                number(outcome.road_seconds),
                number(outcome.metrics_seconds),
                outcome.instance_run,
                numbers(&outcome.initial),
                shares(outcome)
            );
            let outputs: Vec<String> = outputs
                .iter()
                .zip(&outcome.metrics)
                .map(|(name, m)| {
                    let mut entry = format!(
                        "{}:{{\"ms\":{},\"rms\":{},\"peak\":{},\"below_zero\":{}",
                        string(name),
                        number(m.mean_square),
                        number(m.rms),
                        number(m.peak),
                        number(m.below_zero)
                    );
                    if !m.bands.is_empty() {
                        let bands: Vec<String> = m
                            .bands
                            .iter()
                            .map(|&(lo, hi, rms)| format!("[{},{},{}]", number(lo), number(hi), number(rms)))
                            .collect();
                        entry += &format!(",\"bands\":[{}]", bands.join(","));
                    }
                    if let Some(peaks) = &m.peaks {
                        let peaks: Vec<String> =
                            peaks.iter().map(|&(f, v)| format!("[{},{}]", number(f), number(v))).collect();
                        entry += &format!(",\"peaks\":[{}]", peaks.join(","));
                    }
                    if let Some(spectrum) = &m.spectrum {
                        entry += &format!(
                            ",\"psd\":{{\"frequency_hz\":{},\"density\":{}}}",
                            numbers(&spectrum.frequency_hz),
                            numbers(&spectrum.density)
                        );
                    }
                    if let Some(c) = &m.comfort {
                        entry += &format!(
                            ",\"awz\":{},\"vdv\":{},\"crest_factor\":{}",
                            number(c.awz),
                            number(c.vdv),
                            number(c.crest_factor)
                        );
                    }
                    entry + "}"
                })
                .collect();
            json += &outputs.join(",");
            json += "}";
        }
    }
    json + "}"
}

/// `{"any": share, condition: share, …}` or `null`.
fn shares(outcome: &Outcome) -> String {
    match &outcome.out_of_range {
        None => "null".into(),
        Some(shares) => {
            let conditions =
                shares.conditions.iter().map(|(name, share)| format!(",{}:{}", string(name), number(*share)));
            format!("{{\"any\":{}{}}}", number(shares.any), conditions.collect::<String>())
        }
    }
}

/// A JSON number that reads back as the same f64 (Python's json also reads NaN and ±Infinity).
fn number(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x.is_infinite() {
        if x > 0.0 { "Infinity" } else { "-Infinity" }.into()
    } else {
        format!("{x:?}")
    }
}

fn numbers(xs: &[f64]) -> String {
    let items: Vec<String> = xs.iter().map(|&x| number(x)).collect();
    format!("[{}]", items.join(","))
}

/// A JSON string.
fn string(text: &str) -> String {
    let mut out = String::from("\"");
    for c in text.chars() {
        match c {
            '"' => out += "\\\"",
            '\\' => out += "\\\\",
            c if (c as u32) < 0x20 => out += &format!("\\u{:04x}", c as u32),
            c => out.push(c),
        }
    }
    out + "\""
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::engine::Hold;
    use road::Coherence;

    fn lines(text: &str) -> impl Iterator<Item = std::io::Result<String>> + '_ {
        text.lines().map(|line| Ok(line.to_owned()))
    }

    #[test]
    fn a_case_is_read_up_to_run() {
        let text = "case a7\nstep 0.0025\nsteps 400\nskip 40\noutputs floor_acc_z h_rl\nreal RF 2e6\n\
                    integer rearSuspension 2\ncopy P10 P10_static\nroad C 3 25 0.5 6.5\npsd 256 floor_acc_z\n\
                    band 1 20\npeaks 0.5 30 0.1\nhold linear\nrun\ncase b\n";
        let mut input = lines(text);
        let case = read_case(&mut input).unwrap().unwrap();
        assert_eq!(case.id, "a7");
        assert_eq!((case.step, case.steps, case.skip), (0.0025, 400, 40));
        assert_eq!(case.starts, [("RF".into(), Value::Real(2e6)), ("rearSuspension".into(), Value::Integer(2))]);
        assert_eq!(case.copies, [("P10".into(), "P10_static".into())]);
        let Inputs::Road(road) = case.inputs else { panic!("no road") };
        assert_eq!((road.class.to_string(), road.seed, road.speed, road.wheelbase), ("C".into(), 3, 25.0, Some(6.5)));
        assert_eq!((case.analysis.psd, case.analysis.segment, case.analysis.bands), (vec![0], 256, vec![(1.0, 20.0)]));
        assert_eq!(case.analysis.peaks, Some(PeakSearch { band: (0.5, 30.0), share: 0.1 }));
        assert_eq!(case.hold, Hold::Linear);
        assert!(read_case(&mut input).unwrap_err().error.contains("no `run`"));
        let text = "case e\noutputs a\nroad B 1 20 0\nevent block 5 0.3 0.12 left\nevent bump 9 0.5 0.05\nenveloping tandem-cam\nrun\n";
        let Inputs::Road(road) = read_case(&mut lines(text)).unwrap().unwrap().inputs else { panic!("no road") };
        let events: Vec<_> = road.surface.events.iter().map(|e| (e.kind, e.position, e.right)).collect();
        assert_eq!(events, [(road::EventKind::Block, 5.0, false), (road::EventKind::Bump, 9.0, true)]);
        assert!(road.surface.cam.is_some());
        let isotropic = read_case(&mut lines("case i\noutputs a\nroad B 1 20 isotropic\nrun\n")).unwrap().unwrap();
        assert!(matches!(
            isotropic.inputs,
            Inputs::Road(RoadCase { coherence: Coherence::Isotropic, wheelbase: None, .. })
        ));
        assert!(read_case(&mut lines("\n# nothing\n")).unwrap().is_none());
    }

    #[test]
    fn bad_lines_are_refused_with_the_line() {
        for bad in [
            "steps -1",
            "real RF",
            "road Z 1 20 0",
            "road B 1 20 1.5",
            "road B 1 20 anisotropic",
            "event block 5 0.3 0.12",
            "enveloping tandem-cam",
            "psd 256 nowhere",
            "peaks 30 0.5 0.1",
            "peaks 0.5 30 1.5",
            "peaks 0.5 30",
            "bogus 1",
            "boolean x 1",
            "hold cubic",
            "hold",
        ] {
            let text = format!("case c\noutputs a\n{bad}\nsteps 2\nrun\ncase d\nrun\n");
            let mut input = lines(&text);
            let refused = read_case(&mut input).unwrap_err();
            assert!(refused.error.contains(bad) && refused.id == "c", "{refused:?}");
            assert_eq!(read_case(&mut input).unwrap().unwrap().id, "d", "the bad case's lines were all read");
        }
    }

    #[test]
    fn numbers_and_strings_are_json() {
        assert_eq!(number(0.1), "0.1");
        assert_eq!(number(1e-300).parse::<f64>().unwrap(), 1e-300);
        assert_eq!((number(f64::NAN), number(f64::NEG_INFINITY)), ("NaN".into(), "-Infinity".into()));
        assert_eq!(string("a \"b\"\\\n"), "\"a \\\"b\\\"\\\\\\u000a\"");
    }
}
