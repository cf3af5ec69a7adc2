//! Plain decimal numbers read from bytes, rounded exactly as `str::parse::<f64>`:
//! up to 19 digits by Eisel and Lemire's algorithm, the rest by fast_float2.

/// Significant digits that always fit a u64 mantissa.
const MAX_DIGITS: usize = 19;

/// The plain decimal at the start of `bytes`, `[+-]digits[.digits][(e|E)[+-]digits]`
/// (digits on at least one side of the point), and its length in bytes; its value is
/// the one `str::parse::<f64>` gives the same text, infinite when that overflows.
/// `None` when no such number starts here (`inf`, `.`, `1e`, `0x1`): the caller's
/// general path decides what it is.
///
/// An integer of at most 19 digits is one rounding of a u64; any other mantissa of
/// at most 19 significant digits times 10^e with -27 <= e <= 55 (the 17 digits of
/// shortest round-trip output, fixed-point seconds...) takes Eisel and Lemire's
/// 128-bit product, which rounds every such number correctly with two multiplies
/// and no division (Clinger's fast path, the one exact division of a mantissa below
/// 2^53 by 10^e, gives the same values but waits on the divider). Every other
/// number (more digits, other exponents) is handed, already delimited, to
/// `fast_float2::parse`, which is correctly rounded too.
#[inline]
pub(super) fn parse_decimal(bytes: &[u8]) -> Option<(f64, usize)> {
    let mut i = 0;
    let negative = match bytes.first() {
        Some(b'-') => {
            i = 1;
            true
        }
        Some(b'+') => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let integer_start = i;
    // leading zeros are not significant digits
    while bytes.get(i) == Some(&b'0') {
        i += 1;
    }
    let mut significant = take_digits(bytes, &mut i, &mut mantissa);
    let mut digits = i - integer_start;
    let mut scale: i64 = 0;
    if bytes.get(i) == Some(&b'.') {
        i += 1;
        let fraction_start = i;
        if mantissa == 0 {
            while bytes.get(i) == Some(&b'0') {
                i += 1;
            }
        }
        significant += take_digits(bytes, &mut i, &mut mantissa);
        scale = -((i - fraction_start) as i64);
        digits += i - fraction_start;
    }
    if digits == 0 {
        return None;
    }
    if matches!(bytes.get(i), Some(b'e' | b'E')) {
        let mut j = i + 1;
        let exponent_negative = match bytes.get(j) {
            Some(b'-') => {
                j += 1;
                true
            }
            Some(b'+') => {
                j += 1;
                false
            }
            _ => false,
        };
        let exponent_start = j;
        let mut exponent: i64 = 0;
        while let Some(d) = digit(bytes, j) {
            // far past any finite or non-zero double: saturate rather than overflow
            if exponent < 1 << 20 {
                exponent = exponent * 10 + i64::from(d);
            }
            j += 1;
        }
        if j == exponent_start {
            return None;
        }
        scale += signed(exponent, exponent_negative);
        i = j;
    }
    let Some(magnitude) = fast_magnitude(mantissa, scale, significant) else {
        return hard(bytes, i);
    };
    Some((signed(magnitude, negative), i))
}

/// Bytes from a number's start that [`parse_window`] reads at most.
const WINDOW: usize = 64;

/// [`parse_decimal`] for the common number, in a window of the 64 bytes from its
/// start: the same steps with every index known to lie in the window, so that no read
/// is checked against the input's end, and no path ends in a call whose result goes
/// through memory (a loop of numbers keeps its position in a register). `None` for
/// anything it does not decide, which [`parse_decimal`] then reads: where this returns
/// a number, it is the one [`parse_decimal`] gives, length included.
#[inline(always)]
pub(super) fn parse_fast(bytes: &[u8]) -> Option<(f64, usize)> {
    parse_window(bytes.first_chunk::<WINDOW>()?)
}

/// [`parse_fast`] in its window, for a number that ends (exponent included) before the
/// window's last 16 bytes.
#[inline(always)]
fn parse_window(w: &[u8; WINDOW]) -> Option<(f64, usize)> {
    /// Reads stay below this, a word short of the window's end.
    const LIMIT: usize = WINDOW - 16;
    let negative = w[0] == b'-';
    let mut i = usize::from(negative || w[0] == b'+');
    let mut mantissa: u64 = 0;
    let integer_start = i;
    while i < LIMIT && w[i] == b'0' {
        i += 1;
    }
    let mut significant = window_digits(w, &mut i, &mut mantissa)?;
    let mut digits = i - integer_start;
    let mut scale: i64 = 0;
    if w[i] == b'.' {
        i += 1;
        let fraction_start = i;
        if mantissa == 0 {
            while i < LIMIT && w[i] == b'0' {
                i += 1;
            }
        }
        significant += window_digits(w, &mut i, &mut mantissa)?;
        scale = -((i - fraction_start) as i64);
        digits += i - fraction_start;
    }
    if digits == 0 || i >= LIMIT {
        return None;
    }
    if matches!(w[i], b'e' | b'E') {
        let mut j = i + 1;
        let exponent_negative = w[j] == b'-';
        j += usize::from(exponent_negative || w[j] == b'+');
        let exponent_start = j;
        let mut exponent: i64 = 0;
        while j < LIMIT && w[j].is_ascii_digit() {
            // more digits than any finite double needs: the general path saturates
            if j - exponent_start == 6 {
                return None;
            }
            exponent = exponent * 10 + i64::from(w[j] - b'0');
            j += 1;
        }
        if j == exponent_start || j >= LIMIT {
            return None;
        }
        scale += signed(exponent, exponent_negative);
        i = j;
    }
    let magnitude = fast_magnitude(mantissa, scale, significant)?;
    Some((signed(magnitude, negative), i))
}
/// [`take_digits`] in a window: `None` when the digits reach its last 16 bytes.
#[inline(always)]
fn window_digits(w: &[u8; WINDOW], i: &mut usize, mantissa: &mut u64) -> Option<usize> {
    let start = *i;
    loop {
        if *i >= WINDOW - 16 {
            return None;
        }
        let mut word = [0; 8];
        word.copy_from_slice(&w[*i..*i + 8]);
        let n = word_digits(u64::from_le_bytes(word), mantissa);
        *i += n;
        if n < 8 {
            return Some(*i - start);
        }
    }
}
/// `mantissa` x 10^`scale`, correctly rounded, when the mantissa holds all of the
/// number's `significant` digits (at most 19) and the fast steps decide it: an
/// integer by one rounding, anything else by Eisel and Lemire's product. `None` for
/// the general algorithm.
#[inline(always)]
fn fast_magnitude(mantissa: u64, scale: i64, significant: usize) -> Option<f64> {
    if significant > MAX_DIGITS {
        None
    } else if mantissa == 0 {
        Some(0.0)
    } else if scale == 0 {
        // one rounding of an integer below 10^19 < 2^64
        Some(mantissa as f64)
    } else {
        eisel_lemire(mantissa, scale)
    }
}
/// The ASCII digits `bytes` starts with, when there are 1 to 19 of them (below
/// 10^19: exact in a u64), read eight a word, and how many there are; `None`
/// otherwise, for the caller's general path.
#[inline]
pub(super) fn parse_integer(bytes: &[u8]) -> Option<(u64, usize)> {
    let (mut len, mut value) = (0, 0);
    take_digits(bytes, &mut len, &mut value);
    (1..=MAX_DIGITS).contains(&len).then_some((value, len))
}

/// Appends the digits from `bytes[*i]` on to `mantissa` (wrapping past 19), eight
/// bytes at a time: a word of eight digits whole, the digits before the first
/// non-digit of a word in one step too (no branch per digit); how many there were.
#[inline]
fn take_digits(bytes: &[u8], i: &mut usize, mantissa: &mut u64) -> usize {
    let start = *i;
    while let Some(chunk) = bytes.get(*i..).and_then(<[u8]>::first_chunk::<8>) {
        let n = word_digits(u64::from_le_bytes(*chunk), mantissa);
        *i += n;
        if n < 8 {
            return *i - start;
        }
    }
    // the input's last few bytes
    while let Some(d) = digit(bytes, *i) {
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        *i += 1;
    }
    *i - start
}

/// Appends the digits word `v` starts with (its first byte lowest) to `mantissa`
/// (wrapping): all eight in one step, or those before its first non-digit in one
/// step too; how many.
#[inline(always)]
fn word_digits(v: u64, mantissa: &mut u64) -> usize {
    /// Powers of ten below 10^8.
    const SCALE: [u64; 8] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000];
    let others = non_digits(v);
    if others == 0 {
        *mantissa = mantissa
            .wrapping_mul(100_000_000)
            .wrapping_add(eight_digits(v));
        return 8;
    }
    // the bytes below the lowest non-digit are its digits
    let n = (others.trailing_zeros() / 8) as usize;
    if n > 0 {
        // those digits at the top of a word of '0's
        let padded = (v << (64 - 8 * n)) | (0x3030_3030_3030_3030 >> (8 * n));
        *mantissa = mantissa
            .wrapping_mul(SCALE[n])
            .wrapping_add(eight_digits(padded));
    }
    n
}

