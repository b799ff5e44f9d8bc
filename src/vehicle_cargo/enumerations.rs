//! The enumeration parameters between the variable table's items and the physics' types, in
//! both directions, as exhaustive matches: an item added to the XML does not compile until it
//! means something here.

use super::variables::{self, vr};
use crate::fmi::ModelResult;
use crate::model::{Integrator, ModelType, Params, Suspension};

pub(super) fn suspension(item: variables::SuspensionType) -> Suspension {
    match item {
        variables::SuspensionType::Air => Suspension::Air,
        variables::SuspensionType::Leaf => Suspension::Leaf,
    }
}

pub(super) fn suspension_item(suspension: Suspension) -> variables::SuspensionType {
    match suspension {
        Suspension::Air => variables::SuspensionType::Air,
        Suspension::Leaf => variables::SuspensionType::Leaf,
    }
}

pub(super) fn integrator(item: variables::Integrator) -> Integrator {
    match item {
        variables::Integrator::Exact => Integrator::Exact,
        variables::Integrator::Rk4 => Integrator::Rk4,
        variables::Integrator::Adaptive => Integrator::Adaptive,
    }
}

pub(super) fn integrator_item(integrator: Integrator) -> variables::Integrator {
    match integrator {
        Integrator::Exact => variables::Integrator::Exact,
        Integrator::Rk4 => variables::Integrator::Rk4,
        Integrator::Adaptive => variables::Integrator::Adaptive,
    }
}

pub(super) fn model_type(item: variables::ModelType) -> ModelType {
    match item {
        variables::ModelType::Linear => ModelType::Linear,
        variables::ModelType::Nonlinear => ModelType::Nonlinear,
    }
}

pub(super) fn model_type_item(model: ModelType) -> variables::ModelType {
    match model {
        ModelType::Linear => variables::ModelType::Linear,
        ModelType::Nonlinear => variables::ModelType::Nonlinear,
    }
}

pub(super) fn item<T>(value: i32, from_value: fn(i32) -> Option<T>) -> ModelResult<T> {
    from_value(value).ok_or_else(|| format!("{value} is not an item"))
}

pub(super) fn levelling(item: variables::Levelling) -> bool {
    match item {
        variables::Levelling::Off => false,
        variables::Levelling::On => true,
    }
}

pub(super) fn levelling_item(on: bool) -> variables::Levelling {
    match on {
        false => variables::Levelling::Off,
        true => variables::Levelling::On,
    }
}

/// The enumeration parameter `vr`'s item value.
pub(super) fn enumeration(params: &Params, vr: u32) -> ModelResult<i32> {
    match vr {
        vr::REARSUSPENSION => Ok(suspension_item(params.rear_suspension) as i32),
        vr::INTEGRATOR => Ok(integrator_item(params.integrator) as i32),
        vr::LEVELLING => Ok(levelling_item(params.levelling) as i32),
        vr::MODELTYPE => Ok(model_type_item(params.model_type) as i32),
        _ => Err(format!("value reference {vr} is not an Integer")),
    }
}
