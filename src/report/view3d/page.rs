//! The 3D view's part of `report.html`: a canvas box with its controls, the data as JSON, and
//! the scripts inlined (three.js's minified modules, its OrbitControls and `web/view.js`,
//! copied into `OUT_DIR` by `build.rs`). The modules are kept as text and imported through
//! blob URLs with their imports rewritten, so that the page needs no network and works from
//! `file://`.

use super::ViewData;

const THREE_CORE: &str = include_str!(concat!(env!("OUT_DIR"), "/three.core.min.js"));
const THREE_MODULE: &str = include_str!(concat!(env!("OUT_DIR"), "/three.module.min.js"));
const ORBIT_CONTROLS: &str = include_str!(concat!(env!("OUT_DIR"), "/OrbitControls.js"));
const VIEW_JS: &str = include_str!(concat!(env!("OUT_DIR"), "/view.js"));

const CSS: &str = "#view3d{margin:12px 0 24px}#view3d .v3-canvas{width:100%;border:1px solid #ddd;background:#f6f7f9;min-height:360px}\
#view3d canvas{display:block;max-width:100%}\
#view3d .v3-bar{display:flex;gap:10px;align-items:center;margin:6px 0;flex-wrap:wrap}\
#view3d .v3-slider{flex:1;min-width:240px}#view3d .v3-toggles label{margin-right:14px;font-size:0.92em}\
#view3d .v3-readout{font:0.9em ui-monospace,monospace;white-space:pre-wrap;border-left:4px solid #ccc;padding:2px 8px;margin:4px 0}\
#view3d .v3-note{font-size:0.9em;color:#555}";

/// Imports the modules from their text, each import rewritten to the blob URL of the module
/// it names, then starts the view.
const LOADER: &str = r#"
const text = (id) => document.getElementById(id).textContent;
const blob = (s) => URL.createObjectURL(new Blob([s], { type: 'text/javascript' }));
const swap = (s, from, to) => s.split(from).join(to);
const core = blob(text('lieplan-three-core'));
const three = blob(swap(text('lieplan-three'), '"./three.core.min.js"', JSON.stringify(core)));
const orbit = blob(swap(text('lieplan-orbit'), "from 'three'", 'from ' + JSON.stringify(three)));
let view = swap(text('lieplan-view-js'), "from 'three'", 'from ' + JSON.stringify(three));
view = blob(swap(view, "from './OrbitControls.js'", 'from ' + JSON.stringify(orbit)));
const box = document.querySelector('#view3d .v3-canvas');
const probe = document.createElement('canvas');
if (!(probe.getContext('webgl2') || probe.getContext('webgl'))) {
  box.textContent = 'This browser has no WebGL: the 3D view cannot be drawn (the figures below do not need it).';
} else {
  import(view).then((m) => m.start(JSON.parse(text('lieplan-view-data'))))
    .catch((e) => { box.textContent = '3D view: ' + e; console.error('lieplan 3D view: ' + e); });
}
"#;

/// Script text cannot hold `</script`; three.js and the view have none (checked by a test),
/// and this keeps it so.
fn raw(s: &str) -> String {
    s.replace("</script", "<\\/script")
}

/// The section of the page: heading, canvas box, controls, data and scripts.
pub fn section_html(view: &ViewData, what: &str) -> String {
    let mut o = String::with_capacity(
        THREE_CORE.len() + THREE_MODULE.len() + ORBIT_CONTROLS.len() + VIEW_JS.len() + 200_000,
    );
    o.push_str("<style>");
    o.push_str(CSS);
    o.push_str("</style>\n<h2 id=\"view-3d\">3D view</h2>\n<div id=\"view3d\">\n");
    o.push_str(&format!(
        "<p class=\"v3-note\">{}: drag to orbit, right-drag to pan, wheel to zoom. The tool path is coloured by speed (blue slow, red fast); {} frames sampled from {} ticks.</p>\n",
        super::super::escape_html(what),
        view.frame_count(),
        view.ticks
    ));
    o.push_str("<div class=\"v3-canvas\"></div>\n<div class=\"v3-bar\"><button type=\"button\" class=\"v3-play\">▶ play</button>\
<select class=\"v3-speed\" aria-label=\"playback speed\"><option value=\"1\">×1</option><option value=\"10\">×10</option></select>\
<input type=\"range\" class=\"v3-slider\" min=\"0\" max=\"0\" value=\"0\" step=\"1\" aria-label=\"frame\"></div>\n\
<div class=\"v3-readout\"></div>\n<div class=\"v3-toggles\"></div>\n</div>\n");
    o.push_str("<script type=\"application/json\" id=\"lieplan-view-data\">");
    o.push_str(&view.to_json());
    o.push_str("</script>\n");
    for (id, text) in [
        ("lieplan-three-core", THREE_CORE),
        ("lieplan-three", THREE_MODULE),
        ("lieplan-orbit", ORBIT_CONTROLS),
        ("lieplan-view-js", VIEW_JS),
    ] {
        o.push_str(&format!("<script type=\"text/plain\" id=\"{id}\">"));
        o.push_str(&raw(text));
        o.push_str("</script>\n");
    }
    o.push_str("<script type=\"module\">");
    o.push_str(LOADER);
    o.push_str("</script>\n");
    o
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_inlined_scripts_cannot_close_their_elements_and_have_the_imports_the_loader_rewrites() {
        for s in [THREE_CORE, THREE_MODULE, ORBIT_CONTROLS, VIEW_JS] {
            assert!(!s.contains("</script"));
        }
        assert!(THREE_MODULE.contains("\"./three.core.min.js\""));
        assert!(ORBIT_CONTROLS.contains("from 'three'"));
        assert!(VIEW_JS.contains("from 'three'") && VIEW_JS.contains("from './OrbitControls.js'"));
    }
}