/// The top bit of each byte of `v` that is not an ASCII digit, exact up to and
/// including the lowest such byte (a borrow or carry runs only upwards from it).
#[inline]
fn non_digits(v: u64) -> u64 {
    let above = v.wrapping_add(0x4646_4646_4646_4646);
    let below = v.wrapping_sub(0x3030_3030_3030_3030);
    (above | below) & 0x8080_8080_8080_8080
}

/// The value of eight ASCII digits, the first in the lowest byte: pairs, then
/// quadruples, then the whole, each step one multiply-add per lane.
#[inline]
fn eight_digits(v: u64) -> u64 {
    const LANES: u64 = 0x0000_00FF_0000_00FF;
    // 100 + (1000000 << 32) and 1 + (10000 << 32)
    const HIGH: u64 = 0x000F_4240_0000_0064;
    const LOW: u64 = 0x0000_2710_0000_0001;
    let v = v.wrapping_sub(0x3030_3030_3030_3030);
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    (v & LANES)
        .wrapping_mul(HIGH)
        .wrapping_add(((v >> 16) & LANES).wrapping_mul(LOW))
        >> 32
}

/// The smallest and largest powers of ten in [`POW5`]: the range where the 128-bit
/// powers of five always decide the rounding.
const SMALLEST_POWER: i64 = -27;
const LARGEST_POWER: i64 = 55;

