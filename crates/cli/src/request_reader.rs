//! A fast reader for the coefficient arrays of `optimise` requests.
//!
//! A request is mostly numbers: an M = 100, K = 3 problem carries 606 of
//! them, and serde_json's correctly rounded float parser spends most of a
//! streamed request's time on them. This reader walks the request once,
//! parses the `direct`, `cascaded` and `snr_scale` arrays itself with
//! `fast-float2` (Eisel-Lemire; also correctly rounded, so the values are the
//! same bits), and hands everything else to serde_json as a small
//! skeleton with those arrays emptied.
//!
//! It understands only the plain form: keys without escapes, each key once,
//! complex numbers as `[re, im]`, and numbers written with a fraction or an
//! exponent whose value is a finite normal number or zero. On anything else
//! it declines, and serde_json parses the whole request as before, with its
//! own messages for bad input. So the fast path changes speed, never an
//! answer or an error.

use num_complex::Complex64;
use ris_uav_phase::Problem;

/// The request's problem arrays, parsed, and the rest of the request as
/// JSON text (the `problem` with empty arrays, every other member copied
/// verbatim); `None` when the request is not in the plain form.
pub(crate) fn split(text: &str) -> Option<(Problem, String)> {
    let mut reader = Reader { text, at: 0 };
    let mut skeleton = String::from(r#"{"problem":{"direct":[],"cascaded":[],"snr_scale":[]}"#);
    let mut problem = None;
    reader.expect(b'{')?;
    if reader.peek()? == b'}' {
        return None;
    }
    loop {
        let key = reader.key()?;
        reader.expect(b':')?;
        if key == "problem" {
            if problem.is_some() {
                return None;
            }
            problem = Some(reader.problem()?);
        } else {
            let value = reader.value()?;
            skeleton.push_str(",\"");
            skeleton.push_str(key);
            skeleton.push_str("\":");
            skeleton.push_str(value);
        }
        match reader.next()? {
            b',' => continue,
            b'}' => break,
            _ => return None,
        }
    }
    reader.skip_whitespace();
    if reader.at != text.len() {
        return None;
    }
    skeleton.push('}');
    Some((problem?, skeleton))
}

/// A cursor over the request's bytes.
struct Reader<'a> {
    text: &'a str,
    at: usize,
}

