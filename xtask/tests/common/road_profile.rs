//! RoadProfile for the tests that drive it through its real debug cdylib: the library, its
//! rendered modelDescription and the value references read from it (so they cannot drift from
//! the binary's).

use std::sync::OnceLock;

use xtask::host::Library;

pub fn library() -> Library {
    Library::load(super::road_profile_cdylib()).unwrap_or_else(|error| panic!("{error}"))
}

/// RoadProfile's modelDescription.xml, rendered as its build.rs does (GUID included).
pub fn texts() -> &'static xtask::archive::Texts {
    static TEXTS: OnceLock<xtask::archive::Texts> = OnceLock::new();
    TEXTS.get_or_init(|| xtask::archive::ROAD_PROFILE.texts().unwrap())
}

/// The value reference of `name`, read from the XML.
pub fn vr(name: &str) -> u32 {
    let xml = &texts().model_description;
    let tag = format!("name=\"{name}\" valueReference=\"");
    let at = xml.find(&tag).unwrap_or_else(|| panic!("RoadProfile has no variable {name:?}")) + tag.len();
    xml[at..].split('"').next().unwrap().parse().unwrap()
}
