//! Every kernel path of the real cdylib gives the same bits (docs/performance.md): the README's
//! packaging case (class C at 25 m/s) with a new RF every 100 steps and a proportional valve
//! (an opening never seen before every step) at the end, run once per path in a process of its
//! own with `VEHICLECARGO_KERNEL` set, every output of every step compared bit for bit. A path
//! this CPU lacks, or an unknown name, is refused with a warning naming the variable, and the
//! widest path runs.

#[path = "common/mod.rs"]
mod common;

use road::{Coherence, Profile, Road};
use vehicle_cargo::model::kernels::{Kernel, FORCE};
use vehicle_cargo::package::GUID;
use xtask::host::{Instance, Library, Status};
use xtask::model::{vr, INPUTS, OUTPUTS};

const H: f64 = 0.0025;
const STEPS: usize = 1200;
/// The last steps, each with a new opening of valve_rl.
const PROPORTIONAL: usize = 40;

/// What a child prints: the digest of every output's bits at every step, and the warnings.
fn child_run(kernel: &str) -> (String, Vec<String>) {
    let output = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "kernel_child", "--ignored", "--nocapture", "--test-threads=1"])
        .env(FORCE, kernel)
        .output()
        .unwrap();
    let text = format!("{}{}", String::from_utf8_lossy(&output.stdout), String::from_utf8_lossy(&output.stderr));
    assert!(output.status.success() && text.contains("1 passed"), "{kernel}: kernel_child failed:\n{text}");
    // (libtest's "test kernel_child ... " may precede a line.)
    let after =
        |tag: &'static str| text.lines().filter_map(move |l| l.split_once(tag).map(|(_, rest)| rest.to_owned()));
    let digest = after("digest: ").next().expect("a digest");
    let warnings = after("warning: ").collect();
    (digest, warnings)
}

#[test]
fn every_kernel_path_gives_the_same_bits() {
    common::cdylib();
    let (expected, warnings) = child_run("baseline");
    assert!(warnings.is_empty(), "baseline: {warnings:?}");
    let available: Vec<&str> = Kernel::available().iter().map(|k| k.name()).collect();
    eprintln!("paths this CPU has: {available:?}");
    for name in ["avx2", "avx512", "avx1024"] {
        let (digest, warnings) = child_run(name);
        assert_eq!(digest, expected, "{name}: the outputs differ from the baseline's");
        if available.contains(&name) {
            assert!(warnings.is_empty(), "{name}: {warnings:?}");
        } else {
            let why = if name == "avx1024" {
                "it is none of baseline, avx2, avx512"
            } else {
                "this CPU lacks its instructions"
            };
            let named = format!("{FORCE} = \"{name}\" cannot be used ({why})");
            assert!(warnings.iter().any(|w| w.contains(&named)), "{name}: {warnings:?}");
        }
    }
}

#[test]
#[ignore = "run by every_kernel_path_gives_the_same_bits, once per VEHICLECARGO_KERNEL"]
fn kernel_child() {
    let library = Library::load(common::cdylib()).unwrap_or_else(|error| panic!("{error}"));
    let mut fmu =
        Instance::instantiate(&library, "kernels", GUID, false).unwrap_or_else(|rejected| panic!("{rejected}"));
    let mut road = Road::new(Profile::with("C".parse().unwrap(), 1, Coherence::Correlation(0.0)), Vec::new(), 6.5);
    assert_eq!(fmu.setup_experiment(None, 0.0, None), Status::Ok);
    assert_eq!(fmu.enter_initialization_mode(), Status::Ok);
    assert_eq!(fmu.set_real(&INPUTS.map(vr), &road.wheels(0.0)), Status::Ok);
    assert!(matches!(fmu.exit_initialization_mode(), Status::Ok | Status::Warning), "{:#?}", fmu.log());
    // FNV-1a over the bits of every output of every step.
    let mut digest: u64 = 0xcbf2_9ce4_8422_2325;
    for k in 0..STEPS {
        let t = k as f64 * H;
        if k % 100 == 50 {
            assert_eq!(fmu.set_real(&[vr("RF")], &[0.4e6 + 1e3 * k as f64]), Status::Ok);
        }
        if k >= STEPS - PROPORTIONAL {
            assert_eq!(fmu.set_real(&[vr("valve_rl")], &[0.3 + 0.01 * (k % 50) as f64]), Status::Ok);
        }
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &road.wheels(25.0 * t)), Status::Ok);
        assert!(matches!(fmu.do_step(t, H), Status::Ok | Status::Warning), "t = {t}: {:#?}", fmu.log());
        let mut y = [f64::NAN; OUTPUTS.len()];
        assert_eq!(fmu.get_real(&OUTPUTS.map(vr), &mut y), Status::Ok);
        for byte in y.iter().flat_map(|v| v.to_bits().to_le_bytes()) {
            digest = (digest ^ u64::from(byte)).wrapping_mul(0x0100_0000_01b3);
        }
    }
    println!("digest: {digest:016x}");
    for record in fmu.log().into_iter().filter(|r| r.status == Status::Warning && r.message.contains(FORCE)) {
        println!("warning: {}", record.message);
    }
}
