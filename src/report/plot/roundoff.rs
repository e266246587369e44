//! The round-off rule: a panel whose curves span no more than [`ROUNDOFF`] of the largest
//! magnitude in its figure shows round-off, not content; it is drawn, so titled, on the
//! reference's scale.

use super::{padded, Curve, Panel, RefLine};

/// A panel whose curves' values span no more than this fraction of the largest magnitude
/// drawn in its figure (or its [`Panel::roundoff_reference`]) shows round-off, not content:
/// [`figure`](super::figure) says so in its title and draws it on the reference's scale.
pub(crate) const ROUNDOFF: f64 = 1e-9;

/// The finite (smallest, largest) of the curves' values, if any.
pub(super) fn curve_y_range(panel: &Panel) -> Option<(f64, f64)> {
    let (lo, hi) = panel
        .curves
        .iter()
        .flat_map(|c| c.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    (lo <= hi).then_some((lo, hi))
}

/// What replaces a round-off panel's title suffix and y range, given the figure's largest
/// magnitude: `None` when the panel has content.
pub(super) fn roundoff(panel: &Panel, figure_max: f64) -> Option<(String, (f64, f64))> {
    if panel.equal_aspect {
        // a picture to scale (a path, a sphere): a flat line there is geometry, not round-off
        return None;
    }
    let (lo, hi) = curve_y_range(panel)?;
    let reference = panel.roundoff_reference.unwrap_or(0.0).max(figure_max);
    if !(reference > 0.0 && reference.is_finite()) || hi - lo > ROUNDOFF * reference {
        return None;
    }
    let magnitude = lo.abs().max(hi.abs());
    if magnitude <= ROUNDOFF * reference {
        let note = if magnitude == 0.0 {
            " — zero".to_string()
        } else {
            format!(
                " — zero to round-off (every |value| ≤ {magnitude:.1e}, below {ROUNDOFF:.0e} of {reference:.3})"
            )
        };
        Some((note, (-reference, reference)))
    } else {
        let mid = 0.5 * (lo + hi);
        Some((
            format!(
                " — constant to round-off at {mid:.6} (span {:.1e})",
                hi - lo
            ),
            padded((mid, mid), 0.0),
        ))
    }
}

/// The panel drawn in place of a round-off `panel`: its title with `note`, the y range
/// `y_range`, its curves as they are (flat on this scale) and the reference lines within the
/// range, the rest of its look kept.
pub(super) fn roundoff_panel(panel: &Panel, note: &str, y_range: (f64, f64)) -> Panel {
    let mut shown = Panel {
        title: format!("{}{note}", panel.title),
        y_range: Some(y_range),
        curves: Vec::new(),
        ..Panel::new("", "", "")
    };
    shown.x_desc.clone_from(&panel.x_desc);
    shown.y_desc.clone_from(&panel.y_desc);
    shown.x_range = panel.x_range;
    shown.legend.clone_from(&panel.legend);
    shown.bands.clone_from(&panel.bands);
    // the curves as they are (flat on this scale), with the reference lines
    shown.curves = panel
        .curves
        .iter()
        .map(|c| Curve {
            label: c.label.clone(),
            colour: c.colour,
            width: c.width,
            points: c.points.clone(),
        })
        .collect();
    shown.ref_lines = panel
        .ref_lines
        .iter()
        .filter(|r| match r {
            RefLine::Horizontal(y, _, _) => (y_range.0..=y_range.1).contains(y),
            RefLine::Vertical(..) => true,
        })
        .cloned()
        .collect();
    shown
}
