//! A small XML well-formedness checker for the report's SVG files (no dependency): it parses
//! tags, attributes, text and entities, and refuses unbalanced or misnested tags, unquoted or
//! duplicate attributes, stray `<` or `&`, and more than one root. tests/report.rs tests the
//! checker itself.

#[derive(Debug, Clone)]
pub struct El {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub text: String,
}

impl El {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

fn check_entities(t: &str) -> Result<(), String> {
    let mut rest = t;
    while let Some(i) = rest.find('&') {
        let after = &rest[i + 1..];
        let end = after
            .find(';')
            .ok_or_else(|| format!("unterminated entity in {t:?}"))?;
        let name = &after[..end];
        let ok = matches!(name, "amp" | "lt" | "gt" | "quot" | "apos")
            || (name.starts_with("#x")
                && name.len() > 2
                && name[2..].chars().all(|c| c.is_ascii_hexdigit()))
            || (name.starts_with('#')
                && name.len() > 1
                && name[1..].chars().all(|c| c.is_ascii_digit()));
        if !ok {
            return Err(format!("unknown entity &{name}; in {t:?}"));
        }
        rest = &after[end + 1..];
    }
    Ok(())
}

fn is_name_char(c: char) -> bool {
    c.is_alphanumeric() || matches!(c, '-' | '_' | ':' | '.')
}

/// Parses an XML document; every element in document order.
pub fn parse_xml(s: &str) -> Result<Vec<El>, String> {
    let mut els: Vec<El> = Vec::new();
    let mut stack: Vec<usize> = Vec::new();
    let mut roots = 0;
    let mut i = 0;
    while i < s.len() {
        let rest = &s[i..];
        if let Some(tail) = rest.strip_prefix("<?") {
            let end = tail.find("?>").ok_or("unterminated <?")?;
            if !els.is_empty() {
                return Err("processing instruction after the root".into());
            }
            i += 2 + end + 2;
        } else if let Some(tail) = rest.strip_prefix("<!--") {
            let end = tail.find("-->").ok_or("unterminated comment")?;
            i += 4 + end + 3;
        } else if rest.starts_with("<!") {
            return Err("unexpected <! in an SVG".into());
        } else if let Some(tail) = rest.strip_prefix("</") {
            let end = tail.find('>').ok_or("unterminated end tag")?;
            let name = tail[..end].trim();
            let open = stack
                .pop()
                .ok_or_else(|| format!("</{name}> closes nothing"))?;
            if els[open].name != name {
                return Err(format!("</{name}> closes <{}>", els[open].name));
            }
            i += 2 + end + 1;
        } else if let Some(tail) = rest.strip_prefix('<') {
            let name: String = tail.chars().take_while(|c| is_name_char(*c)).collect();
            if name.is_empty() {
                return Err(format!("bad tag at byte {i}"));
            }
            let mut j = 1 + name.len();
            let mut attrs: Vec<(String, String)> = Vec::new();
            let self_closing;
            loop {
                let r = &rest[j..];
                let trimmed = r.trim_start();
                j += r.len() - trimmed.len();
                if trimmed.starts_with("/>") {
                    self_closing = true;
                    j += 2;
                    break;
                }
                if trimmed.starts_with('>') {
                    self_closing = false;
                    j += 1;
                    break;
                }
                if r.len() == trimmed.len() {
                    return Err(format!(
                        "attributes of <{name}> not separated by white space"
                    ));
                }
                let key: String = trimmed.chars().take_while(|c| is_name_char(*c)).collect();
                if key.is_empty() {
                    return Err(format!("bad attribute in <{name}> at byte {}", i + j));
                }
                j += key.len();
                let r = &rest[j..];
                let r2 = r.trim_start();
                j += r.len() - r2.len();
                if !r2.starts_with('=') {
                    return Err(format!("attribute {key} of <{name}> has no value"));
                }
                j += 1;
                let r = &rest[j..];
                let r2 = r.trim_start();
                j += r.len() - r2.len();
                let quote = r2.chars().next().ok_or("end of input in a tag")?;
                if quote != '"' && quote != '\'' {
                    return Err(format!("attribute {key} of <{name}> is not quoted"));
                }
                let body = &r2[1..];
                let end = body.find(quote).ok_or("unterminated attribute value")?;
                let value = &body[..end];
                if value.contains('<') {
                    return Err(format!("'<' in attribute {key} of <{name}>"));
                }
                check_entities(value)?;
                if attrs.iter().any(|(k, _)| *k == key) {
                    return Err(format!("duplicate attribute {key} in <{name}>"));
                }
                attrs.push((key, value.to_string()));
                j += 1 + end + 1;
            }
            if stack.is_empty() {
                roots += 1;
                if roots > 1 {
                    return Err("more than one root element".into());
                }
            }
            els.push(El {
                name,
                attrs,
                text: String::new(),
            });
            if !self_closing {
                stack.push(els.len() - 1);
            }
            i += j;
        } else {
            let end = rest.find('<').unwrap_or(rest.len());
            let text = &rest[..end];
            if text.contains('>') && text.contains("]]>") {
                return Err("]]> in text".into());
            }
            check_entities(text)?;
            match stack.last() {
                Some(&top) => els[top].text.push_str(text),
                None if text.trim().is_empty() => {}
                None => return Err(format!("text outside the root: {:?}", text.trim())),
            }
            i += end;
        }
    }
    if let Some(&open) = stack.last() {
        return Err(format!("<{}> is never closed", els[open].name));
    }
    if roots != 1 {
        return Err("no root element".into());
    }
    Ok(els)
}

pub fn unescape(t: &str) -> String {
    t.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The (x, y) pairs of a polyline's `points`.
pub fn points(el: &El) -> Vec<(f64, f64)> {
    el.attr("points")
        .unwrap_or("")
        .split_whitespace()
        .map(|p| {
            let (x, y) = p.split_once(',').expect("x,y");
            (x.parse().expect("x"), y.parse().expect("y"))
        })
        .collect()
}

/// The text of every `<text>` element, trimmed and unescaped.
pub fn texts(els: &[El]) -> Vec<String> {
    els.iter()
        .filter(|e| e.name == "text")
        .map(|e| unescape(e.text.trim()))
        .collect()
}
