//! Rule 5 on made-up runs: a 16x16 grey image whose pixels scatter +-10% around the
//! reference, run after run, but for the pixels under test.

use super::FrameCheck;
use restir_cpu::reference::Reference;

const N: usize = 256;
const GREY: [f32; 4] = [1.0, 1.0, 1.0, 1.0];

/// The report of `runs` runs (of a verify that may take `most`) in which pixel i renders
/// `pixel(run, i)`, or, where that is `None`, the grey scattered by a fixed generator.
fn report(
    (runs, most): (u32, u32),
    pixel: impl Fn(u32, usize) -> Option<[f32; 4]>,
) -> super::VerifyReport {
    let reference = Reference {
        image: vec![GREY; N],
        std_error: vec![[0.0; 4]; N],
    };
    let f = FrameCheck::new(reference, 16, 16);
    let mut sums = f.sums();
    let mut state = 12345u64;
    for run in 0..runs {
        let img: Vec<[f32; 4]> = (0..N)
            .map(|i| {
                state = state
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                let u = (state >> 40) as f32 / (1u64 << 24) as f32;
                pixel(run, i).unwrap_or([0.9 + 0.2 * u, 0.9 + 0.2 * u, 0.9 + 0.2 * u, 1.0])
            })
            .collect();
        f.add_run(&mut sums, &img);
    }
    f.finish(&sums, most).report
}

/// Its verdict and reasons.
fn check(
    runs: (u32, u32),
    pixel: impl Fn(u32, usize) -> Option<[f32; 4]>,
) -> (String, Vec<String>) {
    let r = report(runs, pixel);
    (r.verdict, r.reasons)
}

/// Grey's luminance in another colour: red up by `up`, green down to match.
fn recoloured(up: f32) -> [f32; 4] {
    [1.0 + up, 1.0 - up * 0.2126 / 0.7152, 1.0, 1.0]
}

#[test]
fn a_constant_pixel_may_exceed_the_reference_by_what_unseen_outcomes_take() {
    // 2% above in red, the luminance the reference's: a rarely selected light of another
    // colour that all 32 runs missed (up to 37% for 256 lit pixels at 32 runs).
    let (v, why) = check((32, 32), |_, i| (i == 17).then(|| recoloured(0.02)));
    assert_eq!(v, "PASS", "{why:?}");
    // 6% above is past what 512 runs can miss (2.8%): it fails at 32 runs of a verify
    // that may take 512 as at 512, and the doubled excess in luminance at 32 of 32.
    for runs in [(32, 512), (512, 512)] {
        let (v, why) = check(runs, |_, i| (i == 17).then(|| recoloured(0.06)));
        assert_eq!(v, "FAIL", "{runs:?}");
        assert!(
            why.iter().any(|r| r.contains("above the reference")),
            "{why:?}"
        );
    }
    let (v, why) = check((32, 32), |_, i| (i == 17).then_some([2.0, 2.0, 2.0, 1.0]));
    assert_eq!(v, "FAIL");
    assert!(
        why.iter().any(|r| r.contains("above the reference")),
        "{why:?}"
    );
}

#[test]
fn a_pixel_whose_colour_varies_at_one_luminance_is_not_constant() {
    // Two colours of the reference's luminance, alternating: its first run's colour is
    // no constant value to hold against the reference.
    let colour = |run: u32| recoloured(if run % 2 == 0 { 0.05 } else { -0.05 });
    let r = report((32, 32), |run, i| (i == 17).then(|| colour(run)));
    assert_eq!(r.verdict, "PASS", "{:?}", r.reasons);
    assert_eq!(
        r.z_pixels, 256,
        "every pixel varies, this one in colour alone"
    );
}

#[test]
fn constant_pixels_below_the_reference_may_lack_one_percent_of_the_energy() {
    // 1% below, in every channel: 0.004% of the energy; four black pixels of 256, 1.6%.
    let (v, why) = check((32, 32), |_, i| {
        (i == 17).then_some([0.99, 0.99, 0.99, 1.0])
    });
    assert_eq!(v, "PASS", "{why:?}");
    let (v, why) = check((32, 32), |_, i| {
        [17, 100, 150, 200].contains(&i).then_some([0.0; 4])
    });
    assert_eq!(v, "FAIL");
    assert!(why.iter().any(|r| r.contains("lack")), "{why:?}");
}