impl<'a> Reader<'a> {
    fn bytes(&self) -> &'a [u8] {
        self.text.as_bytes()
    }

    fn skip_whitespace(&mut self) {
        while let Some(b' ' | b'\t' | b'\n' | b'\r') = self.bytes().get(self.at) {
            self.at += 1;
        }
    }

    /// The next byte that is not whitespace, not consumed.
    fn peek(&mut self) -> Option<u8> {
        self.skip_whitespace();
        self.bytes().get(self.at).copied()
    }

    /// The next byte that is not whitespace, consumed.
    fn next(&mut self) -> Option<u8> {
        let byte = self.peek()?;
        self.at += 1;
        Some(byte)
    }

    fn expect(&mut self, byte: u8) -> Option<()> {
        (self.next()? == byte).then_some(())
    }

    /// A key without escapes.
    fn key(&mut self) -> Option<&'a str> {
        self.expect(b'"')?;
        let start = self.at;
        let length = self.bytes()[start..].iter().position(|&b| b == b'"')?;
        let key = &self.text[start..start + length];
        if key.bytes().any(|b| b == b'\\' || b < 0x20) {
            return None;
        }
        self.at = start + length + 1;
        Some(key)
    }

    /// The raw text of any JSON value (checked later by serde_json): a
    /// string, a number or literal, or a bracketed value with its strings.
    fn value(&mut self) -> Option<&'a str> {
        let start = self.at;
        let mut depth = 0usize;
        let mut in_string = false;
        let mut escaped = false;
        let bytes = self.bytes();
        while let Some(&byte) = bytes.get(self.at) {
            if in_string {
                match (escaped, byte) {
                    (true, _) => escaped = false,
                    (false, b'\\') => escaped = true,
                    (false, b'"') => in_string = false,
                    _ => {}
                }
            } else {
                match byte {
                    b'"' => in_string = true,
                    b'[' | b'{' => depth += 1,
                    b']' | b'}' if depth == 0 => break,
                    b']' | b'}' => depth -= 1,
                    b',' if depth == 0 => break,
                    _ => {}
                }
            }
            self.at += 1;
            if depth == 0 && !in_string && matches!(byte, b'"' | b']' | b'}') {
                break;
            }
        }
        // Only JSON's whitespace is trimmed: any other (a vertical tab, a
        // form feed, a no-break space) stays in the skeleton, where serde_json
        // refuses it as it refuses the whole request.
        (depth == 0 && !in_string && self.at > start)
            .then(|| self.text[start..self.at].trim_matches([' ', '\t', '\n', '\r']))
    }

    /// `{"direct": [..], "cascaded": [..], "snr_scale": [..]}` in any order.
    fn problem(&mut self) -> Option<Problem> {
        let (mut direct, mut cascaded, mut snr_scale) = (None, None, None);
        self.expect(b'{')?;
        loop {
            let key = self.key()?;
            self.expect(b':')?;
            let fresh = match key {
                "direct" => direct.replace(self.complex_array()?).is_none(),
                "cascaded" => cascaded.replace(self.complex_array()?).is_none(),
                "snr_scale" => snr_scale.replace(self.array(Self::number)?).is_none(),
                _ => false,
            };
            if !fresh {
                return None;
            }
            match self.next()? {
                b',' => continue,
                b'}' => break,
                _ => return None,
            }
        }
        Some(Problem {
            direct: direct?,
            cascaded: cascaded?,
            snr_scale: snr_scale?,
        })
    }

    fn complex_array(&mut self) -> Option<Vec<Complex64>> {
        self.array(|reader| {
            reader.expect(b'[')?;
            let re = reader.number()?;
            reader.expect(b',')?;
            let im = reader.number()?;
            reader.expect(b']')?;
            Some(Complex64::new(re, im))
        })
    }

    /// `[item, item, ..]`, possibly empty.
    fn array<T>(&mut self, mut item: impl FnMut(&mut Self) -> Option<T>) -> Option<Vec<T>> {
        self.expect(b'[')?;
        let mut items = Vec::with_capacity(64);
        if self.peek()? == b']' {
            self.at += 1;
            return Some(items);
        }
        loop {
            items.push(item(self)?);
            match self.next()? {
                b',' => continue,
                b']' => return Some(items),
                _ => return None,
            }
        }
    }

    /// A number in JSON's grammar with a fraction or an exponent whose
    /// value is finite and normal, or zero written with zero digits only.
    fn number(&mut self) -> Option<f64> {
        self.skip_whitespace();
        let bytes = &self.bytes()[self.at..];
        // The longest prefix `fast-float2` reads as a number; what it accepts
        // beyond JSON (a `+`, `inf`, `nan`, leading zeros, `.5`, `5.`) is
        // declined by `plain_float`. It takes an exponent only with digits.
        let (value, length): (f64, usize) = fast_float2::parse_partial(bytes).ok()?;
        let token = &bytes[..length];
        if !plain_float(token) || !(value.is_normal() || value == 0.0 && zero(token)) {
            // Overflow, underflow and subnormals: serde_json decides.
            return None;
        }
        self.at += length;
        Some(value)
    }
}

/// Whether a number token (as `fast-float2` reads it: `[sign] digits [.
/// digits] [e [sign] digits]`, digits possibly empty) is in JSON's grammar
/// and has a fraction or an exponent (integers take serde_json's integer
/// path, where `-0` is +0.0). Only the integer part needs a look.
fn plain_float(token: &[u8]) -> bool {
    let unsigned = token.strip_prefix(b"-").unwrap_or(token);
    let integer = unsigned.iter().take_while(|b| b.is_ascii_digit()).count();
    if integer == 0 || (integer > 1 && unsigned[0] == b'0') {
        return false;
    }
    match unsigned.get(integer) {
        Some(b'.') => unsigned.get(integer + 1).is_some_and(u8::is_ascii_digit),
        Some(b'e' | b'E') => true,
        _ => false,
    }
}

