//! §3.2's two-mass chain: eigenvalues, mode shapes, and the printed off-line weights.

use c40_peripherals::bench::discretize::{dlsim_siso_input, tustin, StateSpace};
use c40_peripherals::bench::structure::{StructureConfig, TwoDofConfig};
use c40_peripherals::identify::{
    modal_from_weights_2dof, offline_weights_2dof, weights_2dof_from_modes,
};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const PRINTED_WEIGHTS: [f64; 7] = [1.2213, -1.1787, 1.1706, -0.9650, 0.0902, 0.1760, 0.0857];
/// §3.2, second run (excitation and response at point 1).
const PRINTED_WEIGHTS_11: [f64; 7] = [1.2213, -1.1787, 1.1706, -0.9650, 0.2056, -0.0547, 0.2011];

/// DDOFSIM.M's continuous model, built the way the m-file builds it (modal coordinates):
/// Ac = [0 I; −Ω² −2ZΩ], Bc = [0; Eᵀ M^{-1/2}], Cc = [M^{-1/2}E(−Ω²)  M^{-1/2}E(−2ZΩ)],
/// Dc = M^{-1/2} E Eᵀ M^{-1/2}.
fn ddofsim_model(cfg: &TwoDofConfig) -> StateSpace {
    let modes = cfg.modes().unwrap();
    let phi = DMatrix::from_fn(2, 2, |p, i| modes[i].2[p]); // Φ = M^{-1/2}E, columns = modes
    let w2 = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(2, |i, _| modes[i].0.powi(2)));
    let tzw = DMatrix::from_diagonal(&nalgebra::DVector::from_fn(2, |i, _| {
        2.0 * modes[i].1 * modes[i].0
    }));
    let mut a = DMatrix::zeros(4, 4);
    a.view_mut((0, 2), (2, 2))
        .copy_from(&DMatrix::identity(2, 2));
    a.view_mut((2, 0), (2, 2)).copy_from(&(-&w2));
    a.view_mut((2, 2), (2, 2)).copy_from(&(-&tzw));
    let mut b = DMatrix::zeros(4, 2);
    // Eᵀ M^{-1/2} = (M^{-1/2} E)ᵀ = Φᵀ.
    b.view_mut((2, 0), (2, 2)).copy_from(&phi.transpose());
    let mut c = DMatrix::zeros(2, 4);
    c.view_mut((0, 0), (2, 2)).copy_from(&(&phi * -&w2));
    c.view_mut((0, 2), (2, 2)).copy_from(&(&phi * -&tzw));
    let d = &phi * phi.transpose();
    StateSpace { a, b, c, d }
}

