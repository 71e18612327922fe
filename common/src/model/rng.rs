//! A portable counter-based generator: a draw is a pure function of
//! `(seed, stream, a, b, c)`, so every process that asks gets the same value
//! in any order. SplitMix64's finaliser (Steele, Lea, Flood 2014) as the mixer.

/// Independent streams of draws, so that adding one use never shifts another.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    LinkLoss = 1,
    LinkJitter = 2,
    Generator = 3,
    StartJitter = 4,
    Evaluation = 5,
}

fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// 64 random bits for the counter `(a, b, c)` of `stream` under `seed`.
pub fn draw_u64(seed: u64, stream: Stream, a: u64, b: u64, c: u64) -> u64 {
    let mut h = mix(seed ^ mix(stream as u64));
    for x in [a, b, c] {
        h = mix(h ^ x);
    }
    h
}

/// A uniform draw in [0, 1) with 53 random bits.
pub fn draw_unit(seed: u64, stream: Stream, a: u64, b: u64, c: u64) -> f64 {
    (draw_u64(seed, stream, a, b, c) >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_values_are_stable() {
        // Pinned so that a change to the mixer (which would change every
        // recorded run) is noticed.
        let a = draw_u64(1, Stream::LinkLoss, 0, 1, 2);
        assert_eq!(a, 9207535307157714932);
        assert_eq!(draw_unit(42, Stream::LinkJitter, 7, 8, 9), 0.19605411023571084);
        assert_ne!(a, draw_u64(1, Stream::LinkLoss, 1, 0, 2));
        assert_ne!(a, draw_u64(2, Stream::LinkLoss, 0, 1, 2));
        assert_ne!(a, draw_u64(1, Stream::LinkJitter, 0, 1, 2));
    }

    #[test]
    fn unit_draws_look_uniform() {
        let n = 20_000u64;
        let mut bins = [0u32; 10];
        let mut sum = 0.0;
        for k in 0..n {
            let u = draw_unit(7, Stream::LinkLoss, k % 13, k / 13, k);
            assert!((0.0..1.0).contains(&u));
            bins[(u * 10.0) as usize] += 1;
            sum += u;
        }
        let mean = sum / n as f64;
        assert!((mean - 0.5).abs() < 0.01, "mean {mean}");
        for b in bins {
            assert!((b as f64 - 2000.0).abs() < 200.0, "{bins:?}");
        }
    }
}
