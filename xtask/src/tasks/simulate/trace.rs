//! One run's record: time, q1..q4 and the chosen columns at every communication point, and the
//! CSV it is written to (a row of names, a row of units, then the kept points).

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

use super::options::RMS_FROM;
use crate::engine::OutOfRange;
use crate::model::{Suspension, INPUTS};
use crate::{units, Result};

pub struct Trace {
    pub suspension: Suspension,
    /// The communication step, s.
    pub step: f64,
    /// "time", q1..q4, then the recorded columns.
    pub names: Vec<&'static str>,
    /// One per name, a value per communication point.
    pub columns: Vec<Vec<f64>>,
    /// Wall time spent in the FMU's calls, s.
    pub fmu_seconds: f64,
    /// The shares of time out of the model's range (an FMU with `out_of_range`).
    pub out_of_range: Option<OutOfRange>,
}

impl Trace {
    pub fn new(suspension: Suspension, step: f64, recorded: &[&'static str]) -> Trace {
        let names: Vec<_> = ["time"].iter().chain(&INPUTS).chain(recorded).copied().collect();
        let columns = vec![Vec::new(); names.len()];
        Trace { suspension, step, names, columns, fmu_seconds: 0.0, out_of_range: None }
    }

    /// Appends a communication point: time, q, then the recorded values.
    pub fn push(&mut self, t: f64, q: &[f64], recorded: &[f64]) {
        let row = std::iter::once(&t).chain(q).chain(recorded);
        self.columns.iter_mut().zip(row).for_each(|(column, &x)| column.push(x));
    }

    pub fn points(&self) -> usize {
        self.columns[0].len()
    }

    /// The recorded columns (after time and q1..q4) with their names.
    pub fn recorded(&self) -> impl Iterator<Item = (&'static str, &[f64])> {
        let skip = 1 + INPUTS.len();
        self.names[skip..].iter().copied().zip(self.columns[skip..].iter().map(|c| self.analysed(c)))
    }

    /// The part of a column the reports use: t >= RMS_FROM.
    fn analysed<'a>(&self, column: &'a [f64]) -> &'a [f64] {
        let first = self.columns[0].iter().position(|&t| t >= RMS_FROM - 1e-9).unwrap_or(column.len());
        &column[first..]
    }

    /// Every `decimate`-th point from t = 0, after the names and their units.
    pub fn write_csv(&self, path: &Path, decimate: usize) -> Result<()> {
        let mut csv = BufWriter::new(File::create(path)?);
        writeln!(csv, "{}", self.names.join(","))?;
        let unit = |name: &str| if name == "time" { "s" } else { units::of(name).unwrap_or("") };
        writeln!(csv, "{}", self.names.iter().map(|name| unit(name)).collect::<Vec<_>>().join(","))?;
        for k in (0..self.points()).step_by(decimate) {
            let line: Vec<String> = self.columns.iter().map(|column| csv_number(column[k])).collect();
            writeln!(csv, "{}", line.join(","))?;
        }
        Ok(csv.flush()?)
    }
}

/// Shortest text that reads back as the same f64; exponent form only far from 1, where the
/// plain form would be long rows of zeros.
pub fn csv_number(x: f64) -> String {
    if x == 0.0 || (1e-4..1e6).contains(&x.abs()) {
        x.to_string()
    } else {
        format!("{x:e}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_numbers_read_back_exactly() {
        for x in [0.0, 0.0025, -1.5, 4.787836793695988e-16, 123456789.0, -3e-5, 1e300] {
            assert_eq!(csv_number(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x}");
        }
        assert_eq!(csv_number(0.0025), "0.0025");
        assert_eq!(csv_number(4.5e-16), "4.5e-16");
    }

    #[test]
    fn the_csv_has_names_units_and_every_nth_point() {
        let mut trace = Trace::new(Suspension::Air, 0.5, &["floor_acc_z", "floor_acc_pitch", "h_rl"]);
        for k in 0..7 {
            let t = k as f64 * 0.5;
            trace.push(t, &[0.0, 0.1, 0.2, 0.3], &[t, 1.0 - t, 2.0 * t]);
        }
        let path = std::env::temp_dir().join(format!("xtask-simulate-trace-{}.csv", std::process::id()));
        trace.write_csv(&path, 3).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::remove_file(&path).unwrap();
        let lines: Vec<_> = text.lines().collect();
        assert_eq!(lines[0], "time,q1,q2,q3,q4,floor_acc_z,floor_acc_pitch,h_rl");
        assert_eq!(lines[1], "s,m,m,m,m,m/s2,rad/s2,m");
        assert_eq!(lines[2..], ["0,0,0.1,0.2,0.3,0,1,0", "1.5,0,0.1,0.2,0.3,1.5,-0.5,3", "3,0,0.1,0.2,0.3,3,-2,6"]);
        // The reports use t >= 1 s.
        let recorded: Vec<_> = trace.recorded().collect();
        assert_eq!(recorded[2], ("h_rl", &[2.0, 3.0, 4.0, 5.0, 6.0][..]));
    }
}
