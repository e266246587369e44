//! Text taken from an input file, made safe to quote in a message: control characters escaped
//! and the text cut to [`MAX_QUOTED_CHARS`] characters, so that a hostile file can neither
//! drive the terminal (ESC, BEL) nor make a message megabytes long; and numbers written to a few
//! significant digits (`significant`) for messages and the verdict.

/// The most characters of a file's text a message quotes (after escaping).
pub const MAX_QUOTED_CHARS: usize = 200;

/// `text` as a message may quote it: every control character (C0 `U+0000`-`U+001F`, DEL
/// `U+007F`, C1 `U+0080`-`U+009F`) written as Rust writes it in `{:?}` (`\n`, `\t`, `\r`, `\0`,
/// `\u{1b}`, `\u{7}`, `\u{7f}`, `\u{9b}`), and the result cut on a character boundary to at most
/// [`MAX_QUOTED_CHARS`] characters, with `… (N more bytes)` appended (N counts the bytes of
/// `text` left out). Printable text of up to 200 characters comes back unchanged.
pub fn quoted(text: &str) -> String {
    let mut out = String::new();
    let mut chars = 0;
    for (at, c) in text.char_indices() {
        let piece: String = if c.is_control() {
            c.escape_debug().collect()
        } else {
            c.into()
        };
        let n = piece.chars().count();
        if chars + n > MAX_QUOTED_CHARS {
            out.push_str(&format!("… ({} more bytes)", text.len() - at));
            return out;
        }
        chars += n;
        out.push_str(&piece);
    }
    out
}

/// A number to `sig` significant digits (for messages, the verdict and the report), trailing
/// zeros dropped: fixed notation between 1e-3 and 1e6, exponent notation outside (`6.12e-9`);
/// a non-finite number as Rust prints it (`NaN`, `inf`).
pub(crate) fn significant(x: f64, sig: usize) -> String {
    fn trim(s: &str) -> &str {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.')
        } else {
            s
        }
    }
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let a = x.abs();
    if (1e-3..1e6).contains(&a) {
        let decimals = (sig as i32 - 1 - a.log10().floor() as i32).max(0) as usize;
        trim(&format!("{x:.decimals$}")).to_string()
    } else {
        let s = format!("{:.*e}", sig.saturating_sub(1), x);
        match s.split_once('e') {
            Some((mantissa, exponent)) => format!("{}e{exponent}", trim(mantissa)),
            None => s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printable_text_is_unchanged() {
        assert_eq!(quoted("x_mm, y, z µm"), "x_mm, y, z µm");
        let long = "é".repeat(MAX_QUOTED_CHARS);
        assert_eq!(quoted(&long), long);
    }

    #[test]
    fn controls_are_escaped() {
        assert_eq!(
            quoted("a\u{1b}[31m\u{7}\n\t\u{7f}\u{9b}"),
            "a\\u{1b}[31m\\u{7}\\n\\t\\u{7f}\\u{9b}"
        );
    }

    #[test]
    fn long_text_is_cut_on_a_char_boundary() {
        let text = format!("{}{}", "é".repeat(MAX_QUOTED_CHARS), "abc");
        let q = quoted(&text);
        assert_eq!(
            q,
            format!("{}… (3 more bytes)", "é".repeat(MAX_QUOTED_CHARS))
        );
        let escaped = quoted(&"\u{1b}".repeat(100));
        assert!(escaped.chars().count() < MAX_QUOTED_CHARS + 30, "{escaped}");
        assert!(escaped.ends_with("… (67 more bytes)"), "{escaped}");
    }
}