/// Whether every digit of a number token's mantissa is zero.
fn zero(token: &[u8]) -> bool {
    token
        .iter()
        .take_while(|&&b| b != b'e' && b != b'E')
        .all(|&b| matches!(b, b'0' | b'.' | b'-'))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn numbers(text: &str) -> Option<Vec<f64>> {
        let mut reader = Reader { text, at: 0 };
        reader.array(Reader::number)
    }

    #[test]
    fn numbers_follow_the_json_grammar_and_round_correctly() {
        assert_eq!(
            numbers("[0.1, -2.5e3, 1E-5, 3.0e+2, -0.0, 0.0e10, 123.456]"),
            Some(vec![0.1, -2500.0, 1e-5, 300.0, -0.0, 0.0, 123.456])
        );
        assert_eq!(numbers("[-0.0]").unwrap()[0].to_bits(), (-0.0f64).to_bits());
        assert_eq!(numbers(" [ ] "), Some(vec![]));
        // Declined: integers, JSON-invalid forms, overflow, underflow.
        for bad in [
            "[1]",
            "[-0]",
            "[01.5]",
            "[.5]",
            "[1.]",
            "[+1.0]",
            "[1e]",
            "[NaN]",
            "[inf]",
            "[1e400]",
            "[1e-400]",
            "[5e-324]",
            "[1.0,]",
            "[1.0 2.0]",
        ] {
            assert_eq!(numbers(bad), None, "{bad}");
        }
    }

    #[test]
    fn the_skeleton_keeps_every_other_member_verbatim() {
        let text = r#" { "bits" : 2, "problem": {"snr_scale": [1.0], "direct": [[1.0, 0.5]],
            "cascaded": [[0.0, 1.0], [2.0e-1, -3.5]]}, "method": "bcd", "seed": 7 } "#;
        let (problem, skeleton) = split(text).unwrap();
        assert_eq!(problem.direct, vec![Complex64::new(1.0, 0.5)]);
        assert_eq!(
            problem.cascaded,
            vec![Complex64::new(0.0, 1.0), Complex64::new(0.2, -3.5)]
        );
        assert_eq!(problem.snr_scale, vec![1.0]);
        assert_eq!(
            skeleton,
            r#"{"problem":{"direct":[],"cascaded":[],"snr_scale":[]},"bits":2,"method":"bcd","seed":7}"#
        );
    }

    /// A member's value with whitespace that JSON does not allow around it
    /// (fuzzing found a vertical tab) makes a skeleton serde_json refuses, as
    /// it refuses the request: the fast path answers no invalid JSON.
    #[test]
    fn only_json_whitespace_is_trimmed_from_a_value() {
        let plain = r#"{"problem": {"direct": [[1.0, 0.0]], "cascaded": [[0.0, 1.0]], "snr_scale": [1.0]}, "bits": 2, "method": "bcd"}"#;
        for odd in ['\u{b}', '\u{c}', '\u{a0}'] {
            let text = plain.replace(r#": "bcd""#, &format!(":{odd} \"bcd\""));
            assert!(serde_json::from_str::<serde_json::Value>(&text).is_err());
            let (_, skeleton) = split(&text).unwrap();
            assert!(
                serde_json::from_str::<serde_json::Value>(&skeleton).is_err(),
                "{skeleton:?}"
            );
        }
        let spaced = plain.replace(r#": "bcd""#, ": \t\r\n \"bcd\" \n");
        let (_, skeleton) = split(&spaced).unwrap();
        assert!(skeleton.ends_with(r#""method":"bcd"}"#), "{skeleton}");
    }

    #[test]
    fn anything_but_the_plain_form_is_declined() {
        let plain = r#"{"problem": {"direct": [[1.0, 0.0]], "cascaded": [[0.0, 1.0]], "snr_scale": [1.0]}, "bits": 2, "method": "bcd"}"#;
        assert!(split(plain).is_some());
        for bad in [
            // integers, a duplicate, an unknown or missing array, escapes
            plain.replace("[1.0, 0.0]", "[1, 0]"),
            plain.replace(r#""bits": 2"#, r#""problem": {}, "bits": 2"#),
            plain.replace(r#""snr_scale""#, r#""snr""#),
            plain.replace(r#", "snr_scale": [1.0]"#, ""),
            plain.replace(r#""direct""#, r#""dir\u0065ct""#),
            plain.replace(r#""method""#, r#""m\"ethod""#),
            // not one object, trailing text, an object for a complex number
            format!("{plain} x"),
            format!("[{plain}]"),
            plain.replace("[0.0, 1.0]", r#"{"re": 0.0, "im": 1.0}"#),
            "{}".to_string(),
            String::new(),
        ] {
            assert!(split(&bad).is_none(), "{bad}");
        }
    }
}
