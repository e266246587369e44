//! A point file's line as fields: the CSV sniffing, the CSV and the whitespace splitting,
//! and the test of a field for a number.

/// Auto-detection on the first content line: letters and commas, with a field that is no
/// number, make a CSV header.
pub(super) fn sniff_csv(line: &str) -> bool {
    line.contains(',')
        && line.chars().any(|c| c.is_ascii_alphabetic())
        && line.split(',').any(|f| parse_number(f).is_none())
}

/// Fields of a CSV line: separated by commas, trimmed; a field may be quoted ("a, b" and ""
/// for a quote inside). Quoted fields spanning lines are not supported (point files have none).
pub(super) fn split_csv(line: &str) -> Vec<std::borrow::Cow<'_, str>> {
    let mut fields = Vec::with_capacity(8);
    let mut rest = line;
    loop {
        let trimmed = rest.trim_start();
        if let Some(quoted) = trimmed.strip_prefix('"') {
            // Quoted: up to the closing quote, "" standing for one quote.
            let mut value = String::new();
            let mut chars = quoted.char_indices();
            let mut after = "";
            while let Some((i, c)) = chars.next() {
                if c == '"' {
                    if quoted[i + 1..].starts_with('"') {
                        value.push('"');
                        chars.next();
                    } else {
                        after = &quoted[i + 1..];
                        break;
                    }
                } else {
                    value.push(c);
                }
            }
            fields.push(std::borrow::Cow::Owned(value.trim().to_string()));
            // Skip anything between the closing quote and the next comma.
            match after.find(',') {
                Some(i) => rest = &after[i + 1..],
                None => break,
            }
        } else {
            match trimmed.find(',') {
                Some(i) => {
                    fields.push(std::borrow::Cow::Borrowed(trimmed[..i].trim()));
                    rest = &trimmed[i + 1..];
                }
                None => {
                    fields.push(std::borrow::Cow::Borrowed(trimmed.trim()));
                    break;
                }
            }
        }
    }
    fields
}

/// Fields of a whitespace line: `#` ends the data; values separated by spaces or tabs, a
/// trailing `,`/`;` dropped; a line without spaces may be separated by `,` or `;`.
pub(super) fn split_whitespace(line: &str) -> Vec<&str> {
    let data = match line.find('#') {
        Some(i) => line[..i].trim(),
        None => line,
    };
    let fields: Vec<&str> = data
        .split_whitespace()
        .map(|t| t.trim_end_matches([',', ';']))
        .collect();
    if fields.len() == 1 && data.contains([',', ';']) {
        data.split([',', ';']).map(str::trim).collect()
    } else {
        fields
    }
}

/// f64 of a trimmed field, `None` if it is no number (NaN and infinity *are* numbers here:
/// they are refused by [`Columns::value`](super::columns::Columns::value) with their own
/// message).
pub(super) fn parse_number(text: &str) -> Option<f64> {
    text.trim().parse::<f64>().ok()
}
