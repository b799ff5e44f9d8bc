//! The choice of the kernel path.

use super::*;

#[test]
fn without_the_variable_the_widest_path_runs() {
    let (kernel, complaint) = choose(None);
    assert_eq!((kernel, complaint), (Kernel::widest(), None));
    assert_eq!(Kernel::available()[0].name(), "baseline");
}

#[test]
fn a_path_this_cpu_has_is_followed() {
    for kernel in Kernel::available() {
        assert_eq!(choose(Some(kernel.name())), (kernel, None));
    }
}

/// An unknown name, or one this CPU cannot run, is refused with a message naming the variable,
/// the value and the reason, and the widest path runs: never code the CPU lacks.
#[test]
fn an_unknown_or_unavailable_path_is_refused_by_name() {
    let (kernel, complaint) = choose(Some("avx1024"));
    assert_eq!(kernel, Kernel::widest());
    let complaint = complaint.expect("a complaint");
    assert!(complaint.contains("VEHICLECARGO_KERNEL = \"avx1024\"") && complaint.contains("none of"), "{complaint}");
    for (width, name) in WIDTHS {
        let (kernel, complaint) = choose(Some(name));
        match available(width) {
            true => assert_eq!((kernel.name(), complaint), (name, None)),
            false => {
                assert_eq!(kernel, Kernel::widest());
                assert!(complaint.expect("a complaint").contains("lacks its instructions"), "{name}");
            }
        }
    }
}
