//! Generates the variable table, the GUID, the final modelDescription.xml (FMI 2.0 and its FMI
//! 3.0 translation) and the documentation page from modelDescription/, the single source of
//! truth of the interface.

fn main() {
    let sources = fmi_codegen::fmi2::Sources {
        model_description: "modelDescription/VehicleCargo.xml",
        documentation: "modelDescription/documentation.html",
    };
    fmi_codegen::fmi2::generate(&sources);
    fmi_codegen::fmi3::generate(&sources);
}
