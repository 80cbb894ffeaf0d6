//! Decimal text to `f64`, correctly rounded, for the plain numbers of the project's CSV files.

/// The smallest and largest decimal exponent handled here.
const Q_MIN: i32 = -54;
const Q_MAX: i32 = 55;

/// `t_q` for `q` in `Q_MIN..=Q_MAX`, as (high, low) 64-bit words.
static POWERS_OF_FIVE: [(u64, u64); (Q_MAX - Q_MIN + 1) as usize] = powers_of_five();

/// Exact powers of ten as doubles (the Clinger fast path).
const EXACT_POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// The 128-bit scaled truncations of `5^q` (see the module docs), computed at compile time.
const fn powers_of_five() -> [(u64, u64); (Q_MAX - Q_MIN + 1) as usize] {
    let mut table = [(0u64, 0u64); (Q_MAX - Q_MIN + 1) as usize];
    let mut q = Q_MIN;
    while q <= Q_MAX {
        let t = if q >= 0 {
            let p = pow5(q as u32);
            p << p.leading_zeros()
        } else {
            floor_scaled_reciprocal(pow5((-q) as u32))
        };
        table[(q - Q_MIN) as usize] = ((t >> 64) as u64, t as u64);
        q += 1;
    }
    table
}

/// `5^n` for `n ≤ 55` (below `2^128`).
const fn pow5(n: u32) -> u128 {
    let mut p = 1u128;
    let mut k = 0;
    while k < n {
        p *= 5;
        k += 1;
    }
    p
}

/// `⌊2^(z + 127) / d⌋` for an odd `d` below `2^126` with `z` its bit length: the quotient lies in
/// `[2^127, 2^128)`. Restoring long division, one dividend bit at a time.
const fn floor_scaled_reciprocal(d: u128) -> u128 {
    let z = 128 - d.leading_zeros();
    let mut remainder = 0u128;
    let mut quotient = 0u128;
    // The dividend is a one followed by z + 127 zeros.
    let mut bit = 0;
    while bit < z + 128 {
        remainder = (remainder << 1) | (bit == 0) as u128;
        quotient <<= 1;
        if remainder >= d {
            remainder -= d;
            quotient |= 1;
        }
        bit += 1;
    }
    quotient
}

/// Parses `text` exactly as `text.parse::<f64>()` does.
///
/// Decimal text to `f64`, correctly rounded, for the plain numbers of the project's CSV files.
///
/// [`parse_f64`] returns exactly what `str::parse::<f64>` returns for every input: it handles the
/// common shape itself (`[+-]digits[.digits][(e|E)[+-]digits]`, at most 19 significant digits,
/// a decimal exponent `q` of the digit string inside `[-54, 55]`) and hands everything else to
/// the standard library (more digits, far exponents, `inf`, `nan`, malformed text, and the rare
/// products it cannot round with certainty).
///
/// # The method (Clinger, then Eisel and Lemire)
/// The text is `w · 10^q` with an integer `w < 10^19`.
/// * If `w ≤ 2^53` and `|q| ≤ 22`, both `w` and `10^|q|` are exact doubles and one IEEE
///   multiplication or division rounds correctly.
/// * Otherwise `w` is normalised to `2^63 ≤ w' < 2^64` and multiplied by `t_q`, the 128-bit
///   truncation of `5^q` scaled into `[2^127, 2^128)` (exact for `q ≥ 0`, `5^q < 2^128`; the floor
///   of `2^(b)/5^|q|` for `q < 0`). The true product `P = w'·5^q·2^s` satisfies
///   `p ≤ P < p + 2^64` for the computed 192-bit `p = w'·t_q`, so the top 128 bits of `P` are those
///   of `p` or one more. When the second 64-bit word of `p` is not all ones, that carry cannot reach
///   the top word, whose bits fix the 53-bit mantissa and the rounding bit. Round-half-up is then
///   exact except on an exact halfway point, which needs `5^|q|` to divide `w` or the mantissa
///   (`-4 ≤ q ≤ 23`); there, and when the second word is all ones, the standard library decides.
///   The binary exponent is `⌊q·log₂10⌋ + 63 − lz + u` (`lz` the normalising shift, `u` the top
///   bit of the product), with `⌊q·log₂10⌋ = (217706·q) >> 16` over the range used.
///   Subnormal and overflowing results go to the standard library too.
#[inline]
pub fn parse_f64(text: &str) -> Option<f64> {
    match fast(text.as_bytes()) {
        Some(x) => Some(x),
        None => text.parse().ok(),
    }
}

