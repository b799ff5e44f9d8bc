//! The FMU's linearization read through FMI itself, as any importer could: a Model Exchange
//! instance initialized with the case's start values, then fmi2GetDirectionalDerivative of the
//! state derivatives and the outputs with respect to the states and the road inputs, one known
//! at a time: ẋ = A·x + B·u, y = C·x + D·u about the initial state, u = (q1..q4, q1_vel..q4_vel).
//! The states are the model description's own (ModelStructure/Derivatives, each derivative's
//! `derivative` attribute naming its state), nothing of the model's source.

use nalgebra::DMatrix;

use crate::cosim::Fmu;
use crate::engine::run::enter_initialization;
use crate::engine::Case;
use crate::host::Instance;
use crate::Result;

/// The road inputs, then their velocities (the tyre damping's, which Model Exchange takes as
/// inputs of their own: zero columns with the default Ct = 0).
pub const INPUTS: [&str; 8] = ["q1", "q2", "q3", "q4", "q1_vel", "q2_vel", "q3_vel", "q4_vel"];

/// The linear model's matrices about the case's operating point.
#[derive(Debug, Clone, PartialEq)]
pub struct Linear {
    pub a: DMatrix<f64>,
    /// Columns in [`INPUTS`]' order.
    pub b: DMatrix<f64>,
    /// Rows in the case's output order.
    pub c: DMatrix<f64>,
    pub d: DMatrix<f64>,
}

/// A linearization with what the initialization gave: the copies' values, the outputs at the
/// operating point and the FMU's own wheelbase L1 + L2.
#[derive(Debug, Clone, PartialEq)]
pub struct Point {
    pub linear: Linear,
    pub copied: Vec<(String, f64)>,
    pub initial: Vec<f64>,
    pub wheelbase: f64,
}

/// The ModelType item of the linear model: the only one a spectral analysis is exact for.
const LINEAR_MODEL: i32 = 1;

/// `(state, derivative)` value references in the model description's state order.
pub fn states(model_description: &str) -> Result<Vec<(u32, u32)>> {
    let chunks: Vec<&str> = model_description
        .split("<ScalarVariable")
        .skip(1)
        .map(|chunk| &chunk[..chunk.find("</ScalarVariable>").unwrap_or(chunk.len())])
        .collect();
    let attribute = |chunk: &str, key: &str| -> Option<usize> {
        let key = format!(" {key}=\"");
        let start = chunk.find(&key)? + key.len();
        chunk[start..start + chunk[start..].find('"')?].parse().ok()
    };
    let vr = |index: usize| -> Result<u32> {
        let chunk = chunks.get(index.wrapping_sub(1)).ok_or(format!("no variable of index {index}"))?;
        let vr = attribute(chunk, "valueReference").ok_or(format!("variable {index} has no valueReference"))?;
        Ok(u32::try_from(vr)?)
    };
    let Some(start) = model_description.find("<Derivatives>") else { return Ok(Vec::new()) };
    let end = model_description[start..].find("</Derivatives>").ok_or("Derivatives not closed")? + start;
    model_description[start..end]
        .split("<Unknown")
        .skip(1)
        .map(|unknown| {
            let index = attribute(unknown, "index").ok_or("a Derivatives Unknown without an index")?;
            let chunk = chunks.get(index.wrapping_sub(1)).ok_or(format!("no variable of index {index}"))?;
            let state = attribute(chunk, "derivative").ok_or(format!("variable {index} is no derivative"))?;
            Ok((vr(state)?, vr(index)?))
        })
        .collect()
}

/// A, B, C, D of `fmu` for `case` (its start values and copies; the road inputs zero, so the
/// operating point is the static equilibrium). Refuses the nonlinear model, naming the case.
pub fn linearize(fmu: &Fmu, case: &Case) -> Result<Point> {
    let states = states(fmu.model_description())?;
    if states.is_empty() {
        return Err(format!("{}: the model description lists no continuous states", case.id).into());
    }
    let mut me = fmu.instantiate_model_exchange("spectral")?;
    let copied = enter_initialization(fmu, &mut me, case)?;
    let mut axles = [0.0; 2];
    let status = me.get_real(&fmu.vrs(&["L1", "L2"])?, &mut axles);
    me.check(status, "fmi2GetReal(L1, L2)")?;
    let mut model = [0];
    let status = me.get_integer(&fmu.vrs(&["modelType"])?, &mut model);
    me.check(status, "fmi2GetInteger(modelType)")?;
    if model[0] != LINEAR_MODEL {
        return Err(format!(
            "case {}: the spectral method needs the linear model, and this case sets modelType = {} \
             (the nonlinear mode's lift-off and gas laws have no transfer function: run it in the time domain)",
            case.id, model[0]
        )
        .into());
    }
    let status = me.exit_initialization_mode();
    me.check(status, "fmi2ExitInitializationMode")?;
    let status = me.enter_continuous_time_mode();
    me.check(status, "fmi2EnterContinuousTimeMode")?;

    let outputs: Vec<&str> = case.outputs.iter().map(String::as_str).collect();
    let mut initial = vec![0.0; outputs.len()];
    let status = me.get_real(&fmu.vrs(&outputs)?, &mut initial);
    me.check(status, "fmi2GetReal(outputs)")?;
    let (n, ny) = (states.len(), outputs.len());
    let unknowns: Vec<u32> = states.iter().map(|&(_, derivative)| derivative).chain(fmu.vrs(&outputs)?).collect();
    let knowns: Vec<u32> = states.iter().map(|&(state, _)| state).chain(fmu.vrs(&INPUTS)?).collect();
    let mut jacobian = DMatrix::zeros(n + ny, knowns.len());
    let mut column = vec![0.0; n + ny];
    for (j, &known) in knowns.iter().enumerate() {
        let status = me.get_directional_derivative(&unknowns, &[known], &[1.0], &mut column);
        me.check(status, format_args!("fmi2GetDirectionalDerivative(d/d vr {known})"))?;
        if let Some(bad) = column.iter().position(|v| !v.is_finite()) {
            return Err(
                format!("case {}: a directional derivative is not finite (row {bad}, known {known})", case.id).into()
            );
        }
        jacobian.column_mut(j).copy_from_slice(&column);
    }
    refuse_kinks(&mut me, fmu, case, n, &outputs, &initial)?;
    let status = me.terminate();
    me.check(status, "fmi2Terminate")?;
    let linear = Linear {
        a: jacobian.view((0, 0), (n, n)).into_owned(),
        b: jacobian.view((0, n), (n, INPUTS.len())).into_owned(),
        c: jacobian.view((n, 0), (ny, n)).into_owned(),
        d: jacobian.view((n, n), (ny, INPUTS.len())).into_owned(),
    };
    Ok(Point { linear, copied, initial, wheelbase: axles[0] + axles[1] })
}