fn randn(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

/// DDOFSIM.M's off-line run: np = 1024 samples of randn at point EP, Tustin at fs, response at
/// point RP, pinv of the eq. 2.19 regressors.
fn ddofsim_offline(model: &StateSpace, fs: f64, ep: usize, rp: usize, seed: u64) -> [f64; 7] {
    let sysd = tustin(model, 1.0 / fs).unwrap();
    let exc = randn(1024, seed);
    let acc = dlsim_siso_input(&sysd, ep - 1, &exc);
    offline_weights_2dof(&exc, &acc[rp - 1]).unwrap()
}

#[test]
fn eigenvalues_and_mode_shapes_match_section_3_2() {
    let cfg = TwoDofConfig::default();
    let ss = cfg.physical_state_space().unwrap();
    let mut ev: Vec<_> =
        ss.a.complex_eigenvalues()
            .iter()
            .cloned()
            .filter(|l| l.im > 0.0)
            .collect();
    ev.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    assert_eq!(ev.len(), 2);
    let f: Vec<f64> = ev
        .iter()
        .map(|l| l.norm() / (2.0 * std::f64::consts::PI))
        .collect();
    let z: Vec<f64> = ev.iter().map(|l| -l.re / l.norm()).collect();
    println!(
        "eigenvalues {ev:?}: f = {f:?} Hz, ζ = {z:?}, ω = {:?} rad/s",
        ev.iter().map(|l| l.norm()).collect::<Vec<_>>()
    );
    // §3.2: 11.8 Hz (74 rad/s), ζ 0.004; 52 Hz (326 rad/s), ζ 0.016.
    assert!((f[0] - 11.8).abs() < 0.05, "{f:?}");
    assert!((f[1] - 52.0).abs() < 0.5, "{f:?}");
    assert!((ev[0].norm() - 74.0).abs() < 0.5);
    assert!((ev[1].norm() - 326.0).abs() < 0.5);
    assert!((z[0] - 0.004).abs() < 0.0005, "{z:?}");
    assert!((z[1] - 0.016).abs() < 0.0005, "{z:?}");

    // Mass-normalised mode shapes (ΦᵀMΦ = I), sign: positive at point 2.
    let modes = cfg.modes().unwrap();
    println!("mode shapes {:?} {:?}", modes[0].2, modes[1].2);
    let printed = [[0.384, 0.431], [-0.431, 0.384]];
    for (m, p) in modes.iter().zip(printed) {
        for j in 0..2 {
            assert!((m.2[j] - p[j]).abs() < 0.0005, "{:?} vs {p:?}", m.2);
        }
    }
    let phi = DMatrix::from_fn(2, 2, |p, i| modes[i].2[p]);
    let id = phi.transpose() * cfg.mass() * &phi;
    assert!((id - DMatrix::<f64>::identity(2, 2)).amax() < 1e-12);
    // Modal frequencies from the symmetric eigenproblem agree with the state matrix's.
    assert!((modes[0].0 - ev[0].norm()).abs() < 1e-6 * modes[0].0);
    assert!((modes[1].0 - ev[1].norm()).abs() < 1e-6 * modes[1].0);
}

#[test]
fn modal_and_physical_realizations_have_the_same_frf() {
    let cfg = TwoDofConfig::default();
    let modal = ddofsim_model(&cfg);
    let phys = cfg.physical_state_space().unwrap();
    let s_cfg = StructureConfig::TwoDof(cfg.clone());
    for f in [1.0, 11.8, 30.0, 51.9, 200.0] {
        let s = nalgebra::Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let h1 = modal.transfer_continuous(s).unwrap();
        let h2 = phys.transfer_continuous(s).unwrap();
        let scale = h2.iter().map(|v| v.norm()).fold(1.0, f64::max);
        assert!((&h1 - &h2).iter().all(|d| d.norm() < 1e-9 * scale), "f={f}");
        // The 1-in/1-out model the bench uses: force at 1, acceleration at 2.
        let h12 = s_cfg
            .state_space(1, 2)
            .unwrap()
            .transfer_continuous(s)
            .unwrap();
        assert!((h12[(0, 0)] - h2[(1, 0)]).norm() < 1e-9 * scale);
    }
}

#[test]
fn tustin_offline_weights_match_the_printed_run() {
    let cfg = TwoDofConfig::default();
    let modal = ddofsim_model(&cfg);
    let fs = 128.0;
    // First run: excitation at point 1, response at point 2.
    let w = ddofsim_offline(&modal, fs, 1, 2, 1);
    println!("off-line weights (EP 1, RP 2): {w:.4?}");
    for (i, (a, b)) in w.iter().zip(PRINTED_WEIGHTS).enumerate() {
        assert!((a - b).abs() <= 0.0005, "W{} = {a:.5}, printed {b}", i + 1);
    }
    // The regression is exact for a Tustin-simulated model from rest, so the weights do not
    // depend on the noise realization (nor on the realization of the model).
    let phys = cfg.physical_state_space().unwrap();
    for seed in [2, 3, 99] {
        let w2 = ddofsim_offline(&modal, fs, 1, 2, seed);
        let w3 = ddofsim_offline(&phys, fs, 1, 2, seed);
        for i in 0..7 {
            assert!((w2[i] - w[i]).abs() < 1e-9, "seed {seed}: {w2:?} vs {w:?}");
            assert!((w3[i] - w[i]).abs() < 1e-9, "seed {seed}: {w3:?} vs {w:?}");
        }
    }
    // And they are eq. 2.19 applied to eq. 2.5's coefficients of the model's modes.
    let m = StructureConfig::TwoDof(cfg.clone())
        .modal_parameters(1, 2)
        .unwrap();
    let wa = weights_2dof_from_modes(&m[0], &m[1], fs);
    for i in 0..7 {
        assert!((wa[i] - w[i]).abs() < 1e-9, "{wa:?} vs {w:?}");
    }
    // DDOFSIM.M's extraction (Newton on eq. 2.26 from x0 = 1, 20 steps) gives back §3.2's
    // off-line modal parameters: 74.1 rad/s, 0.004, 0.1655; 326 rad/s, 0.016, −0.1655.
    let est = modal_from_weights_2dof(&w, fs, 1.0, 20);
    println!("off-line modal parameters: {est:?}");
    assert!((est[0].omega - 74.1).abs() < 0.05);
    assert!((est[0].zeta - 0.004).abs() < 0.0005);
    assert!((est[0].modal_constant - 0.1655).abs() < 0.00005);
    assert!((est[1].omega - 326.0).abs() < 0.5);
    assert!((est[1].zeta - 0.016).abs() < 0.0005);
    assert!((est[1].modal_constant + 0.1655).abs() < 0.00005);

    // Second run: excitation and response at point 1.
    let w11 = ddofsim_offline(&modal, fs, 1, 1, 1);
    println!("off-line weights (EP 1, RP 1): {w11:.4?}");
    for (i, (a, b)) in w11.iter().zip(PRINTED_WEIGHTS_11).enumerate() {
        assert!((a - b).abs() <= 0.0005, "W{} = {a:.5}, printed {b}", i + 1);
    }
    let est11 = modal_from_weights_2dof(&w11, fs, 1.0, 20);
    println!("off-line modal parameters (1,1): {est11:?}");
    assert!((est11[0].modal_constant - 0.1474).abs() < 0.0005);
    assert!((est11[1].modal_constant - 0.186).abs() < 0.0005);
}

#[test]
fn ddofsim_printed_stiffness_does_not_reproduce_the_weights() {
    // DDOFSIM.M as printed has k1 = k2 = 50 kN/m: its weights are far from §3.2's numbers,
    // which is why the bench follows §3.2's text (35 and 150 kN/m), as DESIGN.md says.
    let cfg = TwoDofConfig {
        k1: 50_000.0,
        k2: 50_000.0,
        ..Default::default()
    };
    let w = ddofsim_offline(&ddofsim_model(&cfg), 128.0, 1, 2, 1);
    println!("with k1 = k2 = 50 kN/m: {w:.4?}");
    let worst = w
        .iter()
        .zip(PRINTED_WEIGHTS)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst > 0.05, "{w:?}");
}