/// 5^q for q from [`SMALLEST_POWER`] to [`LARGEST_POWER`], shifted to 128 bits with
/// the top bit set: exact for q >= 0, `2^(b + 127) / 5^-q` plus one for q < 0 (b the
/// bit length of 5^-q). The table fast_float2 and Eisel and Lemire use, over this
/// range.
const POW5: [u128; (LARGEST_POWER - SMALLEST_POWER + 1) as usize] = pow5_table();

const fn pow5_table() -> [u128; (LARGEST_POWER - SMALLEST_POWER + 1) as usize] {
    let mut table = [0u128; (LARGEST_POWER - SMALLEST_POWER + 1) as usize];
    let mut k = 0;
    while k < table.len() {
        let q = SMALLEST_POWER + k as i64;
        let c = if q < 0 {
            // 5^27 < 2^63: the divisor fits a u64, the remainder a u128
            let d = 5u128.pow((-q) as u32);
            let bits = 128 - d.leading_zeros();
            // long division of 2^(bits + 127) by d, a bit at a time
            let mut remainder: u128 = 1;
            let mut quotient: u128 = 0;
            let mut step = 0;
            while step < bits + 127 {
                remainder <<= 1;
                quotient <<= 1;
                if remainder >= d {
                    remainder -= d;
                    quotient |= 1;
                }
                step += 1;
            }
            quotient + 1
        } else {
            5u128.pow(q as u32)
        };
        table[k] = c << c.leading_zeros();
        k += 1;
    }
    table
}

/// `mantissa` (not zero) times 10^scale, correctly rounded, by Eisel and Lemire's
/// algorithm as fast_float2 has it: the mantissa shifted to 64 bits times the
/// 128-bit power of five gives the 53 bits and the rounding, the power of two comes
/// from the scale. `None` outside [`POW5`]'s range (or for a subnormal result).
#[inline]
fn eisel_lemire(mantissa: u64, scale: i64) -> Option<f64> {
    if !(SMALLEST_POWER..=LARGEST_POWER).contains(&scale) {
        return None;
    }
    let zeros = mantissa.leading_zeros();
    let w = u128::from(mantissa << zeros);
    let power = POW5[(scale - SMALLEST_POWER) as usize];
    let first = w * (power >> 64);
    let (mut low, mut high) = (first as u64, (first >> 64) as u64);
    // the bits below the 55 kept might carry: add the low word's product
    const BELOW: u64 = u64::MAX >> 55;
    if high & BELOW == BELOW {
        let second = ((w * (power & u128::from(u64::MAX))) >> 64) as u64;
        low = low.wrapping_add(second);
        if second > low {
            high += 1;
        }
    }
    let upper = (high >> 63) as i32;
    let mut m = high >> (upper + 9);
    // floor(scale * log2(10)) + 63, the exponent of 10^scale's leading bit
    let exponent = ((scale as i32).wrapping_mul(152_170 + 65_536) >> 16) + 63;
    let mut power2 = exponent + upper - zeros as i32 + 1023;
    if power2 <= 0 {
        return None;
    }
    // a tie that the truncated product would round away from even
    if low <= 1 && (-4..=23).contains(&scale) && m & 3 == 1 && (m << (upper + 9)) == high {
        m &= !1;
    }
    m += m & 1;
    m >>= 1;
    if m >= 2 << 52 {
        m = 1 << 52;
        power2 += 1;
    }
    m &= !(1 << 52);
    if power2 >= 0x7FF {
        return Some(f64::INFINITY);
    }
    Some(f64::from_bits(m | (power2 as u64) << 52))
}

