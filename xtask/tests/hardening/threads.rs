//! Concurrency and determinism.

use super::*;

/// Run `k` (0..8): its own parameters and road, 2,000 steps; every output and local as bits.
fn run_number(api: Api, k: usize) -> Vec<u64> {
    let fmu = Fmu::with(api, &format!("run {k}"));
    assert_eq!(
        fmu.set_integer(&[vr("rearSuspension"), vr("integrator")], &[1 + (k % 2) as c_int, 1 + (k / 2 % 2) as c_int]),
        OK
    );
    // Each load with its levelled P10 (no warning).
    assert_eq!(fmu.set_integer(&[vr("levelling")], &[2]), OK);
    assert_eq!(fmu.set_real(&[vr("RF"), vr("Mc")], &[0.5e6 * (1 + k) as f64, 1000.0 + 500.0 * k as f64]), OK);
    fmu.initialize(road(0.0));
    let mut out = Vec::new();
    for n in 0..2000 {
        let t = n as f64 * H;
        let q = road(t + 0.1 * k as f64);
        assert_eq!(fmu.set_real(&INPUTS.map(vr), &q), OK);
        let status = fmu.do_step(t, H);
        assert!(fmu.stepped(status), "step {n}: {status} {:#?}", fmu.log());
        if n % 10 == 0 {
            out.extend(fmu.reals(&observed()).iter().map(|v| v.to_bits()));
        }
    }
    out
}

#[test]
fn eight_threads_stepping_at_once_equal_eight_sequential_runs_bit_for_bit() {
    let api = api();
    let sequential: Vec<Vec<u64>> = (0..8).map(|k| run_number(api, k)).collect();
    for round in 0..2 {
        let barrier = std::sync::Barrier::new(8);
        let parallel: Vec<Vec<u64>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..8)
                .map(|k| {
                    let barrier = &barrier;
                    s.spawn(move || {
                        barrier.wait();
                        run_number(api, k)
                    })
                })
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect()
        });
        for k in 0..8 {
            assert!(parallel[k] == sequential[k], "round {round}: thread {k} differs from its sequential run");
        }
    }
    // Determinism: again, in another order, after all that: the same bits.
    for k in (0..8).rev() {
        assert!(run_number(api, k) == sequential[k], "run {k} is not reproducible");
    }
}

/// Instances created on one thread, stepped on another and freed on a third.
#[test]
fn an_instance_may_move_between_threads() {
    let fmu = std::thread::spawn(|| {
        let fmu = Fmu::new("mover");
        fmu.initialize(road(0.0));
        fmu
    })
    .join()
    .unwrap();
    let fmu = std::thread::spawn(move || {
        for k in 0..100 {
            assert_eq!(fmu.do_step(k as f64 * H, H), OK);
        }
        fmu
    })
    .join()
    .unwrap();
    std::thread::spawn(move || drop(fmu)).join().unwrap();
}