/// Eq. 2.5 then eq. 2.19, written out in the test.
fn printed_model_weights(f: [f64; 2], z: [f64; 2], a: [f64; 2], fs: f64) -> [f64; 7] {
    let sec = |i: usize| {
        let w = 2.0 * std::f64::consts::PI * f[i];
        let den = 4.0 * fs * fs + 4.0 * z[i] * w * fs + w * w;
        (
            4.0 * a[i] * fs * fs / den,
            (-8.0 * fs * fs + 2.0 * w * w) / den,
            (4.0 * fs * fs - 4.0 * z[i] * w * fs + w * w) / den,
        )
    };
    let ((b1, a11, a12), (b2, a21, a22)) = (sec(0), sec(1));
    [
        -(a11 + a21),
        -(a12 + a21 * a11 + a22),
        -(a21 * a12 + a22 * a11),
        -(a22 * a12),
        b1 + b2,
        a21 * b1 + a11 * b2,
        b1 * a22 + b2 * a12,
    ]
}

#[test]
fn tustin_plant_on_the_bench_reruns_section_3_2() {
    use c40_peripherals::bench::{Bench, BenchConfig, Discretization};
    use c40_peripherals::identify::{fit, sections, Lead, Model};
    let mut cfg = BenchConfig::two_dof();
    cfg.plant.discretization = Discretization::Tustin;
    cfg.sensors.noise_rms_v = [0.0, 0.0];
    // The chain's modes (from the eigenproblem, checked against §3.2 above).
    let m = StructureConfig::TwoDof(TwoDofConfig::default()).modal_parameters(1, 2).unwrap();
    // §3.2's rates: 110 (Case 1), 128 (the printed run, Case 2), 256 (Cases 3-4), 1024 (Case 5);
    // the DM at a whole multiple of each.
    for (fs, dm) in [(110.0, 110.0 * 40.0), (128.0, 16000.0), (256.0, 32000.0), (1024.0, 4096.0)] {
        cfg.plant.rate_hz = Some(fs);
        let every = (dm / fs) as usize;
        let (mut u, mut y) = (Vec::new(), Vec::new());
        for s in Bench::new(&cfg, dm).unwrap().skip(3).step_by(every).take(2048) {
            u.push(s.volts[1]);
            y.push(s.volts[0]);
        }
        let w = fit(Model::TwoDof, &u, &y, Lead::Skip).unwrap();
        // The kernels see volts; the sensors are equal (0.03 V per unit), so V/V = 1/kg.
        let want = printed_model_weights(
            [m[0].freq_hz, m[1].freq_hz],
            [m[0].zeta, m[1].zeta],
            [m[0].modal_constant, m[1].modal_constant],
            fs,
        );
        println!("fs {fs}: W = {w:.4?}");
        for i in 0..7 {
            assert!((w[i] - want[i]).abs() < 1e-6, "fs {fs} W{}: {} vs {}", i + 1, w[i], want[i]);
        }
        if fs == 128.0 {
            for (i, (a, b)) in w.iter().zip(PRINTED_WEIGHTS).enumerate() {
                assert!((a - b).abs() <= 5e-4, "W{} = {a:.5}, printed {b}", i + 1);
            }
            let s = sections(Model::TwoDof, &w, fs).unwrap();
            let (m1, m2) = (s[0].bilinear.unwrap(), s[1].bilinear.unwrap());
            // §3.2: 74.1 rad/s, 0.004, 0.1655; 326 rad/s, 0.016, −0.1655.
            assert!((m1.omega - 74.1).abs() < 0.05 && (m1.zeta - 0.004).abs() < 5e-4);
            assert!((m1.modal_constant - 0.1655).abs() < 5e-4);
            assert!((m2.omega - 326.0).abs() < 0.5 && (m2.zeta - 0.016).abs() < 5e-4);
            assert!((m2.modal_constant + 0.1655).abs() < 5e-4);
            // The quartic's roots and DDOFSIM.M's Newton on eq. 2.26 agree.
            let nw = modal_from_weights_2dof(&w.clone().try_into().unwrap(), fs, 1.0, 20);
            assert!((nw[0].omega - m1.omega).abs() < 1e-6 && (nw[1].omega - m2.omega).abs() < 1e-6);
        }
    }
}