/// The common shape, or `None` to defer to the standard library.
#[inline]
fn fast(bytes: &[u8]) -> Option<f64> {
    let (negative, mut i) = match bytes.first()? {
        b'-' => (true, 1),
        b'+' => (false, 1),
        _ => (false, 0),
    };
    // The digits, integer part then fraction, into w (wrapping: checked below).
    let mut w: u64 = 0;
    let integer_start = i;
    i = digits_into(bytes, i, &mut w);
    let mut digits = i - integer_start;
    let mut exponent: i64 = 0;
    if bytes.get(i) == Some(&b'.') {
        let fraction_start = i + 1;
        i = digits_into(bytes, fraction_start, &mut w);
        digits += i - fraction_start;
        exponent = -((i - fraction_start) as i64);
    }
    if digits == 0 {
        return None;
    }
    // At most 19 significant digits (below 10^19 < 2^64); leading zeros do not count.
    if digits > 19 {
        let leading_zeros = bytes[integer_start..i]
            .iter()
            .take_while(|&&b| b == b'0' || b == b'.')
            .filter(|&&b| b == b'0')
            .count();
        if digits - leading_zeros > 19 {
            return None;
        }
    }
    if let Some(&(b'e' | b'E')) = bytes.get(i) {
        i += 1;
        let negative_exponent = match bytes.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        let mut e: i64 = 0;
        while let Some(&b) = bytes.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 || i - start >= 4 {
                break;
            }
            e = e * 10 + d as i64;
            i += 1;
        }
        if i == start {
            return None;
        }
        exponent += if negative_exponent { -e } else { e };
    }
    if i != bytes.len() {
        return None;
    }
    let magnitude = if w == 0 {
        0.0
    } else {
        positive(w, i32::try_from(exponent).ok()?)?
    };
    Some(if negative { -magnitude } else { magnitude })
}

