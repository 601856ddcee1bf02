//! §3.1's single-DOF system: the model against the printed off-line run.

use c40_peripherals::bench::discretize::{dlsim_siso_input, tustin};
use c40_peripherals::bench::structure::{SdofConfig, StructureConfig};
use c40_peripherals::identify::{modal_from_weights_sdof, offline_weights_sdof, tustin_section};
use nalgebra::DMatrix;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

fn randn(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n).map(|_| StandardNormal.sample(&mut rng)).collect()
}

#[test]
fn model_is_eq_2_1_with_modal_constant_1() {
    let s = StructureConfig::Sdof(SdofConfig::default());
    let ss = s.state_space(1, 1).unwrap();
    let w = 2.0 * std::f64::consts::PI * 11.0;
    for f in [0.5, 5.0, 11.0, 40.0, 1000.0] {
        let jw = nalgebra::Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
        let h = ss.transfer_continuous(jw).unwrap()[(0, 0)];
        let want = jw * jw / (jw * jw + jw * (2.0 * 0.01 * w) + w * w);
        assert!((h - want).norm() < 1e-12 * want.norm().max(1e-3), "f={f}");
    }
    // High-frequency limit of acceleration/force = modal constant = 1/m.
    let big = nalgebra::Complex::new(0.0, 1e7);
    assert!((ss.transfer_continuous(big).unwrap()[(0, 0)].re - 1.0).abs() < 1e-6);
    // Physical: m = 1 kg, k = mω², c = 2ζωm — the state matrix has exactly those poles.
    let ev = ss.a.complex_eigenvalues();
    let l = ev.iter().find(|l| l.im > 0.0).unwrap();
    assert!((l.norm() - w).abs() < 1e-9 * w);
    assert!((-l.re / l.norm() - 0.01).abs() < 1e-12);
}

#[test]
fn tustin_offline_run_at_32_hz() {
    // §3.1: sampled at 32 Hz the off-line weights are W1 = 0.4571, W2 = −0.152, W3 = −0.903,
    // giving back 11 Hz, ζ 0.01, A 1.0.
    let s = StructureConfig::Sdof(SdofConfig::default());
    let fs = 32.0;
    let sysd = tustin(&s.state_space(1, 1).unwrap(), 1.0 / fs).unwrap();
    let u = randn(1024, 5);
    let y = &dlsim_siso_input(&sysd, 0, &u)[0];
    let w = offline_weights_sdof(&u, y).unwrap();
    let m = s.modal_parameters(1, 1).unwrap()[0];
    let (b, a1, a2) = tustin_section(&m, fs);
    println!(
        "SDOF off-line weights at 32 Hz: {w:.4?} (eq. 2.5: b {b:.4}, −a1 {:.4}, −a2 {:.4})",
        -a1, -a2
    );
    assert!((w[0] - 0.4571).abs() < 0.0005);
    assert!((w[1] + 0.152).abs() < 0.0005);
    // The printed W3 = −0.903 is not what this model (or any model with ζ = 0.01) gives:
    // −a2 = −0.9803. With −0.903 eq. 2.9 would give ζ = 0.051, not the printed ζ_off = 0.01,
    // so the printed value is a misprint of the weight, not a different model.
    assert!((w[2] + 0.9803).abs() < 0.0005, "{w:?}");
    let est = modal_from_weights_sdof(&w, fs);
    assert!((est.omega / (2.0 * std::f64::consts::PI) - 11.0).abs() < 1e-6);
    assert!((est.zeta - 0.01).abs() < 1e-9);
    assert!((est.modal_constant - 1.0).abs() < 1e-9);
    let misprint = modal_from_weights_sdof(&[0.4571, -0.152, -0.903], fs);
    println!("with the printed W3: {misprint:?}");
    assert!(misprint.zeta > 0.04);

    // SDOFSIM.M as printed builds P1off = Exc − (2·Exc(k−1) + Exc(k−2)) (a bracket slip: the
    // on-line P1 is uk − 2uk1 + uk2). That regressor does not reproduce −0.903 either.
    let n = u.len();
    let lag = |x: &[f64], k: usize, l: usize| if k >= l { x[k - l] } else { 0.0 };
    let p = DMatrix::from_fn(n, 3, |k, j| match j {
        0 => u[k] - (2.0 * lag(&u, k, 1) + lag(&u, k, 2)),
        1 => lag(y, k, 1),
        _ => lag(y, k, 2),
    });
    let wb = p
        .svd(true, true)
        .solve(&nalgebra::DVector::from_column_slice(y), 1e-12)
        .unwrap();
    println!("with SDOFSIM.M's printed P1off: {:.4?}", wb.as_slice());
}