/// How far each known is moved to look for a kink, relative to its value (at least 1 unit).
const PROBE: f64 = 1e-6;

/// An output with a kink at the operating point has no transfer function there (the cushion
/// margins are a minimum over four corners, all equal at rest: the linearization of one corner
/// would be taken for the whole). Each of the `n` states and each road input is moved by ±δ
/// through fmi2SetContinuousStates or fmi2SetReal: an output that is linear there changes by
/// opposite amounts (to rounding), one with a kink by amounts of one sign. Refuses the first
/// such output, naming it; else leaves the instance at the operating point.
fn refuse_kinks(me: &mut Instance, fmu: &Fmu, case: &Case, n: usize, outputs: &[&str], y0: &[f64]) -> Result<()> {
    let (vrs, road) = (fmu.vrs(outputs)?, fmu.vrs(&INPUTS[..4])?);
    let mut x0 = vec![0.0; n];
    let status = me.get_continuous_states(&mut x0);
    me.check(status, "fmi2GetContinuousStates")?;
    let mut y = [vec![0.0; y0.len()], vec![0.0; y0.len()]];
    for known in 0..n + road.len() {
        for (side, sign) in [(0, 1.0), (1, -1.0), (2, 0.0)] {
            let status = if known < n {
                let mut x = x0.clone();
                x[known] += sign * PROBE * x0[known].abs().max(1.0);
                me.set_continuous_states(&x)
            } else {
                me.set_real(&road[known - n..=known - n], &[sign * PROBE])
            };
            me.check(status, "fmi2SetContinuousStates or fmi2SetReal (looking for kinks)")?;
            if let Some(y) = y.get_mut(side) {
                let status = me.get_real(&vrs, y);
                me.check(status, "fmi2GetReal(outputs)")?;
            }
        }
        for (o, &at) in y0.iter().enumerate() {
            let moved = [y[0][o] - at, y[1][o] - at];
            let (curved, slope) = ((moved[0] + moved[1]).abs(), (moved[0] - moved[1]).abs() / 2.0);
            if curved > PROBE * slope + 1e-9 * at.abs() {
                return Err(format!(
                    "case {}: output {} has a kink at the operating point (moving state or input {known} by ±δ \
                     changes it by {:.3e} and {:.3e}): no transfer function gives its figures; leave it out of \
                     the spectral method's outputs or run it in the time domain",
                    case.id, outputs[o], moved[0], moved[1]
                )
                .into());
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn states_are_read_from_the_model_structure() {
        let md = r#"<ModelVariables>
            <ScalarVariable name="x" valueReference="10"/>
            <ScalarVariable name="v" valueReference="11"><Real derivative="1"/></ScalarVariable>
            <ScalarVariable name="a" valueReference="12"><Real derivative="2"/></ScalarVariable>
            </ModelVariables><ModelStructure><Derivatives>
            <Unknown index="3" dependencies="2"/><Unknown index="2"/>
            </Derivatives></ModelStructure>"#;
        assert_eq!(states(md).unwrap(), [(11, 12), (10, 11)]);
        assert!(states("<Derivatives><Unknown index=\"4\"/></Derivatives>").is_err());
        let real = states(vehicle_cargo_model_description()).unwrap();
        assert_eq!(real.len(), vehicle_cargo::package::STATES.len());
        for (read, compiled) in real.iter().zip(vehicle_cargo::package::STATES) {
            assert_eq!(*read, (compiled.state, compiled.derivative));
        }
    }

    fn vehicle_cargo_model_description() -> &'static str {
        vehicle_cargo::package::MODEL_DESCRIPTION_XML
    }
}