/// Accumulates the decimal digits from `bytes[i..]` into `w` (wrapping), eight at a time while
/// it can; returns the index of the first non-digit.
#[inline]
fn digits_into(bytes: &[u8], mut i: usize, w: &mut u64) -> usize {
    while let Some(v) = eight_digits(bytes, i) {
        *w = w.wrapping_mul(100_000_000).wrapping_add(v);
        i += 8;
    }
    while let Some(&b) = bytes.get(i) {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *w = w.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    i
}

/// The value of the eight ASCII digits at `bytes[i..i + 8]`, or `None` if they are not all
/// digits. SWAR: a byte `b` is a digit when `b & 0xF0 = 0x30` and `(b + 6) & 0xF0 = 0x30`; the
/// digits then combine pairwise (×10), by fours (×100) and by eights (×10⁴) in three multiplies.
#[inline]
pub(crate) fn eight_digits(bytes: &[u8], i: usize) -> Option<u64> {
    let chunk = <[u8; 8]>::try_from(bytes.get(i..i + 8)?).ok()?;
    let x = u64::from_le_bytes(chunk);
    const HIGH_NIBBLES: u64 = 0xF0F0_F0F0_F0F0_F0F0;
    let all_digits = ((x & HIGH_NIBBLES)
        | ((x.wrapping_add(0x0606_0606_0606_0606) & HIGH_NIBBLES) >> 4))
        == 0x3333_3333_3333_3333;
    if !all_digits {
        return None;
    }
    let mut v = x - 0x3030_3030_3030_3030;
    v = v.wrapping_mul(10).wrapping_add(v >> 8);
    const LOW_BYTES: u64 = 0x0000_00FF_0000_00FF;
    let pairs_high = (v & LOW_BYTES).wrapping_mul(100 + (1_000_000 << 32));
    let pairs_low = ((v >> 16) & LOW_BYTES).wrapping_mul(1 + (10_000 << 32));
    Some(pairs_high.wrapping_add(pairs_low) >> 32)
}

/// `w · 10^q` for `w > 0`, correctly rounded, or `None` where the standard library decides.
#[inline]
fn positive(w: u64, q: i32) -> Option<f64> {
    if w <= 1 << 53 && (-22..=22).contains(&q) {
        let x = w as f64;
        let p = EXACT_POWERS_OF_TEN[q.unsigned_abs() as usize];
        return Some(if q < 0 { x / p } else { x * p });
    }
    if !(Q_MIN..=Q_MAX).contains(&q) {
        return None;
    }
    let (t_high, t_low) = POWERS_OF_FIVE[(q - Q_MIN) as usize];
    let lz = w.leading_zeros();
    let w = w << lz;
    // p = w · (t_high·2^64 + t_low), 192 bits; keep its top two words.
    let first = w as u128 * t_high as u128;
    let second = w as u128 * t_low as u128;
    let (middle, carry) = (first as u64).overflowing_add((second >> 64) as u64);
    let high = (first >> 64) as u64 + carry as u64;
    if middle == u64::MAX {
        return None;
    }
    let upper = (high >> 63) as u32;
    // 54 bits: the mantissa with its hidden bit, then the rounding bit.
    let shift = upper + 9;
    let mut mantissa = high >> shift;
    // A possible exact halfway point: the bits below the rounding bit are all zero.
    let below_round = high & ((1u64 << shift) - 1);
    if (-4..=23).contains(&q) && below_round == 0 && middle <= 1 {
        return None;
    }
    let mut biased_exponent = ((217_706 * q) >> 16) + 63 - lz as i32 + upper as i32 + 1023;
    mantissa = (mantissa + 1) >> 1;
    if mantissa >= 1 << 53 {
        mantissa >>= 1;
        biased_exponent += 1;
    }
    if biased_exponent <= 0 || biased_exponent >= 2047 {
        return None;
    }
    let bits = ((biased_exponent as u64) << 52) | (mantissa & ((1 << 52) - 1));
    Some(f64::from_bits(bits))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `t_q · 5^|q| ≤ 2^b < (t_q + 1) · 5^|q|` for the negative exponents, exactness for the
    /// others, and the normalisation of every entry.
    #[test]
    fn table_entries_bracket_the_powers() {
        for q in Q_MIN..=Q_MAX {
            let (h, l) = POWERS_OF_FIVE[(q - Q_MIN) as usize];
            let t = ((h as u128) << 64) | l as u128;
            assert_eq!(t >> 127, 1, "q = {q}");
            if q >= 0 {
                let p = pow5(q as u32);
                assert_eq!(t >> t.trailing_zeros(), p >> p.trailing_zeros(), "q = {q}");
                continue;
            }
            let d = pow5((-q) as u32);
            let z = 128 - d.leading_zeros();
            // 256-bit products as (high, low) u128 pairs, compared with 2^(z + 127).
            let product = |x: u128| {
                let (x1, x0) = (x >> 64, x & u64::MAX as u128);
                let (d1, d0) = (d >> 64, d & u64::MAX as u128);
                let low = x0 * d0;
                let mid = x1 * d0 + x0 * d1 + (low >> 64);
                let high = x1 * d1 + (mid >> 64);
                (high, (mid << 64) | (low & u64::MAX as u128))
            };
            let target = (1u128 << (z - 1), 0u128); // 2^(z + 127) = 2^(z - 1) · 2^128
            assert!(product(t) <= target, "q = {q}");
            assert!(product(t + 1) > target, "q = {q}");
        }
    }

    #[test]
    fn exponent_formula_is_the_floor_of_q_log2_10() {
        for q in Q_MIN..=Q_MAX {
            let exact = (q as f64 * core::f64::consts::LOG2_10).floor() as i32;
            assert_eq!((217_706 * q) >> 16, exact, "q = {q}");
        }
    }
}

#[cfg(test)]
mod agreement {
    //! `parse_f64` against `str::parse::<f64>`, bit for bit, on shortest round-trip texts of
    //! random doubles, random digit strings, and the classic hard cases.
    use super::parse_f64;
    use std::format;
    use std::string::String;

    struct SplitMix(u64);
    impl SplitMix {
        fn next(&mut self) -> u64 {
            self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = self.0;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            z ^ (z >> 31)
        }
        fn below(&mut self, n: u64) -> u64 {
            self.next() % n
        }
    }

    fn agree(text: &str) {
        let ours = parse_f64(text).map(f64::to_bits);
        let std = text.parse::<f64>().ok().map(f64::to_bits);
        assert_eq!(ours, std, "{text:?}");
    }

    #[test]
    fn shortest_texts_of_random_doubles() {
        let mut rng = SplitMix(1);
        for k in 0..200_000 {
            // Uniform bit patterns, and values of the magnitudes the CSV files hold.
            let x = if k % 2 == 0 {
                f64::from_bits(rng.next())
            } else {
                let m = (rng.next() >> 11) as f64 / (1u64 << 53) as f64;
                (m - 0.5) * 10f64.powi(rng.below(40) as i32 - 30)
            };
            agree(&format!("{x}"));
            agree(&format!("{x:?}"));
            agree(&format!("{x:e}"));
            agree(&format!("{x:E}"));
        }
    }

    #[test]
    fn random_digit_strings() {
        let mut rng = SplitMix(2);
        for _ in 0..300_000 {
            let mut text = String::new();
            match rng.below(4) {
                0 => text.push('-'),
                1 => text.push('+'),
                _ => {}
            }
            let digits = 1 + rng.below(24) as usize;
            let dot = rng.below(digits as u64 + 2) as usize;
            for d in 0..digits {
                if d == dot {
                    text.push('.');
                }
                // Runs of zeros and nines stress carries and halfway points.
                let digit = match rng.below(6) {
                    0 => 0,
                    1 => 9,
                    _ => rng.below(10),
                };
                text.push(char::from(b'0' + digit as u8));
            }
            if rng.below(2) == 0 {
                text.push(if rng.below(2) == 0 { 'e' } else { 'E' });
                match rng.below(3) {
                    0 => text.push('-'),
                    1 => text.push('+'),
                    _ => {}
                }
                text.push_str(&format!("{}", rng.below(80)));
            }
            agree(&text);
        }
    }

    #[test]
    fn random_strings_of_number_characters() {
        // Odd shapes: "1e+-5", "..1", "1.e5", "+e", "1e5.", "0x1", " 1", "1_0", "infinity".
        let alphabet = b"0123456789012345678900..eE+-+- xinfatyINFATY_";
        let mut rng = SplitMix(4);
        for _ in 0..300_000 {
            let n = rng.below(12) as usize;
            let text: String = (0..n)
                .map(|_| char::from(alphabet[rng.below(alphabet.len() as u64) as usize]))
                .collect();
            agree(&text);
        }
    }

    #[test]
    fn exact_halfway_points_and_neighbours() {
        // Decimal expansions of m·2^e + 2^(e−1) (exactly between two doubles) and one unit of
        // the last printed digit either side, for exponents the fast path handles.
        let mut rng = SplitMix(3);
        for _ in 0..50_000 {
            let m = (1u64 << 52) | (rng.next() >> 12);
            let e = rng.below(30) as i32 - 10;
            // (2m + 1) · 2^(e − 1), printed exactly.
            let half = if e >= 1 {
                format!("{}", ((2 * m + 1) as u128) << (e - 1))
            } else {
                // (2m + 1) / 2^(1 − e) = (2m + 1) · 5^(1 − e) / 10^(1 − e)
                let n = (1 - e) as u32;
                let digits = format!("{}", (2 * m + 1) as u128 * 5u128.pow(n));
                let (int, frac) = digits.split_at(digits.len() - n as usize);
                format!("{int}.{frac}")
            };
            agree(&half);
            agree(&format!("{half}1"));
            let trimmed = half.trim_end_matches('0');
            agree(trimmed);
            agree(&format!("{half}e-3"));
        }
    }

    #[test]
    fn classic_cases() {
        for text in [
            "0",
            "-0",
            "0.0",
            "-0.0",
            "0e999",
            "1",
            "1.",
            ".5",
            "+.5",
            "-.5",
            ".",
            "",
            "+",
            "-",
            "e5",
            "1e",
            "1e+",
            "1e-",
            "1e5",
            "1E5",
            "1e+5",
            "1e-5",
            "1e0000000000005",
            "9007199254740992",
            "9007199254740993",
            "9007199254740994",
            "9007199254740995",
            "18014398509481985",
            "2.2250738585072014e-308",
            "2.2250738585072011e-308",
            "4.9e-324",
            "1.7976931348623157e308",
            "1.7976931348623159e308",
            "1e23",
            "8.41e21",
            "5e-324",
            "1e-54",
            "1e-55",
            "1e55",
            "1e56",
            "9999999999999999999",
            "10000000000000000000",
            "0.1",
            "0.2",
            "0.30000000000000004",
            "1_0",
            " 1",
            "1 ",
            "inf",
            "-inf",
            "NaN",
            "nan",
            "infinity",
            "1e-7",
            "2.793042143356633e-7",
            "0.049008484313902805",
            "123456789012345678901234567890",
            "0.000000000000000000001",
            "00000000000000000000000000001",
            "1.00000000000000011102230246251565404236316680908203125",
            "1.00000000000000011102230246251565404236316680908203124",
            "1.00000000000000011102230246251565404236316680908203126",
        ] {
            agree(text);
        }
    }
}

#[cfg(test)]
mod coverage {
    use super::fast;
    use std::format;

    /// The fast path, not the fallback, answers for the CSV files' numbers: shortest texts of
    /// values between 1e-12 and 1e3 (increments, temperatures, angles, times).
    #[test]
    fn the_fast_path_answers_for_csv_magnitudes() {
        let mut handled = 0;
        let total = 100_000;
        let mut state = 7u64;
        for k in 0..total {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let m = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = (m - 0.5) * 10f64.powi((k % 15) - 12);
            handled += fast(format!("{x}").as_bytes()).is_some() as u32;
        }
        assert!(
            handled as f64 > 0.999 * total as f64,
            "{handled} of {total}"
        );
    }
}