#[test]
fn bench_simulation_is_the_exact_zoh_solution() {
    // Unfiltered drive, oversample 1: the force is held over each DM period, so the exact
    // solution of m ẍ + c ẋ + k x = f can be written in closed form and compared sample by
    // sample with the bench (which gets it from a matrix exponential).
    use c40_peripherals::bench::{Bench, BenchConfig, ExcitationConfig, StartState};
    let mut cfg = BenchConfig::sdof();
    cfg.excitation = ExcitationConfig {
        cutoff_hz: None,
        ..Default::default()
    };
    cfg.oversample = 1;
    cfg.start = StartState::Rest;
    let fs = 4000.0;
    let h = 1.0 / fs;
    let (w, z) = (2.0 * std::f64::consts::PI * 11.0, 0.01);
    let (sg, wd) = (z * w, w * (1.0 - z * z).sqrt());
    let e = (-sg * h).exp();
    let (c, s) = ((wd * h).cos(), (wd * h).sin());
    let p11 = e * (c + sg / wd * s);
    let p12 = e * s / wd;
    let p21 = -w * w * e * s / wd;
    let p22 = e * (c - sg / wd * s);
    let (g1, g2) = ((1.0 - p11) / (w * w), -p21 / (w * w));
    let (mut x, mut v) = (0.0, 0.0);
    let mut worst: f64 = 0.0;
    for smp in Bench::new(&cfg, fs).unwrap().take(200_000) {
        let f = smp.force_n; // m = 1 kg (modal constant 1)
        let acc = f - 2.0 * z * w * v - w * w * x;
        worst = worst.max((acc - smp.accel_ms2).abs());
        let xn = p11 * x + p12 * v + g1 * f;
        v = p21 * x + p22 * v + g2 * f;
        x = xn;
    }
    println!("largest difference from the closed-form ZOH solution over 50 s: {worst:e} m/s²");
    assert!(worst < 1e-9, "{worst}");
}

/// Eq. 2.5 written out in the test (not the library's `tustin_section`): `(b, a₁, a₂)`.
fn eq_2_5(f_hz: f64, zeta: f64, a: f64, fs: f64) -> (f64, f64, f64) {
    let w = 2.0 * std::f64::consts::PI * f_hz;
    let den = 4.0 * fs * fs + 4.0 * zeta * w * fs + w * w;
    (
        4.0 * a * fs * fs / den,
        (-8.0 * fs * fs + 2.0 * w * w) / den,
        (4.0 * fs * fs - 4.0 * zeta * w * fs + w * w) / den,
    )
}

/// Every `every`-th sample of a bench run at DM rate `fs_dm`, from sample `phase`:
/// (excitation volts, response volts).
fn bench_decimated(
    cfg: &c40_peripherals::bench::BenchConfig,
    fs_dm: f64,
    every: usize,
    phase: usize,
    n: usize,
) -> (Vec<f64>, Vec<f64>) {
    let b = c40_peripherals::bench::Bench::new(cfg, fs_dm).unwrap();
    let (mut u, mut y) = (Vec::new(), Vec::new());
    for s in b.skip(phase).step_by(every).take(n) {
        u.push(s.volts[1]);
        y.push(s.volts[0]);
    }
    (u, y)
}

#[test]
fn tustin_plant_on_the_bench_gives_section_3_1_weights_at_32_hz() {
    use c40_peripherals::bench::{BenchConfig, Discretization};
    use c40_peripherals::identify::{fit, sections, Lead, Model};
    let mut cfg = BenchConfig::sdof();
    cfg.plant.discretization = Discretization::Tustin;
    cfg.plant.rate_hz = Some(32.0);
    cfg.sensors.noise_rms_v = [0.0, 0.0];
    // The DM at 4 kHz, the plant at 32 Hz: 125 DM samples per plant step; any phase of the
    // decimation sees one whole step.
    for phase in [0, 7, 124] {
        let (u, y) = bench_decimated(&cfg, 4000.0, 125, phase, 1024);
        let w = fit(Model::Sdof, &u, &y, Lead::Skip).unwrap();
        let (b, a1, a2) = eq_2_5(11.0, 0.01, 1.0, 32.0);
        println!("phase {phase}: W = {w:.5?}; eq. 2.5: {b:.5} {:.5} {:.5}", -a1, -a2);
        // The printed 0.4571, −0.152 and the corrected −0.980 (the printed −0.903 is a
        // misprint: see tustin_offline_run_at_32_hz).
        assert!((w[0] - 0.4571).abs() < 5e-4 && (w[1] + 0.152).abs() < 5e-4 && (w[2] + 0.980).abs() < 5e-4, "{w:?}");
        assert!((w[0] - b).abs() < 1e-9 && (w[1] + a1).abs() < 1e-9 && (w[2] + a2).abs() < 1e-9);
        // Eq. 2.8–2.9 give the structure back exactly (the warping cancels, §5.5); eq.
        // 5.6–5.8 do not (they assume a sampled continuous plant): ln z of the Tustin pole.
        let s = &sections(Model::Sdof, &w, 32.0).unwrap()[0];
        let bl = s.bilinear.unwrap();
        assert!((bl.omega / std::f64::consts::TAU - 11.0).abs() < 1e-6);
        assert!((bl.zeta - 0.01).abs() < 1e-8 && (bl.modal_constant - 1.0).abs() < 1e-8);
        let z = nalgebra::Complex::new(-a1 / 2.0, (a2 - a1 * a1 / 4.0).sqrt());
        let sp = z.ln() * 32.0;
        assert!((s.corrected.unwrap().omega - sp.norm()).abs() < 1e-6 * sp.norm());
    }
    // The same bench with the exact continuous plant is another system: W3 moves away.
    let mut zoh = cfg.clone();
    zoh.plant.discretization = Discretization::ZohExact;
    let (u, y) = bench_decimated(&zoh, 4000.0, 125, 0, 1024);
    let w = fit(Model::Sdof, &u, &y, Lead::Skip).unwrap();
    println!("continuous plant, W = {w:.4?}");
    assert!((w[1] + 0.152).abs() > 0.01, "{w:?}");
}

