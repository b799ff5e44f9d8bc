//! Variable values: fmi2Get/Set of Real, Integer, Boolean and String, and the derivative calls
//! (input derivatives, output derivatives, directional derivatives).

use std::ffi::{c_char, CString};

use super::raw::text;
use super::{Instance, Status};

impl Instance<'_> {
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe { (self.library.api.set_real)(self.raw.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    pub fn get_real(&self, vrs: &[u32], values: &mut [f64]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_real)(self.raw.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.set_integer)(self.raw.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    pub fn get_integer(&self, vrs: &[u32], values: &mut [i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_integer)(self.raw.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
    }

    pub fn get_boolean(&self, vrs: &[u32], values: &mut [i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_boolean)(self.raw.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        })
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        // SAFETY: both arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.set_boolean)(self.raw.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        })
    }

    /// fmi2GetString; a NULL string the FMU returns reads as `None`.
    pub fn get_string(&self, vrs: &[u32], values: &mut [Option<String>]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let mut pointers: Vec<*const c_char> = vec![std::ptr::null(); vrs.len()];
        // SAFETY: both arrays hold vrs.len() elements; the FMU fills in C strings or NULL that
        // stay valid until its next call, and they are copied right away.
        let status = Status::from_raw(unsafe {
            (self.library.api.get_string)(self.raw.c, vrs.as_ptr(), vrs.len(), pointers.as_mut_ptr())
        });
        for (value, pointer) in values.iter_mut().zip(pointers) {
            // SAFETY: as above.
            *value = (!pointer.is_null()).then(|| unsafe { text(pointer) });
        }
        status
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Status {
        assert_eq!(vrs.len(), values.len(), "one value per value reference");
        let owned: Vec<CString> =
            values.iter().map(|value| CString::new(*value).expect("FMI strings have no NUL")).collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|value| value.as_ptr()).collect();
        // SAFETY: both arrays hold vrs.len() elements; the strings live through the call.
        Status::from_raw(unsafe {
            (self.library.api.set_string)(self.raw.c, vrs.as_ptr(), vrs.len(), pointers.as_ptr())
        })
    }

    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Status {
        assert!(vrs.len() == orders.len() && vrs.len() == values.len(), "one order and value per reference");
        // SAFETY: the three arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.set_real_input_derivatives)(
                self.raw.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_ptr(),
            )
        })
    }

    pub fn get_real_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &mut [f64]) -> Status {
        assert!(vrs.len() == orders.len() && vrs.len() == values.len(), "one order and value per reference");
        // SAFETY: the three arrays hold vrs.len() elements.
        Status::from_raw(unsafe {
            (self.library.api.get_real_output_derivatives)(
                self.raw.c,
                vrs.as_ptr(),
                vrs.len(),
                orders.as_ptr(),
                values.as_mut_ptr(),
            )
        })
    }

    /// fmi2GetDirectionalDerivative: dv_unknown = J·dv_known for J = ∂unknowns/∂knowns.
    pub fn get_directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        dv_known: &[f64],
        dv_unknown: &mut [f64],
    ) -> Status {
        assert_eq!(knowns.len(), dv_known.len(), "one seed per known");
        assert_eq!(unknowns.len(), dv_unknown.len(), "one result per unknown");
        // SAFETY: each array holds as many elements as the count passed with it.
        Status::from_raw(unsafe {
            (self.library.api.get_directional_derivative)(
                self.raw.c,
                unknowns.as_ptr(),
                unknowns.len(),
                knowns.as_ptr(),
                knowns.len(),
                dv_known.as_ptr(),
                dv_unknown.as_mut_ptr(),
            )
        })
    }
}
