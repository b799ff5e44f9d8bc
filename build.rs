//! Generates the variable table, the GUID, the final modelDescription.xml and the documentation
//! page from modelDescription/, the single source of truth of the interface.

fn main() {
    fmi2::codegen::generate(&fmi2::codegen::Sources {
        model_description: "modelDescription/VehicleCargo.xml",
        documentation: "modelDescription/documentation.html",
    });
}