#[test]
fn tustin_plant_needs_a_whole_number_of_dm_samples_per_step() {
    use c40_peripherals::bench::{Bench, BenchConfig, Discretization};
    let mut cfg = BenchConfig::sdof();
    cfg.plant.discretization = Discretization::Tustin;
    let e = Bench::new(&cfg, 4000.0).unwrap_err().to_string();
    assert!(e.contains("plant.rate_hz"), "{e}");
    cfg.plant.rate_hz = Some(128.0);
    let e = Bench::new(&cfg, 4000.0).unwrap_err().to_string();
    assert!(e.contains("31.25"), "{e}");
    cfg.plant.rate_hz = Some(128.0);
    assert!(Bench::new(&cfg, 16000.0).is_ok());
}

#[test]
fn section_5_5_correction_of_a_sampled_continuous_sdof() {
    // §5.5's numerical example: the continuous 11 Hz / 0.01 system sampled at ≈ 64 Hz; the
    // bilinear formulas give ≈ 12.2 Hz / 0.012, eq. 5.6–5.8 give 11 Hz / 0.01. The exact
    // sampled pole is z = exp(s T) with s = −ζω ± jω√(1−ζ²); a second-order section with that
    // denominator is what a least-squares fit of the sampled system converges to.
    use c40_peripherals::identify::{correct_bilinear_estimate, SectionFit};
    let (w, zeta, fs) = (2.0 * std::f64::consts::PI * 11.0, 0.01, 64.0);
    let s = nalgebra::Complex::new(-zeta * w, w * (1.0f64 - zeta * zeta).sqrt());
    let z = (s / fs).exp();
    let (a1, a2) = (-2.0 * z.re, z.norm_sqr());
    let f = SectionFit::new(0.3, a1, a2, fs);
    let bl = f.bilinear.unwrap();
    let co = f.corrected.unwrap();
    let fb = bl.omega / std::f64::consts::TAU;
    println!("bilinear {fb:.3} Hz ζ {:.5}; corrected {:.4} Hz ζ {:.5}", bl.zeta, co.omega / std::f64::consts::TAU, co.zeta);
    // Eq. 2.8 on this pole: 2fs·tan(θ/2) with θ = ω_d T, i.e. (fs/π)·tan(π f_d/fs).
    let fd = 11.0 * (1.0f64 - zeta * zeta).sqrt();
    assert!((fb - (fs / std::f64::consts::PI) * (std::f64::consts::PI * fd / fs).tan()).abs() < 0.01);
    assert!((fb - 12.2).abs() < 0.05 && (bl.zeta - 0.012).abs() < 0.0006, "{bl:?}");
    assert!((co.omega - w).abs() < 1e-9 * w && (co.zeta - zeta).abs() < 1e-12, "{co:?}");
    // From the kernel's ω and ζ alone (eq. 2.8–2.9 inverted) the correction is the same.
    let c2 = correct_bilinear_estimate(bl.omega, bl.zeta, fs).unwrap();
    assert!((c2.omega - w).abs() < 1e-9 * w && (c2.zeta - zeta).abs() < 1e-9);
    // No complex pair, no corrected value; eq. 2.8 with a negative root argument: none.
    assert!(SectionFit::new(0.3, -2.5, 1.2, fs).corrected.is_none());
    assert!(SectionFit::new(0.3, 0.5, -1.2, fs).bilinear.is_none());
    assert!(correct_bilinear_estimate(0.0, 3.4e38, fs).is_none());
}
