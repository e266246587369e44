//! The verdict at the top of every report, drawn from the summary's `verdict` (computed below
//! the report, with the summary: `io/verdict.rs` for a plan, `scan/summary/verdict.rs` for a
//! scan), so that the banner and `summary.json` say the same.

use crate::io::verdict::{Verdict, VerdictKind};

/// The verdict as an HTML block for the top of a page (escaped).
pub fn html(v: &Verdict) -> String {
    let (bg, fg) = match v.kind {
        VerdictKind::Pass => ("#e6f4e8", "#16701f"),
        VerdictKind::Adjusted => ("#fff4e0", "#8a4b00"),
        VerdictKind::Fail => ("#fde8e8", "#b00000"),
    };
    format!(
        "<div id=\"verdict\" class=\"verdict verdict-{kind}\" style=\"background:{bg};border-left:6px solid {fg};padding:8px 14px;margin:10px 0 16px\"><b style=\"color:{fg};font-size:1.3em;margin-right:12px\">{kind}</b><span>{text}</span></div>\n",
        kind = v.kind.name(),
        text = super::escape_html(&v.binding)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_banner_shows_the_kind_and_the_binding_escaped() {
        let v = Verdict {
            kind: VerdictKind::Adjusted,
            binding: "J6 <b> & more".to_string(),
        };
        let html = html(&v);
        assert!(html.contains(">ADJUSTED</b>") && html.contains("id=\"verdict\""));
        assert!(html.contains("J6 &lt;b&gt; &amp; more"), "{html}");
    }
}
