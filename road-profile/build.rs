//! Generates RoadProfile's variable table, GUID, final modelDescription.xml and documentation
//! page from modelDescription/, the single source of truth of its interface.

fn main() {
    fmi_codegen::fmi2::generate(&fmi_codegen::fmi2::Sources {
        model_description: "modelDescription/RoadProfile.xml",
        documentation: "modelDescription/documentation.html",
    });
}