/// `v`, negated when `negative`.
#[inline(always)]
fn signed<T: std::ops::Neg<Output = T>>(v: T, negative: bool) -> T {
    if negative { -v } else { v }
}

/// The decimal digit at `bytes[i]`, if there is one.
#[inline]
fn digit(bytes: &[u8], i: usize) -> Option<u8> {
    let d = bytes.get(i)?.wrapping_sub(b'0');
    (d < 10).then_some(d)
}

/// A number the fast path does not round itself: its first `len` bytes, already
/// checked to be a plain decimal, by the general algorithm.
#[cold]
fn hard(bytes: &[u8], len: usize) -> Option<(f64, usize)> {
    fast_float2::parse::<f64, _>(&bytes[..len])
        .ok()
        .map(|v| (v, len))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Bit-identical to the standard library, length included, on its own and followed
    /// by more of a line (where the words read run past the number's end); and so is
    /// the fast path, where it reads the number.
    fn agrees(text: &str) {
        let expected: f64 = text.parse().unwrap_or_else(|e| panic!("{text}: {e}"));
        let long = " 0.25 1 2 3 4 5 6 7 8 9 0 1 2 3 4 5 6 7 8 9 0 1 2 3 4 5 6 7 8 9\n";
        for tail in ["", " 0.25 1 2 3 4 5 6 7\n", ",7\r\n", "\t#x\n", long] {
            let line = format!("{text}{tail}");
            let (value, len) = parse_decimal(line.as_bytes()).unwrap_or_else(|| panic!("{line:?}"));
            assert_eq!(len, text.len(), "{line:?}");
            assert_eq!(value.to_bits(), expected.to_bits(), "{line:?}");
            if let Some((value, len)) = parse_fast(line.as_bytes()) {
                assert_eq!(len, text.len(), "{line:?}");
                assert_eq!(value.to_bits(), expected.to_bits(), "{line:?}");
            }
        }
    }

    /// What the fast path reads, it reads as [`parse_decimal`] (which the tests above
    /// hold to the standard library), for the text at the start of a window.
    fn same_as_decimal(text: &str) -> Result<(), TestCaseError> {
        let mut window = [b' '; WINDOW];
        let n = text.len().min(WINDOW);
        window[..n].copy_from_slice(&text.as_bytes()[..n]);
        if let Some((value, len)) = parse_fast(&window) {
            let general = parse_decimal(&window);
            prop_assert_eq!(Some(len), general.map(|g| g.1), "{:?}", text);
            prop_assert_eq!(
                value.to_bits(),
                general.map_or(0, |g| g.0.to_bits()),
                "{:?}",
                text
            );
        }
        Ok(())
    }

    #[test]
    fn edge_cases_match_std() {
        for text in [
            "0",
            "-0",
            "-0.0",
            "+0.0",
            "0e999",
            "-0e-999",
            "1",
            "1.",
            ".5",
            "-.5",
            "1e22",
            "1e23",
            "9007199254740992",
            "9007199254740993",
            "9007199254740993.0",
            "90071992547409930e-1",
            "4503599627370496.5",
            "4503599627370497.5",
            "2.5",
            "0.5e1",
            "900719925474099.3e1",
            "18446744073709551615",
            "9999999999999999999",
            "99999999999999999999",
            "0.1",
            "0.30000000000000004",
            "1.7976931348623157e308",
            "1.7976931348623159e308",
            "1e400",
            "4.9e-324",
            "2.4703282292062327e-324",
            "2.4703282292062328e-324",
            "1e-400",
            "0.000048321170547184394",
            "-1.9015122737369761e-6",
            "1403636579758555392",
            "1311868229.5760",
            "2.2250738585072011e-308",
            "123456789012345678901234567890e-20",
            "0.00000000000000000000000000000000000001",
            "1E5",
            "1e+5",
            "1e-5",
            "7e0000000000000000000000000000001",
            "1e123456789012345678901234567890",
            "1e-123456789012345678901234567890",
            "2.5e999999",
            "2.5e-999999",
            // 19 and 20 significant digits, with and without leading zeros, in the
            // integer, the fraction or across the point
            "1234567890.123456789",
            "1234567890.1234567891",
            "0.1234567890123456789",
            "0.12345678901234567891",
            "0.0000000012345678901234567",
            "0.00000000123456789012345678",
            "-0.000048321170547184394",
            "00000000000000001.5",
            "12345678901234567890.5",
            "99999999.99999999",
            "12345678.",
            // signs and exponents of every shape, the mantissa around 2^53 and 10^22
            "+.5E+3",
            "-1.6586058440029662e-6",
            "1.5e0010",
            "1.5e-0010",
            "1.5e+9999",
            "-9.5e-9999",
            "9007199254740992e-22",
            "9007199254740993e-22",
            "9007199254740992e-23",
            "4.9406564584124654e-324",
            "1311868229.5760",
            "1300000000.001",
            "0000000000000000.0000000000000000",
        ] {
            agrees(text);
        }
    }

    #[test]
    fn common_shapes_take_the_fast_path() {
        let window = |text: &str| {
            let mut w = [b' '; WINDOW];
            w[..text.len()].copy_from_slice(text.as_bytes());
            w
        };
        for (text, value) in [
            ("0.000987982974839127", 0.000987982974839127),
            ("-0.000048321170547184394", -0.000048321170547184394),
            ("1.6586058440029662e-6", 1.6586058440029662e-6),
            ("1311868229.5760", 1311868229.576),
            ("-12", -12.0),
            ("+.5E+3", 500.0),
        ] {
            assert_eq!(
                parse_fast(&window(text)),
                Some((value, text.len())),
                "{text}"
            );
        }
        // the rest is left to parse_decimal: more than 19 significant digits, long
        // exponents, no exponent digits, numbers that reach the window's last 16 bytes,
        // fewer than 64 bytes
        for text in [
            "0.123456789012345678901234",
            "1e1234567",
            "1e123456789012345678901234567890",
            "1e",
            "0.00000000000000000000000000000000000000000000000001",
        ] {
            assert_eq!(parse_fast(&window(text)), None, "{text}");
        }
        assert_eq!(parse_fast(b"0.5 1 2 3\n"), None);
    }

    #[test]
    fn powers_of_five_are_fast_float2s() {
        // entries of fast_float2's table (high word, low word)
        let entry = |q: i64| {
            let p = POW5[(q - SMALLEST_POWER) as usize];
            ((p >> 64) as u64, p as u64)
        };
        assert_eq!(entry(-27), (0x9e74d1b791e07e48, 0x775ea264cf55347e));
        assert_eq!(entry(-25), (0xf79687aed3eec551, 0x3a83ddbd83f52205));
        assert_eq!(entry(-24), (0x9abe14cd44753b52, 0xc4926a9672793543));
        assert_eq!(entry(-22), (0xf1c90080baf72cb1, 0x5324c68b12dd6339));
        assert_eq!(entry(-3), (0x83126e978d4fdf3b, 0x645a1cac083126ea));
        assert_eq!(entry(-2), (0xa3d70a3d70a3d70a, 0x3d70a3d70a3d70a4));
        assert_eq!(entry(-1), (0xcccccccccccccccc, 0xcccccccccccccccd));
        assert_eq!(entry(0), (0x8000000000000000, 0));
        assert_eq!(entry(3), (0xfa00000000000000, 0));
        // 5^55 < 2^128, exact
        let top = POW5[POW5.len() - 1];
        assert_eq!(top >> top.trailing_zeros(), 5u128.pow(55));
    }

    #[test]
    fn eight_digits_at_once() {
        for text in ["00000000", "12345678", "99999999", "10000001", "07050302"] {
            let v = u64::from_le_bytes(text.as_bytes().try_into().unwrap());
            assert_eq!(non_digits(v), 0, "{text}");
            assert_eq!(eight_digits(v), text.parse::<u64>().unwrap(), "{text}");
        }
        // the digits before the first other byte, whatever follows it
        for (text, digits) in [
            ("12345 x\n", 5),
            ("1.000000", 1),
            ("\n1234567", 0),
            ("1234567e", 7),
        ] {
            let v = u64::from_le_bytes(text.as_bytes().try_into().unwrap());
            assert_eq!(non_digits(v).trailing_zeros() / 8, digits, "{text:?}");
        }
        for text in ["1234567.", "/0000000", ":0000000", "0000000a", "1234 678"] {
            let v = u64::from_le_bytes(text.as_bytes().try_into().unwrap());
            assert_ne!(non_digits(v), 0, "{text}");
        }
    }

    #[test]
    fn non_plain_text_is_left_to_the_caller() {
        for text in [
            "", "-", "+", ".", "-.", "e5", ".e5", "inf", "NaN", "x1", "1e", "1e+",
        ] {
            assert_eq!(parse_decimal(text.as_bytes()), None, "{text}");
            let line = format!("{text} 1 2 3 4 5 6 7\n");
            assert_eq!(parse_decimal(line.as_bytes()), None, "{line:?}");
        }
        // a number ends where the plain decimal does
        assert_eq!(parse_decimal(b"1e"), None);
        assert_eq!(parse_decimal(b"1e+"), None);
        assert_eq!(parse_decimal(b"2.5x"), Some((2.5, 3)));
        assert_eq!(parse_decimal(b"-7,"), Some((-7.0, 2)));
        assert_eq!(parse_decimal(b"1.5.5"), Some((1.5, 3)));
    }

    /// Decimal texts of every shape the fast path takes: signs, short and long
    /// mantissas (past 19 and 2^53), leading zeros, points anywhere, exponents of
    /// both signs and both cases.
    fn decimal() -> impl Strategy<Value = String> {
        (
            prop::sample::select(vec!["", "-", "+"]),
            "0{0,3}[0-9]{0,25}",
            prop::option::of("[0-9]{0,25}"),
            prop::option::of((
                prop::sample::select(vec!["e", "E"]),
                prop::sample::select(vec!["", "-", "+"]),
                0u32..400,
            )),
        )
            .prop_filter_map("digits on a side of the point", |(s, i, f, e)| {
                if i.is_empty() && f.as_deref().is_none_or(str::is_empty) {
                    return None;
                }
                let mut t = format!("{s}{i}");
                if let Some(f) = f {
                    t.push('.');
                    t.push_str(&f);
                }
                if let Some((e, sign, x)) = e {
                    t.push_str(&format!("{e}{sign}{x}"));
                }
                Some(t)
            })
    }

    #[test]
    fn digit_runs_are_integers() {
        assert_eq!(
            parse_integer(b"1403636579758555392,1"),
            Some((1_403_636_579_758_555_392, 19))
        );
        assert_eq!(
            parse_integer(b"9999999999999999999"),
            Some((9_999_999_999_999_999_999, 19))
        );
        assert_eq!(parse_integer(b"007 "), Some((7, 3)));
        assert_eq!(parse_integer(b"12345678"), Some((12_345_678, 8)));
        assert_eq!(parse_integer(b"12.5"), Some((12, 2)));
        // no digits, too many
        for text in ["", "+12", "x", "10000000000000000000"] {
            assert_eq!(parse_integer(text.as_bytes()), None, "{text}");
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]

        #[test]
        fn random_digit_runs_match_std(text in "[0-9]{1,19}", tail in "[ ,\n.e]?[ ,\n.e0-9]{0,8}") {
            let bytes = format!("{text}{tail}");
            let len = bytes.bytes().take_while(u8::is_ascii_digit).count();
            let expected = (len <= 19).then(|| (bytes[..len].parse::<u64>().unwrap(), len));
            prop_assert_eq!(parse_integer(bytes.as_bytes()), expected);
            // the same value as the decimal path
            if let Some((value, len)) = expected {
                prop_assert_eq!(parse_decimal(&bytes.as_bytes()[..len]), Some((value as f64, len)));
            }
        }

        #[test]
        fn random_decimals_match_std(text in decimal()) {
            agrees(&text);
        }

        #[test]
        fn fast_path_reads_as_parse_decimal(
            text in "[-+]?[0-9]{0,17}[.]?[0-9]{0,40}([eE][-+]?[0-9]{0,8})?[-+.eE0-9 ,\n\r#x]{0,8}"
        ) {
            same_as_decimal(&text)?;
        }

        #[test]
        fn shortest_round_trips_match_std(bits in any::<u64>()) {
            let v = f64::from_bits(bits);
            prop_assume!(v.is_finite());
            agrees(&format!("{v:e}"));
            agrees(ryu::Buffer::new().format(v));
            agrees(&format!("{v:.6}"));
        }
    }
}
