//! The GUID: a fingerprint of the interface an importer sees.

use std::fmt::Write as _;

use super::description::Description;

/// FNV-1a over 128 bits: a stable fingerprint with no dependency.
fn fnv1a128(data: &[u8]) -> u128 {
    let mut h: u128 = 0x6c62272e07bb014262b821756295c58d;
    for &b in data {
        h ^= b as u128;
        h = h.wrapping_mul(0x0000000001000000000000000000013B);
    }
    h
}

/// The GUID is a fingerprint of the interface (every attribute of every variable and its type,
/// descriptions aside), so it changes exactly when an importer's view of the table changes.
pub(super) fn guid(d: &Description) -> String {
    let mut canon = format!("{}\n", d.model_identifier);
    for v in &d.vars {
        for (k, val) in v.attrs.iter().filter(|(k, _)| *k != "description") {
            write!(canon, "{k}={val};").unwrap();
        }
        write!(canon, "{}:", v.type_name).unwrap();
        for (k, val) in &v.type_attrs {
            write!(canon, "{k}={val};").unwrap();
        }
        if !v.dependencies.is_empty() {
            write!(canon, "depends on {:?}", v.dependencies).unwrap();
        }
        canon.push('\n');
    }
    writeln!(canon, "{:?}", d.enums).unwrap();
    if d.event_indicators > 0 {
        writeln!(canon, "event indicators: {:?}", d.event_indicator_names).unwrap();
    }
    let h = format!("{:032x}", fnv1a128(canon.as_bytes()));
    format!("{{{}-{}-{}-{}-{}}}", &h[0..8], &h[8..12], &h[12..16], &h[16..20], &h[20..32])
}
