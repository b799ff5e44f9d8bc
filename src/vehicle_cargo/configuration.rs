//! What a serialized state holds first, in both phases: the parameters (Reals, then the
//! enumerations in value-reference order) and the drive (inputs, input derivatives, road
//! velocities, valves), each value checked on the way back as fmi2Set* would check it.

use super::enumerations::{integrator, integrator_item, item, levelling, levelling_item, model_type, model_type_item};
use super::enumerations::{suspension, suspension_item};
use super::parameters::{real_parameter, real_value};
use super::variables::{self, REAL_PARAMETERS, VARIABLES};
use super::{Drive, INPUTS, ROAD_VELOCITIES, VALVES};
use crate::fmi::{ModelResult, Reader, Writer};
use crate::model::{Inputs, Params};

/// The Real parameters, in value-reference order (the layout of a serialized state).
fn real_parameters() -> impl Iterator<Item = u32> {
    REAL_PARAMETERS.iter().map(|&(vr, _, _)| vr)
}

pub(super) fn write(params: &Params, drive: &Drive, out: &mut Writer) {
    let reals: Vec<f64> = real_parameters().map(|vr| real_value(params, vr).unwrap()).collect();
    out.f64s(&reals);
    out.u8(suspension_item(params.rear_suspension) as u8);
    out.u8(integrator_item(params.integrator) as u8);
    out.u8(levelling_item(params.levelling) as u8);
    out.u8(model_type_item(params.model_type) as u8);
    out.f64s(drive.inputs.as_slice());
    out.f64s(drive.slopes.as_slice());
    out.f64s(drive.road_velocities.as_slice());
    out.f64s(&drive.valves);
}

/// What `write` wrote.
pub(super) fn read(input: &mut Reader) -> ModelResult<(Params, Drive)> {
    let mut params = Params::default();
    let reals = input.f64s()?;
    if reals.len() != real_parameters().count() {
        return Err(format!("the state holds {} parameters, this FMU has {}", reals.len(), real_parameters().count()));
    }
    for (vr, value) in real_parameters().zip(reals) {
        let v = &VARIABLES[vr as usize];
        if !value.is_finite() || v.range_violation(value).is_some() {
            return Err(format!("the state holds {} = {value}, outside its range", v.name));
        }
        *real_parameter(&mut params, vr).unwrap() = value;
    }
    let rear = input.u8()? as i32;
    params.rear_suspension = suspension(item(rear, variables::SuspensionType::from_value)?);
    let scheme = input.u8()? as i32;
    params.integrator = integrator(item(scheme, variables::Integrator::from_value)?);
    let valve = input.u8()? as i32;
    params.levelling = levelling(item(valve, variables::Levelling::from_value)?);
    let model = input.u8()? as i32;
    params.model_type = model_type(item(model, variables::ModelType::from_value)?);
    let (inputs, slopes, road_velocities) = (four(&input.f64s()?)?, four(&input.f64s()?)?, four(&input.f64s()?)?);
    let valves = input.f64s()?;
    let valves = valves.try_into().map_err(|v: Vec<f64>| format!("expected 2 valve openings, found {}", v.len()))?;
    let drive = Drive { inputs, slopes, road_velocities, valves };
    let values = drive.inputs.iter().chain(&drive.road_velocities).chain(&drive.valves);
    for (&vr, &value) in INPUTS.iter().chain(&ROAD_VELOCITIES).chain(&VALVES).zip(values) {
        let v = &VARIABLES[vr as usize];
        if !value.is_finite() || v.range_violation(value).is_some() {
            return Err(format!("the serialized state holds {} = {value}, outside {}", v.name, v.expected()));
        }
    }
    Ok((params, drive))
}

fn four(values: &[f64]) -> ModelResult<Inputs> {
    match values.len() {
        4 => Ok(Inputs::from_column_slice(finite(values)?)),
        n => Err(format!("expected 4 input values in the state, found {n}")),
    }
}

/// Refuses restored numbers that are not finite (a hostile or corrupted blob with a valid
/// checksum must not make the model run on NaN).
fn finite(values: &[f64]) -> ModelResult<&[f64]> {
    match values.iter().all(|v| v.is_finite()) {
        true => Ok(values),
        false => Err("the serialized state holds numbers that are not finite".into()),
    }
}