#[test]
fn presets_implied_by_the_reports_numbers() {
    use c40_peripherals::bench::BenchConfig;
    let pi = std::f64::consts::PI;
    let warp = |f: f64, fs: f64| fs / pi * (pi * f / fs).tan();
    let unwarp = |fw: f64, fs: f64| fs / pi * (pi * fw / fs).atan();
    // Table 5.2: 74 Hz at 200 Hz (Case 1), 65–70 Hz at 250 Hz (Case 5), "even higher" at 160.
    let (c1, c5lo, c5hi) = (unwarp(74.0, 200.0), unwarp(65.0, 250.0), unwarp(70.0, 250.0));
    println!("Table 5.2 unwarped: {c1:.2} Hz, {c5lo:.2}..{c5hi:.2} Hz");
    assert!((54.0..56.0).contains(&c1) && c5lo < 55.0 && c5hi > 55.0);
    let m = BenchConfig::beam_two_modes_55().modal_parameters().unwrap();
    assert_eq!(m[1].freq_hz, 55.0);
    assert!((warp(m[1].freq_hz, 200.0) - 74.0).abs() < 1.0);
    assert!((65.0..70.0).contains(&warp(m[1].freq_hz, 250.0)));
    assert!(warp(m[1].freq_hz, 160.0) > 90.0);
    // The report's own "around 50 Hz" would show at 63.7 Hz at 200 Hz, not 74.
    assert!((warp(50.0, 200.0) - 74.0).abs() > 9.0);
    // §5.4's lsim "actual" parameters: 11.8 / 52 Hz, ζ 0.003 / 0.013.
    let m = BenchConfig::two_dof_lsim().modal_parameters().unwrap();
    assert!((m[0].freq_hz - 11.8).abs() < 0.05 && (m[1].freq_hz - 52.0).abs() < 0.5);
    assert!((m[0].zeta - 0.003).abs() < 0.0002 && (m[1].zeta - 0.013).abs() < 0.0002, "{m:?}");
    // ζ = βω/2 for C = βK: the §3.2 preset's β = 1e-4 gives the printed 0.004 / 0.016.
    let m0 = BenchConfig::two_dof().modal_parameters().unwrap();
    for (a, b) in m0.iter().zip(&m) {
        assert!((a.zeta / b.zeta - 1e-4 / 0.8e-4).abs() < 1e-9);
    }
}
